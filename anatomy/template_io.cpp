#include "anatomy/template_io.h"

#include "core/units.h"
#include "anatomy/template_measures.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/so3.h"
#include "core/input_file.h"
#include "core/json_reader.h"
#include "core/output_dir.h"
#include "anatomy/template_svg.h"
#include "anatomy/template_vtk.h"
#include "meshing/triangle_mesh.h"
#include "meshing/vtk_io.h"

namespace torsomorph {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json pose_json(const Pose& X) {
  // The rotation matrix (rows) round-trips exactly; the rotation vector is for reading.
  json R = json::array();
  for (int i = 0; i < 3; ++i) R.push_back(json::array({X.R(i, 0), X.R(i, 1), X.R(i, 2)}));
  return {{"origin_mm", vec(X.t)}, {"rotation", R},
          {"rotation_vector_deg", vec(log_so3(X.R) * 180.0 / kPi)}};
}

json points_json(const std::vector<Eigen::Vector3d>& p) {
  json a = json::array();
  for (const auto& x : p) a.push_back(vec(x));
  return a;
}

}  // namespace

void write_template(const TorsoTemplate& tpl, const fs::path& dir) {
  OutputOptions options;
  options.command = "template";
  OutputDir out(dir, options);
  write_template(tpl, out);
  out.commit();
}

namespace {

// A surface of the template with its name in field data (and per cell), its frame and units.
void write_named_surface(const fs::path& file, const TriangleMesh& mesh, const std::string& array, const std::string& name,
                         const std::string& meaning) {
  PolyData d;
  d.points = mesh.vertices;
  d.triangles = mesh.triangles;
  describe_frame(d.field_data, kTemplateFrame);
  d.field_data.strings.push_back({array, {name}});
  describe_array(d.field_data, array, "name", meaning);
  write_vtp(file, d);
}

}  // namespace

std::string segmentation_class(const TemplateBone& bone) {
  switch (bone.kind) {
    case BoneKind::kVertebra: return "vertebrae_" + bone.name;
    case BoneKind::kRib: {
      // rib_L6 / rib_R6
      const bool left = bone.name.size() > 4 && bone.name[4] == 'L';
      return std::string(left ? "rib_left_" : "rib_right_") + bone.name.substr(5);
    }
    case BoneKind::kSternum: return "sternum";
    case BoneKind::kPelvis: return "pelvis";
  }
  return bone.name;  // not reached: every kind is listed
}

void write_template_meshes(const TorsoTemplate& tpl, OutputDir& out, const std::string& ext) {
  const std::vector<std::string>& known = surface_extensions();
  if (std::find(known.begin(), known.end(), ext) == known.end()) {
    throw InputError("template", "--mesh-format", "must be stl, obj, ply or vtp, got \"" + printable(ext) + "\"");
  }
  std::ostringstream csv;
  csv << "# torsomorph template surfaces, template frame (x patient's left, y superior, z anterior), mm\n";
  csv << "file,class,bone,kind\n";
  for (const TemplateBone& bone : tpl.bones) {
    const std::string cls = segmentation_class(bone);
    write_surface(out.file(cls + ext), bone.surface);
    csv << cls << ext << ',' << cls << ',' << bone.name << ',' << bone_kind_name(bone.kind) << '\n';
  }
  if (!tpl.tissue.regions.empty()) {
    std::vector<const TriangleMesh*> parts;
    for (const TissueRegion& r : tpl.tissue.regions) parts.push_back(&r.surface);
    write_surface(out.file("costal_cartilages" + ext), merged(parts));
    csv << "costal_cartilages" << ext << ",costal_cartilages,,cartilage\n";
  }
  if (tpl.tissue.skin.num_triangles() > 0) {
    write_surface(out.file("skin" + ext), tpl.tissue.skin);
    csv << "skin" << ext << ",skin,,skin\n";
  }
  out.write("classes.csv", csv.str());
}

json template_parameters_json(const TemplateParameters& p) {
  return {{"age_years", p.age_years},
          {"stature_mm", p.stature_mm},
          {"rib_cage_width_mm", p.rib_cage_width_mm},
          {"kyphosis_deg", p.kyphosis_deg},
          {"lordosis_deg", p.lordosis_deg},
          {"vertebra_scale", p.vertebra_scale},
          {"resolution", p.resolution},
          {"max_tet_volume_mm3", p.max_tet_volume_mm3}};
}

