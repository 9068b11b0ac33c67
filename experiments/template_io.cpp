#include "experiments/template_io.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/so3.h"
#include "experiments/json_reader.h"
#include "experiments/output_dir.h"
#include "experiments/template_svg.h"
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
          {"rotation_vector_deg", vec(log_so3(X.R) * 180.0 / 3.14159265358979323846)}};
}

// The template format's pieces on top of the shared reader: keyed look-ups and poses.
struct Reader : JsonReader {
  using JsonReader::JsonReader;
  const json& at(const json& j, const std::string& key, const std::string& path) const { return required(j, key, path); }
  double number(const json& j, const std::string& key, const std::string& path) const {
    return JsonReader::number(at(j, key, path), join(path, key));
  }
  std::string text(const json& j, const std::string& key, const std::string& path) const {
    return JsonReader::text(at(j, key, path), join(path, key));
  }
  using JsonReader::number;
  using JsonReader::text;
  Pose pose(const json& j, const std::string& path) const {
    Pose X;
    X.t = vector3(at(j, "origin_mm", path), path + ".origin_mm");
    const json& R = at(j, "rotation", path);
    if (!R.is_array() || R.size() != 3) fail(path + ".rotation", "must be 3 rows of 3 numbers");
    for (int i = 0; i < 3; ++i) X.R.row(i) = vector3(R[static_cast<size_t>(i)], index(path + ".rotation", static_cast<size_t>(i)));
    if ((X.R.transpose() * X.R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || X.R.determinant() < 0.0) {
      fail(path + ".rotation", "is not a rotation matrix");
    }
    return X;
  }
};

json points_json(const std::vector<Eigen::Vector3d>& p) {
  json a = json::array();
  for (const auto& x : p) a.push_back(vec(x));
  return a;
}

}  // namespace

void write_template(const TorsoTemplate& tpl, const fs::path& dir) {
  OutputDir out(dir);
  json j;
  j["format"] = "torsomorph-template/1";
  j["generator"] = tpl.generator;
  j["units"] = {{"length", "mm"}, {"translational_stiffness", "N/m"}, {"rotational_stiffness", "N m/rad"},
                {"youngs_modulus", "Pa"}};
  const TemplateParameters& p = tpl.parameters;
  j["parameters"] = {{"age_years", p.age_years},       {"stature_mm", p.stature_mm},
                     {"rib_cage_width_mm", p.rib_cage_width_mm}, {"kyphosis_deg", p.kyphosis_deg},
                     {"lordosis_deg", p.lordosis_deg}, {"resolution", p.resolution},
                     {"max_tet_volume_mm3", p.max_tet_volume_mm3}};
  std::vector<PvdEntry> pvd;
  json bones = json::array();
  fs::create_directories(out.file("bones"));
  for (size_t b = 0; b < tpl.bones.size(); ++b) {
    const TemplateBone& bone = tpl.bones[b];
    json e = {{"name", bone.name}, {"kind", bone.kind}, {"frame", pose_json(bone.frame)},
              {"surface", "bones/" + bone.name + ".vtp"}};
    write_surface_vtp(out.file("bones/" + bone.name + ".vtp"), bone.surface);
    json cores = json::array();
    for (size_t c = 0; c < bone.cores.size(); ++c) {
      const std::string file = "bones/" + bone.name + ".core" + std::to_string(c) + ".vtp";
      write_surface_vtp(out.file(file), bone.cores[c]);
      cores.push_back(file);
    }
    e["cores"] = cores;
    e["anchors_mm"] = points_json(bone.anchors);
    bones.push_back(e);
    pvd.push_back({"bones/" + bone.name + ".vtp", 0.0, static_cast<int>(b), bone.name});
  }
  j["bones"] = bones;
  json joints = json::array();
  for (const TemplateJoint& t : tpl.joints) {
    joints.push_back({{"name", t.name},
                      {"kind", t.kind},
                      {"bones", {t.bone_a, t.bone_b}},
                      {"frame", pose_json(t.frame)},
                      {"stiffness", {{"translation_N_per_m", vec(t.stiffness.head<3>())},
                                     {"rotation_Nm_per_rad", vec(t.stiffness.tail<3>())}}},
                      {"replaces_tissue", t.replaces_tissue},
                      {"source", t.source}});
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
    write_surface_vtp(out.file(file), reg.surface);
    regions.push_back({{"name", reg.name}, {"material", reg.material}, {"bones", {reg.bone_a, reg.bone_b}}, {"surface", file}});
  }
  j["regions"] = regions;
  if (tpl.tissue.mesh.num_tets() > 0) {
    TetGrid g;
    g.points = tpl.tissue.mesh.nodes;
    g.tets = tpl.tissue.mesh.tets;
    Eigen::VectorXd region = tpl.tissue.mesh.region.cast<double>();
    Eigen::VectorXd bone(tpl.tissue.mesh.num_nodes());
    for (int n = 0; n < bone.size(); ++n) bone(n) = tpl.tissue.node_bone[static_cast<size_t>(n)];
    g.cell_data = {DataField::scalar("region", region, true)};
    g.point_data = {DataField::scalar("bone", bone, true)};
    write_vtu(out.file("tissue.vtu"), g);
    write_surface_vtp(out.file("skin.vtp"), tpl.tissue.skin);
    j["tissue"] = {{"mesh", "tissue.vtu"}, {"skin", "skin.vtp"}, {"node_bone_field", "bone"}, {"region_field", "region"}};
    pvd.push_back({"tissue.vtu", 0.0, static_cast<int>(tpl.bones.size()), "tissue"});
  }
  out.write("template.json", j.dump(1) + "\n");
  write_pvd(out.file("template.pvd"), pvd);
  out.write("frontal.svg", template_svg(tpl, true));
  out.write("sagittal.svg", template_svg(tpl, false));
  out.commit();
}

