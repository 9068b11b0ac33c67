#pragma once
/// @file
/// Geometry of linear tetrahedra: edge matrices, volumes and the map from node positions
/// to the deformation gradient F = Ds Dm^{-1}.

#include <Eigen/Core>

namespace torsomorph {

using Matrix3x4d = Eigen::Matrix<double, 3, 4>;
using Matrix9x12d = Eigen::Matrix<double, 9, 12>;

/// Edge matrix D = [x1 - x0, x2 - x0, x3 - x0] of the four nodes (columns of X).
Eigen::Matrix3d tet_edge_matrix(const Matrix3x4d& X);
/// Signed volume det(D) / 6; positive for a right-handed node order [m^3].
double tet_signed_volume(const Matrix3x4d& X);

/// dF/dx: the constant 9 x 12 matrix with vec(F) = B * vec(X) for F = D(X) Dm^{-1},
/// vec column-major, X = [x0 x1 x2 x3]. TetElasticity uses its structure block by block
/// instead of the dense matrix (tested equal: TetElasticity.BlockwiseElementProductsEqualTheDenseMap).
Matrix9x12d tet_deformation_gradient_map(const Eigen::Matrix3d& Dm_inverse);

}  // namespace torsomorph
