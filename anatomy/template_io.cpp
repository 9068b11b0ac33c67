#include "anatomy/template_io.h"

#include "core/units.h"
#include "anatomy/template_measures.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/so3.h"
#include "core/input_file.h"
#include "core/json_reader.h"
#include "core/output_dir.h"
#include "anatomy/generator_parts.h"
#include "anatomy/template_svg.h"
#include "anatomy/template_vtk.h"
#include "meshing/triangle_mesh.h"
#include "meshing/voxelize.h"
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

int segmentation_label(const std::string& c) {
  static const std::map<std::string, int> labels = [] {
    std::map<std::string, int> m = {{"sacrum", 25}, {"hip_left", 77}, {"hip_right", 78}, {"sternum", 116}, {"costal_cartilages", 117}};
    const char* levels[] = {"L5", "L4", "L3", "L2", "L1", "T12", "T11", "T10", "T9", "T8", "T7", "T6", "T5", "T4", "T3", "T2", "T1"};
    for (int i = 0; i < 17; ++i) m[std::string("vertebrae_") + levels[i]] = 27 + i;
    for (int n = 1; n <= 12; ++n) {
      m["rib_left_" + std::to_string(n)] = 91 + n;
      m["rib_right_" + std::to_string(n)] = 103 + n;
    }
    return m;
  }();
  const auto it = labels.find(c);
  return it == labels.end() ? 0 : it->second;
}

bool is_nifti_name(const fs::path& file) {
  const std::string name = file.filename().string();
  const auto ends = [&](const std::string& e) { return name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0; };
  return ends(".nii") || ends(".nii.gz");
}

Eigen::Matrix4d template_to_ras() {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = -1.0;  // right = -left
  m(1, 2) = 1.0;   // anterior = z
  m(2, 1) = 1.0;   // superior = y
  m(3, 3) = 1.0;
  return m;
}

std::map<int, size_t> write_template_segmentation(const TorsoTemplate& tpl, const fs::path& file, double spacing, bool overwrite,
                                                  const std::string& option) {
  if (!is_nifti_name(file)) throw InputError(display_path(file), option, "must name a .nii or .nii.gz file");
  check_output_file(file, overwrite, option);
  Eigen::AlignedBox3d box;
  for (const TemplateBone& b : tpl.bones) box.extend(b.surface.bounds());
  for (const TissueRegion& r : tpl.tissue.regions) box.extend(r.surface.bounds());
  LabelVolume v = empty_volume(box, spacing, 2.0 * spacing);
  std::map<int, size_t> counts;
  for (const TissueRegion& r : tpl.tissue.regions) fill_surface(v, r.surface, 117);  // bones below take their voxels back
  for (const TemplateBone& b : tpl.bones) {
    if (b.kind != BoneKind::kPelvis) {
      fill_surface(v, b.surface, static_cast<std::uint8_t>(segmentation_label(segmentation_class(b))));
      continue;
    }
    // The pelvis in three parts, by distance from the midline (the template's x = L5's).
    LabelVolume part = v;
    std::fill(part.labels.begin(), part.labels.end(), 0);
    fill_surface(part, b.surface, 1);
    const Landmark* l5 = tpl.landmark("L5.center");
    const Landmark* left = tpl.landmark("L5.border_left");
    const Landmark* right = tpl.landmark("L5.border_right");
    const double s = tpl.parameters.stature_mm / generator::kAdultStature;
    const double mid = l5 ? l5->position.x() : 0.0;
    const double half = left && right ? 1.05 * 0.5 * (left->position - right->position).norm() + 10.0 * s : 35.0 * s;
    for (int k = 0; k < v.dims.z(); ++k) {
      for (int j = 0; j < v.dims.y(); ++j) {
        for (int i = 0; i < v.dims.x(); ++i) {
          const size_t n = v.index(i, j, k);
          if (!part.labels[n]) continue;
          const double x = v.centre(i, j, k).x() - mid;
          v.labels[n] = static_cast<std::uint8_t>(std::abs(x) <= half ? 25 : x > 0.0 ? 77 : 78);  // +x: the patient's left
        }
      }
    }
  }
  for (std::uint8_t l : v.labels) {
    if (l) ++counts[l];
  }
  // Voxel indices (i, j, k) along the template's x, y, z, then to RAS.
  Eigen::Matrix4d to_template = Eigen::Matrix4d::Identity();
  to_template.block<3, 3>(0, 0) *= spacing;
  to_template.block<3, 1>(0, 3) = v.origin;
  const fs::path tmp = fs::temp_directory_path() / ("torsomorph-segmentation-" + std::to_string(::getpid()) + file.filename().string());
  write_nifti_labels(tmp, v, template_to_ras() * to_template);
  std::string bytes;
  try {
    bytes = read_input_file(tmp, std::size_t{1} << 31);
  } catch (...) {
    fs::remove(tmp);
    throw;
  }
  fs::remove(tmp);
  write_file_atomically(file, bytes, overwrite, option);
  return counts;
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