TorsoTemplate read_template(const fs::path& dir) {
  const fs::path jfile = dir / "template.json";
  const Reader rd(jfile.string());
  if (!fs::is_directory(dir)) throw InputError(dir.string(), "", "is not a template folder");
  if (!fs::exists(jfile)) throw InputError(jfile.string(), "", "no such file");
  std::ifstream in(jfile);
  std::stringstream text;
  text << in.rdbuf();
  const json j = rd.parse(text.str());
  rd.object(j, "");
  if (rd.text(j, "format", "") != "torsomorph-template/1") rd.fail("format", "must be \"torsomorph-template/1\"");
  TorsoTemplate t;
  t.generator = j.contains("generator") ? rd.text(j["generator"], "generator") : "custom";
  if (j.contains("parameters")) {
    const json& p = rd.object(j["parameters"], "parameters");
    auto param = [&](const char* key, double& v) {
      if (p.contains(key)) v = rd.number(p[key], std::string("parameters.") + key);
    };
    param("age_years", t.parameters.age_years);
    param("stature_mm", t.parameters.stature_mm);
    param("rib_cage_width_mm", t.parameters.rib_cage_width_mm);
    param("kyphosis_deg", t.parameters.kyphosis_deg);
    param("lordosis_deg", t.parameters.lordosis_deg);
    param("max_tet_volume_mm3", t.parameters.max_tet_volume_mm3);
    if (p.contains("resolution")) t.parameters.resolution = rd.text(p["resolution"], "parameters.resolution");
  }
  auto surface = [&](const std::string& rel, const std::string& path) {
    const fs::path f = dir / rel;
    TriangleMesh m;
    try {
      m = read_surface(f);
    } catch (const std::invalid_argument& e) {
      rd.fail(path, e.what());
    }
    const MeshCheck c = check_closed_manifold(m);
    if (!c.ok()) throw InputError(f.string(), path, "broken mesh: " + c.problem);
    if (!(signed_volume(m) > 0.0)) throw InputError(f.string(), path, "broken mesh: encloses a negative volume");
    return m;
  };
  const json& bones = rd.array(rd.at(j, "bones", ""), "bones");
  if (bones.empty()) rd.fail("bones", "must not be empty");
  std::set<std::string> names;
  for (size_t i = 0; i < bones.size(); ++i) {
    const std::string path = "bones[" + std::to_string(i) + "]";
    TemplateBone b;
    b.name = rd.text(bones[i], "name", path);
    if (!names.insert(b.name).second) rd.fail(path + ".name", "bone '" + b.name + "' is listed twice");
    b.kind = rd.text(bones[i], "kind", path);
    b.frame = rd.pose(rd.at(bones[i], "frame", path), path + ".frame");
    b.surface = surface(rd.text(bones[i], "surface", path), path + ".surface");
    if (bones[i].contains("cores")) {
      const json& cores = rd.array(bones[i]["cores"], path + ".cores");
      for (size_t c = 0; c < cores.size(); ++c) {
        const std::string cp = rd.index(path + ".cores", c);
        b.cores.push_back(surface(rd.text(cores[c], cp), cp));
      }
    }
    if (bones[i].contains("anchors_mm")) {
      const json& anchors = rd.array(bones[i]["anchors_mm"], path + ".anchors_mm");
      for (size_t a = 0; a < anchors.size(); ++a) b.anchors.push_back(rd.vector3(anchors[a], rd.index(path + ".anchors_mm", a)));
    }
    t.bones.push_back(std::move(b));
  }
  const json& joints = rd.array(rd.at(j, "joints", ""), "joints");
  for (size_t i = 0; i < joints.size(); ++i) {
    const std::string path = "joints[" + std::to_string(i) + "]";
    TemplateJoint jt;
    jt.name = rd.text(joints[i], "name", path);
    jt.kind = rd.text(joints[i], "kind", path);
    const json& jb = rd.at(joints[i], "bones", path);
    if (!jb.is_array() || jb.size() != 2 || !jb[0].is_string() || !jb[1].is_string()) rd.fail(path + ".bones", "must name two bones");
    jt.bone_a = jb[0].get<std::string>();
    jt.bone_b = jb[1].get<std::string>();
    for (int k = 0; k < 2; ++k) {
      const std::string& n = k == 0 ? jt.bone_a : jt.bone_b;
      if (!names.count(n)) rd.fail(path + ".bones[" + std::to_string(k) + "]", "names unknown bone '" + n + "'");
    }
    jt.frame = rd.pose(rd.at(joints[i], "frame", path), path + ".frame");
    const json& st = rd.at(joints[i], "stiffness", path);
    jt.stiffness << rd.vector3(rd.at(st, "translation_N_per_m", path + ".stiffness"), path + ".stiffness.translation_N_per_m"),
        rd.vector3(rd.at(st, "rotation_Nm_per_rad", path + ".stiffness"), path + ".stiffness.rotation_Nm_per_rad");
    if (jt.stiffness.minCoeff() < 0.0) rd.fail(path + ".stiffness", "must not be negative");
    if (joints[i].contains("replaces_tissue")) jt.replaces_tissue = rd.boolean(joints[i]["replaces_tissue"], path + ".replaces_tissue");
    if (joints[i].contains("source")) jt.source = rd.text(joints[i]["source"], path + ".source");
    t.joints.push_back(jt);
  }
  const json& landmarks = rd.array(rd.at(j, "landmarks", ""), "landmarks");
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const std::string path = "landmarks[" + std::to_string(i) + "]";
    Landmark l;
    l.name = rd.text(landmarks[i], "name", path);
    l.bone = rd.text(landmarks[i], "bone", path);
    if (!names.count(l.bone)) rd.fail(path + ".bone", "names unknown bone '" + l.bone + "'");
    l.position = rd.vector3(rd.at(landmarks[i], "position_mm", path), path + ".position_mm");
    if (landmarks[i].contains("normal")) l.normal = rd.vector3(landmarks[i]["normal"], path + ".normal");
    if (landmarks[i].contains("width_mm")) l.width = rd.number(landmarks[i]["width_mm"], path + ".width_mm");
    if (landmarks[i].contains("depth_mm")) l.depth = rd.number(landmarks[i]["depth_mm"], path + ".depth_mm");
    t.landmarks.push_back(l);
  }
  // The landmarks metrics.md needs, for every bone of the template that carries them.
  for (const TemplateBone& b : t.bones) {
    std::vector<std::string> need;
    if (b.kind == "vertebra") need = {".center", ".upper_endplate", ".lower_endplate", ".border_left", ".border_right"};
    else if (b.kind == "rib") need = {".head", ".neck"};
    else if (b.kind == "sternum") need = {".notch"};
    else if (b.kind == "pelvis") need = {".S1", ".iliac_crest_left", ".iliac_crest_right"};
    for (const std::string& suffix : need) {
      if (!t.landmark(b.name + suffix)) rd.fail("landmarks", "missing landmark '" + b.name + suffix + "'");
    }
  }
  if (j.contains("materials")) {
    rd.array(j["materials"], "materials");
    for (size_t i = 0; i < j["materials"].size(); ++i) {
      const std::string path = "materials[" + std::to_string(i) + "]";
      t.tissue.materials.push_back({rd.text(j["materials"][i], "name", path), rd.number(j["materials"][i], "youngs_modulus_Pa", path),
                                    rd.number(j["materials"][i], "poisson_ratio", path)});
    }
  }
  if (j.contains("regions")) {
    rd.array(j["regions"], "regions");
    for (size_t i = 0; i < j["regions"].size(); ++i) {
      const std::string path = "regions[" + std::to_string(i) + "]";
      const json& r = j["regions"][i];
      TissueRegion reg;
      reg.name = rd.text(r, "name", path);
      if (r.contains("material")) reg.material = static_cast<int>(rd.number(r["material"], path + ".material", 0, 100));
      if (r.contains("bones")) {
        const json& rb = rd.array(r["bones"], path + ".bones");
        if (rb.size() != 2) rd.fail(path + ".bones", "must name two bones");
        reg.bone_a = rd.text(rb[0], path + ".bones[0]");
        reg.bone_b = rd.text(rb[1], path + ".bones[1]");
      }
      reg.surface = surface(rd.text(r, "surface", path), path + ".surface");
      t.tissue.regions.push_back(std::move(reg));
    }
  }
  if (j.contains("tissue")) {
    const json& tj = rd.object(j["tissue"], "tissue");
    const fs::path vtu = dir / rd.text(tj, "mesh", "tissue");
    TetGrid g;
    try {
      g = read_vtu(vtu);
    } catch (const std::invalid_argument& e) {
      rd.fail("tissue.mesh", e.what());
    }
    t.tissue.mesh.nodes = g.points;
    t.tissue.mesh.tets = g.tets;
    const DataField* region = g.cell_field(tj.contains("region_field") ? rd.text(tj["region_field"], "tissue.region_field") : "region");
    const DataField* bone = g.point_field(tj.contains("node_bone_field") ? rd.text(tj["node_bone_field"], "tissue.node_bone_field") : "bone");
    if (!region) throw InputError(vtu.string(), "tissue.region_field", "cell data 'region' is missing");
    if (!bone) throw InputError(vtu.string(), "tissue.node_bone_field", "point data 'bone' is missing");
    t.tissue.mesh.region = region->values.row(0).transpose().cast<int>();
    t.tissue.node_bone.resize(static_cast<size_t>(g.points.cols()));
    for (int n = 0; n < g.points.cols(); ++n) {
      const int b = static_cast<int>(bone->values(0, n));
      if (b < -1 || b >= static_cast<int>(t.bones.size())) {
        throw InputError(vtu.string(), "tissue.node_bone_field", "node " + std::to_string(n) + " names bone " + std::to_string(b));
      }
      t.tissue.node_bone[static_cast<size_t>(n)] = b;
    }
    for (int e = 0; e < t.tissue.mesh.num_tets(); ++e) {
      if (t.tissue.mesh.region(e) < 0 || t.tissue.mesh.region(e) >= static_cast<int>(t.tissue.materials.size())) {
        throw InputError(vtu.string(), "tissue.region_field", "element " + std::to_string(e) + " has a region without material");
      }
    }
    if (tj.contains("skin")) t.tissue.skin = surface(rd.text(tj["skin"], "tissue.skin"), "tissue.skin");
  }
  return t;
}

}  // namespace torsomorph
