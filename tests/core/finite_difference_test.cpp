#include "core/finite_difference.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace torsomorph {
namespace {

// f = a . (R b) + 1/2 |t|^2 on one body, whose derivatives through R <- R exp([w]x) are
// known in closed form: g_w = (R^T a) x b ... checked against the helpers.
TEST(FiniteDifference, RecoversKnownDerivativesThroughThePoseUpdate) {
  test::Random rnd(31);
  const Eigen::Vector3d a = rnd.vector(), b = rnd.vector();
  const Configuration q({rnd.pose()}, Eigen::Matrix3Xd(3, 0));
  auto f = [&](const Configuration& c) { return a.dot(c.body(0).R * b) + 0.5 * c.body(0).t.squaredNorm(); };
  const Eigen::Matrix3d R = q.body(0).R;
  // d/dw a.(R exp([w]) b) = a.(R (w x b)) = w . (b x R^T a)
  Eigen::VectorXd g(6);
  g << q.body(0).t, b.cross(R.transpose() * a);
  EXPECT_LT(relative_difference(fd_gradient(f, q), g), 1e-9);
  // Hessian in w: sym of 1/2 a.(R w x (w x b)): 1/2 (c b^T + b c^T) - (c.b) I with c = R^T a.
  const Eigen::Vector3d c = R.transpose() * a;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(6, 6);
  H.topLeftCorner<3, 3>().setIdentity();
  H.bottomRightCorner<3, 3>() = 0.5 * (c * b.transpose() + b * c.transpose()) - c.dot(b) * Eigen::Matrix3d::Identity();
  EXPECT_LT(relative_difference(fd_hessian_from_energy(f, q), H), 1e-6);
  auto grad = [&](const Configuration& cq) {
    Eigen::VectorXd gg(6);
    gg << cq.body(0).t, b.cross(cq.body(0).R.transpose() * a);
    return gg;
  };
  EXPECT_LT(relative_difference(fd_hessian_from_gradient(grad, q), H), 1e-8);
}

}  // namespace
}  // namespace torsomorph
