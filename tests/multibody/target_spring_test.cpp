#include "multibody/target_spring.h"

#include <gtest/gtest.h>

#include "tests/energy_checks.h"
#include "tests/test_util.h"

namespace torsomorph {
namespace {

struct Case {
  Configuration q;
  TargetSprings springs;
};

Case make_case(std::uint64_t seed, double rotation_weight) {
  test::Random rnd(seed);
  Case c;
  c.q = Configuration({rnd.pose(), rnd.pose()}, Eigen::Matrix3Xd(3, 0));
  for (int b = 0; b < 2; ++b) {
    Pose target = c.q.body(b) * Pose{rnd.rotation(1.5), rnd.vector(0.03)};
    const Frame f{b, Pose{rnd.rotation(), rnd.vector(0.01)}};
    target = target * f.X_BF;
    const TargetWeights w{Eigen::Vector3d(1e5, 2e5, 5e4), Eigen::Vector3d(rotation_weight, 100.0, 1e3)};
    c.springs.add("t" + std::to_string(b), f, target, w);
  }
  return c;
}

TEST(TargetSpring, EnergyIsExactlyEquationOneOfThePaper) {
  const Case c = make_case(51, 1e5);
  double expected = 0.0;
  for (int i = 0; i < c.springs.size(); ++i) {
    const auto& e = c.springs.element(i);
    const Pose X = world_pose(c.q, e.a);  // R_i, x_i
    const Pose T = c.springs.target(i);   // R*_i, x*_i
    const Eigen::AngleAxisd aa(X.R.transpose() * T.R);
    const Eigen::Vector3d dtheta = aa.angle() * aa.axis();
    const Eigen::Vector3d dx = X.R.transpose() * (X.t - T.t);
    const TargetWeights w = c.springs.weights(i);
    expected += dtheta.dot(w.rotation.asDiagonal() * dtheta) + dx.dot(w.translation.asDiagonal() * dx);
  }
  EXPECT_NEAR(c.springs.value(c.q), expected, 1e-12 * expected);
}

TEST(TargetSpring, GradientAndHessianMatchFiniteDifferences) {
  for (std::uint64_t seed = 52; seed < 58; ++seed) {
    SCOPED_TRACE(seed);
    const Case c = make_case(seed, 1e4);
    test::expect_derivatives_match(c.springs, c.q);
    test::expect_projected_hessian_psd(c.springs, c.q);
  }
}

TEST(TargetSpring, DerivativesStayAccurateWithNearConstraintWeights) {
  for (std::uint64_t seed = 60; seed < 63; ++seed) {
    SCOPED_TRACE(seed);
    const Case c = make_case(seed, 1e12);
    test::expect_derivatives_match(c.springs, c.q);
  }
}

TEST(TargetSpring, ZeroAtTheTarget) {
  Case c = make_case(64, 1e5);
  for (int i = 0; i < c.springs.size(); ++i) c.springs.set_target(i, world_pose(c.q, c.springs.element(i).a));
  EXPECT_LT(c.springs.value(c.q), 1e-20);
  EXPECT_LT(c.springs.gradient(c.q).norm(), 1e-8);
}

TEST(TargetSpring, WeightsRoundTripAndRejectNegatives) {
  Case c = make_case(65, 1e5);
  const TargetWeights w{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6)};
  c.springs.set_weights(0, w);
  EXPECT_EQ(c.springs.weights(0).translation, w.translation);
  EXPECT_EQ(c.springs.weights(0).rotation, w.rotation);
  EXPECT_THROW(c.springs.set_weights(0, TargetWeights{Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d::Zero()}),
               std::invalid_argument);
}

}  // namespace
}  // namespace torsomorph
