#include "fem/tet_geometry.h"

#include <Eigen/LU>

namespace torsomorph {

Eigen::Matrix3d tet_edge_matrix(const Matrix3x4d& X) {
  Eigen::Matrix3d D;
  D.col(0) = X.col(1) - X.col(0);
  D.col(1) = X.col(2) - X.col(0);
  D.col(2) = X.col(3) - X.col(0);
  return D;
}

double tet_signed_volume(const Matrix3x4d& X) { return tet_edge_matrix(X).determinant() / 6.0; }

Matrix9x12d tet_deformation_gradient_map(const Eigen::Matrix3d& Dm_inverse) {
  // F = sum_a x_a g_a^T with g_a the gradients of the shape functions:
  // g_1..g_3 = rows of Dm^{-1}, g_0 = -(g_1 + g_2 + g_3).
  Eigen::Matrix<double, 4, 3> G;
  G.row(1) = Dm_inverse.row(0);
  G.row(2) = Dm_inverse.row(1);
  G.row(3) = Dm_inverse.row(2);
  G.row(0) = -(G.row(1) + G.row(2) + G.row(3));
  Matrix9x12d B = Matrix9x12d::Zero();
  for (int a = 0; a < 4; ++a) {
    for (int j = 0; j < 3; ++j) {      // column of F
      for (int i = 0; i < 3; ++i) {    // row of F
        B(3 * j + i, 3 * a + i) = G(a, j);
      }
    }
  }
  return B;
}

}  // namespace torsomorph
