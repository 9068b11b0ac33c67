#include "experiments/output/model_output.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "core/units.h"
#include "experiments/metrics/metrics.h"
#include "experiments/output/view_script.h"

namespace torsomorph {

const char* const kCaseFrame =
    "case frame: x patient's left, y superior, z anterior, mm; x = 0 and y = 0 at the frontal radiograph's "
    "top-left pixel (x grows towards the patient's left, y upwards, so the body lies at negative y), z = 0 at "
    "the sagittal radiograph's left edge (docs/case-format.md)";

namespace {


Eigen::VectorXd as_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

std::string body_name(const TorsoModel& model, int body) {
  const auto& bones = model.template_data().bones;
  return body >= 0 && body < static_cast<int>(bones.size()) ? bones[static_cast<size_t>(body)].name : "world";
}

}  // namespace

const char* view_script() { return kViewScript; }

std::vector<Pose> bone_poses_mm(const TorsoModel& model, const Configuration& q) {
  std::vector<Pose> poses;
  for (size_t b = 0; b < model.template_data().bones.size(); ++b) {
    Pose p = q.body(static_cast<int>(b));
    p.t *= kMillimetresPerMetre;
    poses.push_back(p);
  }
  return poses;
}

void add_tissue_mechanics(TetGrid& g, const EmbeddedTissue& tissue, const Configuration& q) {
  const TetElasticity& fem = tissue.elasticity();
  const Eigen::Matrix3Xd x = tissue.node_positions(q);
  std::vector<double> psi(static_cast<size_t>(fem.mesh().num_tets())), J(psi.size());
  for (int e = 0; e < fem.mesh().num_tets(); ++e) {
    const Matrix3x4d xe = fem.gather(e, x);
    psi[static_cast<size_t>(e)] = std::max(0.0, fem.energy_density(e, xe));
    J[static_cast<size_t>(e)] = fem.deformation_gradient(e, xe).determinant();
  }
  g.cell_data.push_back(DataField::scalar("strain_energy_density_J_per_m3", as_vector(psi)));
  g.cell_data.push_back(DataField::scalar("volume_ratio", as_vector(J)));
  describe_array(g.field_data, "strain_energy_density_J_per_m3", "J/m^3",
                 "Stable Neo-Hookean strain energy per rest volume (clamped at 0 against round-off)");
  describe_array(g.field_data, "volume_ratio", "1", "det F, the tetrahedron's volume over its rest volume (<= 0: inverted)");
}

TetGrid tissue_grid(const EmbeddedTissue& tissue, const Configuration& q, const std::string& frame) {
  const TetMesh& mesh = tissue.elasticity().mesh();
  TetGrid g;
  g.points = kMillimetresPerMetre * tissue.node_positions(q);
  g.tets = mesh.tets;
  describe_frame(g.field_data, frame);
  const Eigen::Matrix3Xd rest = kMillimetresPerMetre * mesh.nodes;
  g.point_data = {DataField::vectors("displacement_mm", g.points - rest), DataField::vectors("rest_position_mm", rest)};
  Eigen::VectorXd bone(mesh.num_nodes());
  for (int n = 0; n < mesh.num_nodes(); ++n) bone(n) = tissue.node_body(n);
  g.point_data.push_back(DataField::scalar("embedded_bone_id", bone, true));
  g.cell_data.push_back(DataField::scalar("region_id", mesh.region.cast<double>(), true));
  describe_arrays(g.field_data, {
      {"displacement_mm", "mm", "position minus rest position"},
      {"rest_position_mm", "mm", "position at rest"},
      {"embedded_bone_id", "index", "the body the node is embedded in, -1 for a free node"},
      {"region_id", "index", "the material of the tetrahedron"},
  });
  add_tissue_mechanics(g, tissue, q);
  return g;
}

PolyData targets_polydata(const TorsoModel& model, const TargetSprings& targets, const Configuration& q, const std::string& frame) {
  const int n = targets.size();
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return targets.element(a).a.body < targets.element(b).a.body; });
  PolyData d;
  d.points.resize(3, 2 * n);
  d.lines.resize(2, n);
  Eigen::Matrix3Xd axis_y(3, 2 * n);
  std::vector<double> role(static_cast<size_t>(2 * n)), terr, rerr;
  std::vector<std::string> role_name, names, bones;
  for (int k = 0; k < n; ++k) {
    const int i = order[static_cast<size_t>(k)];
    const auto& e = targets.element(i);
    const Pose fitted = body_pose(q, e.a.body) * e.a.X_BF;
    const Pose target = e.b.X_BF;
    d.points.col(2 * k) = fitted.t * kMillimetresPerMetre;
    d.points.col(2 * k + 1) = target.t * kMillimetresPerMetre;
    axis_y.col(2 * k) = fitted.R.col(1);
    axis_y.col(2 * k + 1) = target.R.col(1);
    role[static_cast<size_t>(2 * k)] = 0;
    role[static_cast<size_t>(2 * k + 1)] = 1;
    role_name.insert(role_name.end(), {"fitted", "target"});
    d.lines.col(k) = Eigen::Vector2i(2 * k, 2 * k + 1);
    const Vector6d res = targets.residual(q, i);
    terr.push_back(res.head<3>().norm() * kMillimetresPerMetre);
    rerr.push_back(res.tail<3>().norm() / kDegree);
    names.push_back(e.name);
    bones.push_back(body_name(model, e.a.body));
  }
  describe_frame(d.field_data, frame);
  d.point_data = {DataField::scalar("role_id", as_vector(role), true), DataField::vectors("superior_axis", axis_y)};
  d.point_strings = {{"role_name", role_name}};
  d.cell_data = {DataField::scalar("translation_error_mm", as_vector(terr)), DataField::scalar("rotation_error_deg", as_vector(rerr))};
  d.cell_strings = {{"target_name", names}, {"bone_name", bones}};
  d.field_data.strings.push_back({"role_names", {"fitted", "target"}});
  describe_arrays(d.field_data, {
      {"role_id", "index", "0: the fitted frame (a line's first point), 1: its target (the second)"},
      {"role_name", "name", "fitted or target"},
      {"role_names", "name", "role names indexed by role_id"},
      {"superior_axis", "1", "the frame's y axis (unit; superior at rest)"},
      {"translation_error_mm", "mm", "distance from the fitted frame's origin to the target's"},
      {"rotation_error_deg", "deg", "rotation angle from the fitted frame to the target's"},
      {"target_name", "name", "the target spring (the vertebra or pelvis it pulls)"},
      {"bone_name", "name", "the bone the spring pulls"},
  });
  return d;
}

