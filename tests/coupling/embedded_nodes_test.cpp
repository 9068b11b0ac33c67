#include "coupling/embedded_nodes.h"

#include <gtest/gtest.h>

#include "core/finite_difference.h"
#include "tests/test_util.h"

namespace torsomorph {
namespace {

// Six points: two on bone 0, two on bone 1, two free; rest positions and bones at random.
struct Points {
  std::vector<Pose> bones;
  Eigen::Matrix3Xd rest;
  EmbeddedNodes nodes;
  Configuration q;
};

Points make_points(std::uint64_t seed) {
  test::Random rnd(seed);
  Points p;
  p.bones = {rnd.pose(0.1), rnd.pose(0.1)};
  p.rest.resize(3, 6);
  for (int i = 0; i < 6; ++i) p.rest.col(i) = rnd.vector(0.05);
  p.nodes = EmbeddedNodes({0, kFreeNode, 1, 0, kFreeNode, 1}, p.rest, p.bones);
  p.q = Configuration(p.bones, p.nodes.free_rest_positions());
  for (int b = 0; b < 2; ++b) p.q.body(b) = Pose{p.q.body(b).R * rnd.rotation(0.5), p.q.body(b).t + rnd.vector(0.01)};
  for (int n = 0; n < p.q.num_nodes(); ++n) p.q.node(n) += rnd.vector(0.01);
  return p;
}

// f(q) = sum_a w_a . x_a + 1/2 k |x_a - c_a|^2 over a group of points, and its derivatives
// on the group's unknowns by pull_back, scattered into the whole configuration.
struct Probe {
  std::vector<int> group;
  Eigen::Matrix3Xd w, c;
  double k;
  double value(const EmbeddedNodes& nodes, const Configuration& q) const {
    double f = 0.0;
    for (size_t a = 0; a < group.size(); ++a) {
      const Eigen::Vector3d x = nodes.position(q, group[a]);
      f += w.col(static_cast<long>(a)).dot(x) + 0.5 * k * (x - c.col(static_cast<long>(a))).squaredNorm();
    }
    return f;
  }
  void derivatives(const EmbeddedNodes& nodes, const Configuration& q, Eigen::VectorXd& g, Eigen::MatrixXd& H) const {
    const EmbeddedNodes::Group l = nodes.group(group.data(), static_cast<int>(group.size()), q.layout());
    Eigen::VectorXd gx(3 * group.size());
    for (size_t a = 0; a < group.size(); ++a) {
      gx.segment<3>(3 * static_cast<long>(a)) = w.col(static_cast<long>(a)) + k * (nodes.position(q, group[a]) - c.col(static_cast<long>(a)));
    }
    const Eigen::MatrixXd Hx = k * Eigen::MatrixXd::Identity(gx.size(), gx.size());
    EmbeddedNodes::LocalVector gl;
    EmbeddedNodes::LocalMatrix Hl;
    nodes.pull_back(q, l, gx, Hx, gl, &Hl, PsdProjection::kNone);
    g = Eigen::VectorXd::Zero(q.layout().size());
    H = Eigen::MatrixXd::Zero(q.layout().size(), q.layout().size());
    for (int i = 0; i < l.size; ++i) {
      g(l.dofs[i]) += gl(i);
      for (int j = 0; j < l.size; ++j) H(l.dofs[i], l.dofs[j]) += Hl(i, j);
    }
  }
};

TEST(EmbeddedNodes, PositionsFollowTheirBonesAndFreePointsTheirUnknowns) {
  const Points p = make_points(11);
  const Configuration rest(p.bones, p.nodes.free_rest_positions());
  EXPECT_LT((p.nodes.positions(rest) - p.rest).norm(), 1e-15);
  for (int n = 0; n < p.nodes.size(); ++n) {
    if (p.nodes.body(n) == kFreeNode) {
      EXPECT_EQ(p.nodes.position(p.q, n), p.q.node(p.nodes.free_index(n)));
    } else {
      EXPECT_LT((p.nodes.position(p.q, n) - p.q.body(p.nodes.body(n)).apply(p.nodes.body_point(n))).norm(), 1e-15);
    }
  }
  EXPECT_THROW(EmbeddedNodes({2}, Eigen::Matrix3Xd::Zero(3, 1), {Pose{}}), std::invalid_argument);
}

// Groups of points on one bone, on two bones with free points, and free points only: the
// pulled-back gradient and Hessian (the Jacobian and the rotation term) match finite
// differences through Configuration::retract.
TEST(EmbeddedNodes, PullBackMatchesFiniteDifferencesForEveryKindOfGroup) {
  for (std::uint64_t seed = 12; seed < 15; ++seed) {
    const Points p = make_points(seed);
    test::Random rnd(seed + 100);
    for (const std::vector<int>& group : {std::vector<int>{0, 3}, std::vector<int>{0, 1, 2, 5}, std::vector<int>{1, 4},
                                          std::vector<int>{2, 0, 4, 3}}) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << ", group of " << group.size() << " from point " << group[0]);
      Probe f{group, Eigen::Matrix3Xd(3, group.size()), Eigen::Matrix3Xd(3, group.size()), 50.0};
      for (size_t a = 0; a < group.size(); ++a) {
        f.w.col(static_cast<long>(a)) = rnd.vector(3.0);
        f.c.col(static_cast<long>(a)) = rnd.vector(0.05);
      }
      Eigen::VectorXd g;
      Eigen::MatrixXd H;
      f.derivatives(p.nodes, p.q, g, H);
      ASSERT_GT(g.norm(), 0.0);
      const Eigen::VectorXd g_fd = fd_gradient([&](const Configuration& c) { return f.value(p.nodes, c); }, p.q, 1e-7);
      EXPECT_LT(relative_difference(g, g_fd), 1e-6);
      const Eigen::MatrixXd H_fd = fd_hessian_from_gradient(
          [&](const Configuration& c) {
            Eigen::VectorXd gc;
            Eigen::MatrixXd Hc;
            f.derivatives(p.nodes, c, gc, Hc);
            return gc;
          },
          p.q, 1e-7);
      EXPECT_LT(relative_difference(H, H_fd), 1e-5);
    }
  }
}

TEST(EmbeddedNodes, ProjectedPullBackIsPositiveSemiDefinite) {
  const Points p = make_points(21);
  const int group[4] = {0, 1, 2, 3};
  const EmbeddedNodes::Group l = p.nodes.group(group, 4, p.q.layout());
  test::Random rnd(22);
  Eigen::VectorXd gx(12);
  for (int i = 0; i < 12; ++i) gx(i) = rnd.uniform(-50.0, 50.0);  // large forces: indefinite rotation terms
  const Eigen::MatrixXd Hx = Eigen::MatrixXd::Identity(12, 12);
  EmbeddedNodes::LocalVector g;
  EmbeddedNodes::LocalMatrix H, Hp;
  p.nodes.pull_back(p.q, l, gx, Hx, g, &H, PsdProjection::kNone);
  p.nodes.pull_back(p.q, l, gx, Hx, g, &Hp, PsdProjection::kClamp);
  EXPECT_LT(min_eigenvalue(Eigen::MatrixXd(H)), -1e-6) << "the exact pull-back should be indefinite here";
  EXPECT_GE(min_eigenvalue(Eigen::MatrixXd(Hp)), -1e-10);
}

}  // namespace
}  // namespace torsomorph
