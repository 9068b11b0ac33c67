#include "multibody/spring6.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace torsomorph