PolyData joints_polydata(const TorsoModel& model, const Configuration& q, const std::string& frame) {
  const CompliantJoints& joints = model.joints();
  std::map<std::string, const TemplateJoint*> by_name;
  for (const TemplateJoint& j : model.template_data().joints) by_name[j.name] = &j;
  const int n = joints.size();
  PolyData d;
  d.points.resize(3, n);
  d.vertex_cells = true;
  std::vector<double> energy, trans, rot, kind_id;
  std::vector<std::string> names, kinds, bone_a, bone_b, kind_names;
  for (int i = 0; i < n; ++i) {
    const auto& e = joints.element(i);
    d.points.col(i) = world_pose(q, e.a).t * kMillimetresPerMetre;
    energy.push_back(joints.element_energy(q, i));
    const Vector6d res = joints.residual(q, i);
    trans.push_back(res.head<3>().norm() * kMillimetresPerMetre);
    rot.push_back(res.tail<3>().norm() / kDegree);
    const auto it = by_name.find(e.name);
    const std::string kind = it == by_name.end() ? std::string("joint") : joint_kind_name(it->second->kind);
    auto k = std::find(kind_names.begin(), kind_names.end(), kind);
    if (k == kind_names.end()) k = kind_names.insert(kind_names.end(), kind);
    kind_id.push_back(static_cast<double>(k - kind_names.begin()));
    names.push_back(e.name);
    kinds.push_back(kind);
    bone_a.push_back(body_name(model, e.a.body));
    bone_b.push_back(body_name(model, e.b.body));
  }
  describe_frame(d.field_data, frame);
  d.point_data = {DataField::scalar("energy_J", as_vector(energy)), DataField::scalar("translation_mm", as_vector(trans)),
                  DataField::scalar("rotation_deg", as_vector(rot)), DataField::scalar("joint_kind_id", as_vector(kind_id), true)};
  d.point_strings = {{"joint_name", names}, {"joint_kind", kinds}, {"bone_a", bone_a}, {"bone_b", bone_b}};
  d.field_data.strings.push_back({"joint_kinds", kind_names});
  describe_arrays(d.field_data, {
      {"energy_J", "J", "the joint's elastic energy"},
      {"translation_mm", "mm", "relative translation of the joint's two frames"},
      {"rotation_deg", "deg", "relative rotation angle of the joint's two frames"},
      {"joint_kind_id", "index", "index into joint_kinds"},
      {"joint_kinds", "name", "joint kinds indexed by joint_kind_id (costal_cartilage: cartilage as joints, a fit without soft tissue)"},
      {"joint_name", "name", "the joint"},
      {"joint_kind", "name", "intervertebral, lumbosacral, costovertebral, costotransverse, costal_cartilage"},
      {"bone_a", "name", "the joint's first bone (the point lies on its frame)"},
      {"bone_b", "name", "the joint's second bone"},
  });
  return d;
}

