#include "experiments/output/model_output.h"

#include <stdexcept>

namespace torsomorph {

PolyData bones_polydata(const std::vector<TriangleMesh>& rest_surfaces, const std::vector<Pose>& rest_poses,
                        const Configuration& q) {
  if (rest_surfaces.size() != rest_poses.size() || static_cast<int>(rest_poses.size()) > q.num_bodies()) {
    throw std::invalid_argument("bones_polydata: surfaces, rest poses and bodies do not match");
  }
  std::vector<const TriangleMesh*> parts;
  for (const TriangleMesh& m : rest_surfaces) parts.push_back(&m);
  const TriangleMesh all = merged(parts);
  PolyData d;
  d.points.resize(3, all.num_vertices());
  d.triangles = all.triangles;
  Eigen::VectorXd point_bone(all.num_vertices()), cell_bone(all.num_triangles());
  Eigen::Matrix3Xd displacement(3, all.num_vertices());
  int v = 0, t = 0;
  for (size_t b = 0; b < rest_surfaces.size(); ++b) {
    const Pose moved = q.body(static_cast<int>(b)) * rest_poses[b].inverse();
    for (int i = 0; i < rest_surfaces[b].num_vertices(); ++i, ++v) {
      const Eigen::Vector3d x0 = rest_surfaces[b].vertices.col(i);
      const Eigen::Vector3d x = moved.apply(x0);
      d.points.col(v) = kMillimetresPerMetre * x;
      displacement.col(v) = kMillimetresPerMetre * (x - x0);
      point_bone(v) = static_cast<double>(b);
    }
    for (int k = 0; k < rest_surfaces[b].num_triangles(); ++k, ++t) cell_bone(t) = static_cast<double>(b);
  }
  d.point_data = {DataField::scalar("bone_id", point_bone, true), DataField::vectors("displacement", displacement)};
  d.cell_data = {DataField::scalar("bone_id", cell_bone, true)};
  return d;
}

TetGrid tissue_grid(const EmbeddedTissue& tissue, const Configuration& q) {
  const TetElasticity& fem = tissue.elasticity();
  const TetMesh& mesh = fem.mesh();
  const Eigen::Matrix3Xd x = tissue.node_positions(q);
  TetGrid g;
  g.points = kMillimetresPerMetre * x;
  g.tets = mesh.tets;
  Eigen::VectorXd bone(mesh.num_nodes());
  for (int n = 0; n < mesh.num_nodes(); ++n) bone(n) = tissue.node_body(n);
  g.point_data = {DataField::vectors("displacement", kMillimetresPerMetre * (x - mesh.nodes)),
                  DataField::scalar("bone", bone, true)};
  Eigen::VectorXd region(mesh.num_tets()), psi(mesh.num_tets()), J(mesh.num_tets());
  for (int e = 0; e < mesh.num_tets(); ++e) {
    const Matrix3x4d xe = fem.gather(e, x);
    region(e) = mesh.region(e);
    psi(e) = fem.energy_density(e, xe);
    J(e) = fem.deformation_gradient(e, xe).determinant();
  }
  g.cell_data = {DataField::scalar("region", region, true), DataField::scalar("strain_energy_density", psi),
                 DataField::scalar("J", J)};
  return g;
}

}  // namespace torsomorph
