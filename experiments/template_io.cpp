#include "experiments/template_io.h"

#include <cmath>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/so3.h"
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

// Reading with errors that name the file and the JSON path.
struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& path, const std::string& problem) const { throw InputError(file, path, problem); }
  const json& at(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) fail(path.empty() ? key : path + "." + key, "is missing");
    return j.at(key);
  }
  double number(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(path + "." + key, "must be a finite number");
    return v.get<double>();
  }
  std::string text(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    if (!v.is_string()) fail(path + "." + key, "must be a string");
    return v.get<std::string>();
  }
  Eigen::Vector3d vector(const json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3) fail(path, "must be an array of 3 numbers");
    Eigen::Vector3d x;
    for (int i = 0; i < 3; ++i) {
      if (!v[static_cast<size_t>(i)].is_number()) fail(path + "[" + std::to_string(i) + "]", "must be a number");
      x(i) = v[static_cast<size_t>(i)].get<double>();
    }
    if (!x.allFinite()) fail(path, "must be finite");
    return x;
  }
  Pose pose(const json& j, const std::string& path) const {
    Pose X;
    X.t = vector(at(j, "origin_mm", path), path + ".origin_mm");
    const json& R = at(j, "rotation", path);
    if (!R.is_array() || R.size() != 3) fail(path + ".rotation", "must be 3 rows of 3 numbers");
    for (int i = 0; i < 3; ++i) X.R.row(i) = vector(R[static_cast<size_t>(i)], path + ".rotation[" + std::to_string(i) + "]");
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
  Reader rd{jfile.string()};
  if (!fs::is_directory(dir)) throw InputError(dir.string(), "", "is not a template folder");
  if (!fs::exists(jfile)) throw InputError(jfile.string(), "", "no such file");
  json j;
  try {
    std::ifstream in(jfile);
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    rd.fail("", std::string("is not valid JSON: ") + e.what());
  }
  if (rd.text(j, "format", "") != "torsomorph-template/1") rd.fail("format", "must be \"torsomorph-template/1\"");
  TorsoTemplate t;
  t.generator = j.value("generator", "custom");
  if (j.contains("parameters") && j["parameters"].is_object()) {
    const json& p = j["parameters"];
    t.parameters.age_years = p.value("age_years", t.parameters.age_years);
    t.parameters.stature_mm = p.value("stature_mm", t.parameters.stature_mm);
    t.parameters.rib_cage_width_mm = p.value("rib_cage_width_mm", t.parameters.rib_cage_width_mm);
    t.parameters.kyphosis_deg = p.value("kyphosis_deg", t.parameters.kyphosis_deg);
    t.parameters.lordosis_deg = p.value("lordosis_deg", t.parameters.lordosis_deg);
    t.parameters.resolution = p.value("resolution", t.parameters.resolution);
    t.parameters.max_tet_volume_mm3 = p.value("max_tet_volume_mm3", t.parameters.max_tet_volume_mm3);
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
  const json& bones = rd.at(j, "bones", "");
  if (!bones.is_array() || bones.empty()) rd.fail("bones", "must be a non-empty array");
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
      for (size_t c = 0; c < bones[i]["cores"].size(); ++c) {
        b.cores.push_back(surface(bones[i]["cores"][c].get<std::string>(), path + ".cores[" + std::to_string(c) + "]"));
      }
    }
    if (bones[i].contains("anchors_mm")) {
      for (size_t a = 0; a < bones[i]["anchors_mm"].size(); ++a) {
        b.anchors.push_back(rd.vector(bones[i]["anchors_mm"][a], path + ".anchors_mm[" + std::to_string(a) + "]"));
      }
    }
    t.bones.push_back(std::move(b));
  }
  const json& joints = rd.at(j, "joints", "");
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
    jt.stiffness << rd.vector(rd.at(st, "translation_N_per_m", path + ".stiffness"), path + ".stiffness.translation_N_per_m"),
        rd.vector(rd.at(st, "rotation_Nm_per_rad", path + ".stiffness"), path + ".stiffness.rotation_Nm_per_rad");
    if (jt.stiffness.minCoeff() < 0.0) rd.fail(path + ".stiffness", "must not be negative");
    jt.replaces_tissue = joints[i].value("replaces_tissue", false);
    jt.source = joints[i].value("source", "");
    t.joints.push_back(jt);
  }
  const json& landmarks = rd.at(j, "landmarks", "");
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const std::string path = "landmarks[" + std::to_string(i) + "]";
    Landmark l;
    l.name = rd.text(landmarks[i], "name", path);
    l.bone = rd.text(landmarks[i], "bone", path);
    if (!names.count(l.bone)) rd.fail(path + ".bone", "names unknown bone '" + l.bone + "'");
    l.position = rd.vector(rd.at(landmarks[i], "position_mm", path), path + ".position_mm");
    if (landmarks[i].contains("normal")) l.normal = rd.vector(landmarks[i]["normal"], path + ".normal");
    l.width = landmarks[i].value("width_mm", 0.0);
    l.depth = landmarks[i].value("depth_mm", 0.0);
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
    for (size_t i = 0; i < j["materials"].size(); ++i) {
      const std::string path = "materials[" + std::to_string(i) + "]";
      t.tissue.materials.push_back({rd.text(j["materials"][i], "name", path), rd.number(j["materials"][i], "youngs_modulus_Pa", path),
                                    rd.number(j["materials"][i], "poisson_ratio", path)});
    }
  }
  if (j.contains("regions")) {
    for (size_t i = 0; i < j["regions"].size(); ++i) {
      const std::string path = "regions[" + std::to_string(i) + "]";
      const json& r = j["regions"][i];
      TissueRegion reg;
      reg.name = rd.text(r, "name", path);
      reg.material = r.value("material", 1);
      if (r.contains("bones") && r["bones"].size() == 2) {
        reg.bone_a = r["bones"][0].get<std::string>();
        reg.bone_b = r["bones"][1].get<std::string>();
      }
      reg.surface = surface(rd.text(r, "surface", path), path + ".surface");
      t.tissue.regions.push_back(std::move(reg));
    }
  }
  if (j.contains("tissue")) {
    const json& tj = j["tissue"];
    const fs::path vtu = dir / rd.text(tj, "mesh", "tissue");
    TetGrid g;
    try {
      g = read_vtu(vtu);
    } catch (const std::invalid_argument& e) {
      rd.fail("tissue.mesh", e.what());
    }
    t.tissue.mesh.nodes = g.points;
    t.tissue.mesh.tets = g.tets;
    const DataField* region = g.cell_field(tj.value("region_field", "region"));
    const DataField* bone = g.point_field(tj.value("node_bone_field", "bone"));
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
    if (tj.contains("skin")) t.tissue.skin = surface(tj["skin"].get<std::string>(), "tissue.skin");
  }
  return t;
}

}  // namespace torsomorph
