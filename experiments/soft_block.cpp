#include "experiments/soft_block.h"

#include "core/so3.h"
#include "meshing/primitives.h"

namespace torsomorph {

SoftBlock make_soft_block(double max_tet_volume, const Eigen::Vector3d& pull, double twist) {
  SoftBlock b;
  const Eigen::Vector3d half(0.015, 0.015, 0.015);
  b.bone_names = {"bone_a", "bone_b"};
  b.bone_rest = {Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.06, 0.05, 0.05)},
                 Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.14, 0.05, 0.05)}};
  VolumeMeshInput in;
  in.outer = {"skin", box_surface(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0.1, 0.1), 4)};
  for (size_t i = 0; i < 2; ++i) {
    const Eigen::Vector3d c = b.bone_rest[i].t;
    b.bone_surfaces.push_back(box_surface(c - half, c + half, 2));
    in.holes.push_back({b.bone_names[i], b.bone_surfaces.back()});
  }
  TetgenOptions opt;
  opt.max_volume = max_tet_volume;
  b.volume = tetrahedralize(in, opt);
  std::vector<int> binding(static_cast<size_t>(b.volume.mesh.num_nodes()), kFreeNode);
  for (int n = 0; n < b.volume.mesh.num_nodes(); ++n) {
    if (b.volume.node_hole(n) >= 0) binding[static_cast<size_t>(n)] = b.volume.node_hole(n);
  }
  b.tissue = std::make_unique<EmbeddedTissue>(TetElasticity(b.volume.mesh, {Material::soft_tissue()}), binding, b.bone_rest);
  b.rest = Configuration(b.bone_rest, b.tissue->free_rest_positions());
  Pose target = b.bone_rest[0];
  target.t += pull;
  target.R = exp_so3(Eigen::Vector3d(0.0, twist, 0.0));
  b.targets.add("bone_a", Frame{0, Pose{}}, target,
                TargetWeights{Eigen::Vector3d::Constant(1e4), Eigen::Vector3d::Constant(10.0)});
  b.targets.add("bone_b", Frame{1, Pose{}}, b.bone_rest[1],
                TargetWeights{Eigen::Vector3d::Constant(100.0), Eigen::Vector3d::Constant(1.0)});
  return b;
}

}  // namespace torsomorph
