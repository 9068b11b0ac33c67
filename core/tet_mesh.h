#pragma once
/// @file
/// Tetrahedral meshes with material regions.

#include <Eigen/Core>

namespace torsomorph {

/// Linear tetrahedra: rest node positions (3 x n) [m], elements (4 x m node indices,
/// positively oriented: det[x1 - x0, x2 - x0, x3 - x0] > 0) and a region index per element.
struct TetMesh {
  Eigen::Matrix3Xd nodes;
  Eigen::Matrix4Xi tets;
  Eigen::VectorXi region;

  int num_nodes() const { return static_cast<int>(nodes.cols()); }
  int num_tets() const { return static_cast<int>(tets.cols()); }
};

}  // namespace torsomorph
