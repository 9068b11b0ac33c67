#include "fem/tet_geometry.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

namespace torsomorph {
namespace {

TEST(TetGeometry, VolumeOfTheUnitCornerTetIsOneSixthAndSignFollowsOrientation) {
  Matrix3x4d X;
  X << 0, 1, 0, 0,
       0, 0, 1, 0,
       0, 0, 0, 1;
  EXPECT_DOUBLE_EQ(tet_signed_volume(X), 1.0 / 6.0);
  X.col(1).swap(X.col(2));
  EXPECT_DOUBLE_EQ(tet_signed_volume(X), -1.0 / 6.0);
}

TEST(TetGeometry, DeformationGradientMapReproducesDsDmInverse) {
  Matrix3x4d X0 = Matrix3x4d::Random();
  X0.col(3) += Eigen::Vector3d(0, 0, 3);  // well-shaped
  const Eigen::Matrix3d Dm_inv = tet_edge_matrix(X0).inverse();
  const Matrix9x12d B = tet_deformation_gradient_map(Dm_inv);
  const Matrix3x4d x = Matrix3x4d::Random();
  const Eigen::Matrix3d F = tet_edge_matrix(x) * Dm_inv;
  const Eigen::Matrix<double, 12, 1> vx = Eigen::Map<const Eigen::Matrix<double, 12, 1>>(x.data());
  const Eigen::Matrix<double, 9, 1> vF = B * vx;
  EXPECT_LT((Eigen::Map<const Eigen::Matrix3d>(vF.data()) - F).norm(), 1e-12);
  // The rest shape maps to the identity, a translation changes nothing.
  const Eigen::Matrix<double, 12, 1> v0 = Eigen::Map<const Eigen::Matrix<double, 12, 1>>(X0.data());
  Eigen::Matrix<double, 9, 1> I = B * v0;
  EXPECT_LT((Eigen::Map<const Eigen::Matrix3d>(I.data()) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  Eigen::Matrix<double, 12, 1> shift;
  for (int a = 0; a < 4; ++a) shift.segment<3>(3 * a) = Eigen::Vector3d(1, 2, 3);
  EXPECT_LT((B * shift).norm(), 1e-12);
}

}  // namespace
}  // namespace torsomorph
