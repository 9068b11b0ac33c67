#include "core/configuration.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace torsomorph {
namespace {

TEST(DofLayout, BodiesFirstThenNodes) {
  const DofLayout l(3, 2);
  EXPECT_EQ(l.size(), 24);
  EXPECT_EQ(l.body(2), 12);
  EXPECT_EQ(l.body_rotation(1), 9);
  EXPECT_EQ(l.node(0), 18);
  EXPECT_EQ(l.node(1), 21);
  EXPECT_THROW(DofLayout(-1, 0), std::invalid_argument);
}

TEST(Configuration, RetractTranslatesInWorldAndRotatesInBodyFrame) {
  test::Random rnd(21);
  const Pose X = rnd.pose();
  Eigen::Matrix3Xd nodes(3, 1);
  nodes.col(0) = Eigen::Vector3d(1, 2, 3);
  const Configuration q({X}, nodes);
  Eigen::VectorXd dx(9);
  const Eigen::Vector3d u(0.1, -0.2, 0.3), w(0.2, 0.1, -0.4), d(-1, 0, 1);
  dx << u, w, d;
  const Configuration m = q.retracted(dx, 0.5);
  EXPECT_LT((m.body(0).t - (X.t + 0.5 * u)).norm(), 1e-15);
  EXPECT_LT((m.body(0).R - X.R * exp_so3(0.5 * w)).norm(), 1e-14);
  EXPECT_LT((m.node(0) - (nodes.col(0) + 0.5 * d)).norm(), 1e-15);
  EXPECT_THROW(q.retracted(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST(Configuration, ManyRetractionsKeepRotationsOrthonormal) {
  test::Random rnd(22);
  Configuration q({rnd.pose()}, Eigen::Matrix3Xd(3, 0));
  for (int k = 0; k < 10000; ++k) {
    Eigen::VectorXd dx(6);
    dx << rnd.vector(), rnd.vector(0.5);
    q.retract(dx);
  }
  const Eigen::Matrix3d& R = q.body(0).R;
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
}

}  // namespace
}  // namespace torsomorph