TissueSurfaces deformed_tissue_surfaces(const TorsoModel& model, const Configuration& q, const std::string& frame) {
  TissueSurfaces s;
  if (const EmbeddedTissue* tissue = model.tissue()) {
    std::tie(s.skin, s.cartilage) = tissue_surfaces(model.template_data(), kMillimetresPerMetre * tissue->node_positions(q), bone_poses_mm(model, q), frame);
  }
  return s;
}

ModelFiles write_model_files(const TorsoModel& model, const TargetSprings& targets, const Configuration& q,
                             const std::vector<NamedPoint>& extra_landmarks,
                             const std::string& frame, const std::function<std::filesystem::path(const std::string&)>& file,
                             const TissueSurfaces& surfaces) {
  const TorsoTemplate& rest = model.template_data();
  ModelFiles written;
  std::vector<PvdEntry>& pvd = written.pvd;
  auto add = [&](const std::string& name, const std::string& label) {
    pvd.push_back({name, 0.0, static_cast<int>(pvd.size()), label});
  };
  write_vtp(file("bones.vtp"), bones_polydata(rest, bone_poses_mm(model, q), frame));
  add("bones.vtp", "bones");
  if (const EmbeddedTissue* tissue = model.tissue()) {
    const Eigen::Matrix3Xd nodes = kMillimetresPerMetre * tissue->node_positions(q);
    TetGrid g = tissue_grid(rest, nodes, frame);
    add_tissue_mechanics(g, *tissue, q);
    write_vtu(file("tissue.vtu"), g);
    add("tissue.vtu", "tissue");
    write_vtp(file("skin.vtp"), surfaces.skin);
    add("skin.vtp", "skin");
    if (surfaces.cartilage.triangles.cols() > 0) {  // a custom template may have no cartilage
      write_vtp(file("cartilage.vtp"), surfaces.cartilage);
      add("cartilage.vtp", "cartilage");
    }
  }
  if (targets.size() > 0) {  // a phantom's truth has none
    write_vtp(file("targets.vtp"), targets_polydata(model, targets, q, frame));
    add("targets.vtp", "targets");
  }
  write_vtp(file("joints.vtp"), joints_polydata(model, q, frame));
  add("joints.vtp", "joints");
  std::vector<NamedPoint> landmarks = extra_landmarks;
  for (const Landmark& l : moved_landmarks(rest, q)) landmarks.push_back({l.name, "fitted", l.bone, l.position});
  write_vtp(file("landmarks.vtp"), landmarks_polydata(landmarks, frame));
  add("landmarks.vtp", "landmarks");
  return written;
}

}  // namespace torsomorph
