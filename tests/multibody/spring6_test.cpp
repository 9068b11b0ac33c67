#include "multibody/spring6.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/so3.h"
#include "tests/test_util.h"

namespace torsomorph {
namespace {

TEST(Spring6, ResidualIsRelativeTranslationInAAndLogOfRelativeRotation) {
  test::Random rnd(41);
  const Pose A = rnd.pose(), B = rnd.pose(0.2, 2.0);
  const Vector6d r = spring6_residual(A, B);
  EXPECT_LT((r.head<3>() - A.R.transpose() * (B.t - A.t)).norm(), 1e-15);
  const Eigen::AngleAxisd aa(A.R.transpose() * B.R);
  EXPECT_LT((r.tail<3>() - aa.angle() * aa.axis()).norm(), 1e-12);
}

TEST(Spring6, EnergyIsHalfWeightedSquaredResidual) {
  test::Random rnd(42);
  const Pose X1 = rnd.pose(), X1A = rnd.pose(0.05), X2 = rnd.pose(), X2B = rnd.pose(0.05, 2.0);
  Vector6d k;
  k << 1e3, 2e3, 3e3, 4.0, 5.0, 6.0;
  const Spring6Result s = spring6(X1, X1A, X2, X2B, k, DerivativeOrder::kValue);
  const Vector6d r = spring6_residual(X1 * X1A, X2 * X2B);
  EXPECT_NEAR(s.energy, 0.5 * r.dot(k.cwiseProduct(r)), 1e-12 * s.energy);
}

TEST(Spring6, CoincidentFramesHaveZeroEnergyAndForce) {
  test::Random rnd(43);
  const Pose X1 = rnd.pose(), X2 = rnd.pose(), J = rnd.pose();
  const Spring6Result s =
      spring6(X1, X1.inverse() * J, X2, X2.inverse() * J, Vector6d::Constant(1e5), DerivativeOrder::kHessian);
  EXPECT_LT(s.energy, 1e-20);
  EXPECT_LT(s.gradient.norm(), 1e-9);
  EXPECT_GT(s.hessian.norm(), 1.0);
}

TEST(Spring6, GaussNewtonHessianIsPsdAndExactAtZeroResidual) {
  test::Random rnd(44);
  Vector6d k;
  k << 1e5, 2e5, 3e4, 0.0, 2e12, 2e12;  // an anisotropic near-constraint with a free axis
  for (int trial = 0; trial < 5; ++trial) {
    const Pose X1 = rnd.pose(), X1A = rnd.pose(0.05), X2 = rnd.pose(), X2B = rnd.pose(0.05, 0.8);
    const Spring6Result gn = spring6(X1, X1A, X2, X2B, k, DerivativeOrder::kGaussNewton);
    const Spring6Result ex = spring6(X1, X1A, X2, X2B, k, DerivativeOrder::kHessian);
    EXPECT_EQ(gn.gradient, ex.gradient);
    const Eigen::SelfAdjointEigenSolver<Matrix12d> eig(gn.hessian);
    EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9 * gn.hessian.norm());
    // The exact Hessian of such a loaded spring is indefinite: that is why GN stands in.
    const Eigen::SelfAdjointEigenSolver<Matrix12d> eig_ex(ex.hessian);
    EXPECT_LT(eig_ex.eigenvalues().minCoeff(), -1e-3 * ex.hessian.norm());
  }
  // At zero residual both coincide.
  const Pose X1 = rnd.pose(), X2 = rnd.pose(), J = rnd.pose();
  const Spring6Result gn = spring6(X1, X1.inverse() * J, X2, X2.inverse() * J, k, DerivativeOrder::kGaussNewton);
  const Spring6Result ex = spring6(X1, X1.inverse() * J, X2, X2.inverse() * J, k, DerivativeOrder::kHessian);
  EXPECT_LT((gn.hessian - ex.hessian).norm(), 1e-9 * ex.hessian.norm());
}

}  // namespace
}  // namespace torsomorph