void write_template(const TorsoTemplate& tpl, OutputDir& out) {
  json j;
  j["format"] = "torsomorph-template/1";
  j["generator"] = tpl.generator;
  j["units"] = {{"length", "mm"}, {"translational_stiffness", "N/m"}, {"rotational_stiffness", "N m/rad"},
                {"youngs_modulus", "Pa"}};
  j["parameters"] = template_parameters_json(tpl.parameters);
  std::vector<PvdEntry> pvd;
  std::vector<std::pair<std::string, std::string>> later;  // cores and regions: file, name
  json bones = json::array();
  fs::create_directories(out.file("bones"));
  for (size_t b = 0; b < tpl.bones.size(); ++b) {
    const TemplateBone& bone = tpl.bones[b];
    json e = {{"name", bone.name}, {"kind", bone_kind_name(bone.kind)}, {"frame", pose_json(bone.frame)},
              {"surface", "bones/" + bone.name + ".vtp"}};
    write_named_surface(out.file("bones/" + bone.name + ".vtp"), bone.surface, "bone_name", bone.name, "the bone");
    json cores = json::array();
    for (size_t c = 0; c < bone.cores.size(); ++c) {
      const std::string file = "bones/" + bone.name + ".core" + std::to_string(c) + ".vtp";
      write_named_surface(out.file(file), bone.cores[c], "bone_name", bone.name,
                          "the bone whose core this is (a hole of the tissue mesh moving with the bone)");
      cores.push_back(file);
      later.push_back({file, bone.name + ".core" + std::to_string(c)});
    }
    e["cores"] = cores;
    e["anchors_mm"] = points_json(bone.anchors);
    bones.push_back(e);
    pvd.push_back({"bones/" + bone.name + ".vtp", 0.0, static_cast<int>(b), bone.name});
  }
  j["bones"] = bones;
  json joints = json::array();
  for (const TemplateJoint& t : tpl.joints) {
    json e = {{"name", t.name},
              {"kind", joint_kind_name(t.kind)},
              {"bones", {t.bone_a, t.bone_b}},
              {"frame", pose_json(t.frame)},
              {"stiffness", {{"translation_N_per_m", vec(t.stiffness.head<3>())},
                             {"rotation_Nm_per_rad", vec(t.stiffness.tail<3>())}}},
              {"replaces_tissue", t.replaces_tissue},
              {"source", t.source}};
    if (!t.stiffening.isZero(0.0)) {
      e["stiffening"] = {{"translation_N_per_m3", vec(t.stiffening.head<3>())}, {"rotation_Nm_per_rad3", vec(t.stiffening.tail<3>())}};
    }
    joints.push_back(e);
  }
  j["joints"] = joints;
  json landmarks = json::array();
  for (const Landmark& l : tpl.landmarks) {
    json e = {{"name", l.name}, {"bone", l.bone}, {"position_mm", vec(l.position)}};
    if (l.normal.squaredNorm() > 0.0) e["normal"] = vec(l.normal);
    if (l.width > 0.0) e["width_mm"] = l.width;
    if (l.depth > 0.0) e["depth_mm"] = l.depth;
    landmarks.push_back(e);
  }
  j["landmarks"] = landmarks;
  json materials = json::array();
  for (const TissueMaterial& m : tpl.tissue.materials) {
    materials.push_back({{"name", m.name}, {"youngs_modulus_Pa", m.youngs_modulus}, {"poisson_ratio", m.poisson_ratio}});
  }
  j["materials"] = materials;
  json regions = json::array();
  for (size_t r = 0; r < tpl.tissue.regions.size(); ++r) {
    const TissueRegion& reg = tpl.tissue.regions[r];
    const std::string file = "regions/" + reg.name + ".vtp";
    fs::create_directories(out.file("regions"));
    write_named_surface(out.file(file), reg.surface, "region_name", reg.name, "the cartilage region this surface encloses");
    later.push_back({file, reg.name});
    regions.push_back({{"name", reg.name}, {"material", reg.material}, {"bones", {reg.bone_a, reg.bone_b}}, {"surface", file}});
  }
  j["regions"] = regions;
  if (tpl.tissue.mesh.num_tets() > 0) {
    write_vtu(out.file("tissue.vtu"), tissue_grid(tpl, tpl.tissue.mesh.nodes, kTemplateFrame));
    write_named_surface(out.file("skin.vtp"), tpl.tissue.skin, "surface_name", "skin", "the outer surface of the soft tissue");
    j["tissue"] = {{"mesh", "tissue.vtu"}, {"skin", "skin.vtp"}, {"node_bone_field", "embedded_bone_id"}, {"region_field", "region_id"}};
    pvd.push_back({"tissue.vtu", 0.0, static_cast<int>(pvd.size()), "tissue"});
    pvd.push_back({"skin.vtp", 0.0, static_cast<int>(pvd.size()), "skin"});
  }
  for (const auto& [file, name] : later) pvd.push_back({file, 0.0, static_cast<int>(pvd.size()), name});
  write_vtp(out.file("landmarks.vtp"), landmarks_polydata(template_landmarks(tpl, "template"), kTemplateFrame));
  pvd.push_back({"landmarks.vtp", 0.0, static_cast<int>(pvd.size()), "landmarks"});
  out.write("template.json", j.dump(1) + "\n");
  out.write("anatomy.json", measures_json(measure_template(tpl)).dump(2) + "\n");
  write_pvd(out.file("template.pvd"), pvd);
  out.write("frontal.svg", template_svg(tpl, true));
  out.write("sagittal.svg", template_svg(tpl, false));
}

namespace {

// The files of a template folder on disk.
class FolderFiles : public TemplateFiles {
 public:
  explicit FolderFiles(fs::path dir) : dir_(std::move(dir)) {}
  std::string name(const std::string& rel) const override { return display_path(dir_ / rel); }
  std::string problem(const std::string& rel) const override {
    struct stat st {};
    if (::stat((dir_ / rel).c_str(), &st) != 0) return "no such file";
    if (!S_ISREG(st.st_mode)) return "is not a regular file";
    return "";
  }
  TriangleMesh surface(const std::string& rel) const override { return read_surface(dir_ / rel); }
  TetGrid tissue(const std::string& rel) const override { return read_vtu(dir_ / rel); }

 private:
  fs::path dir_;
};

}  // namespace

TorsoTemplate read_template(const fs::path& dir) {
  const fs::path jfile = dir / "template.json";
  if (!fs::is_directory(dir)) throw InputError(display_path(dir), "", "is not a template folder");
  return template_from_json(read_input_file(jfile, std::size_t{256} << 20), display_path(jfile), FolderFiles(dir));
}

}  // namespace torsomorph
