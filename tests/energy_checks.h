#pragma once
// Derivative checks shared by the tests of every Energy: analytic gradient against central
// differences of the energy, analytic Hessian against differences of the analytic gradient,
// all through Configuration::retract (the solver's pose update).

#include <gtest/gtest.h>

#include "core/energy.h"
#include "core/finite_difference.h"
#include "core/psd.h"

namespace torsomorph::test {

struct DerivativeTolerances {
  double gradient = 1e-6;  // relative
  double hessian = 1e-5;   // relative
  double fd_step = 1e-6;
};

inline void expect_derivatives_match(const Energy& energy, const Configuration& q, DerivativeTolerances tol = {}) {
  const Eigen::VectorXd g = energy.gradient(q);
  ASSERT_GT(g.squaredNorm(), 0.0) << "gradient is zero: the check would be vacuous";
  const Eigen::VectorXd g_fd = fd_gradient([&](const Configuration& c) { return energy.value(c); }, q, tol.fd_step);
  EXPECT_LT(relative_difference(g, g_fd), tol.gradient) << "analytic\n"
                                                         << g.transpose() << "\nfinite differences\n"
                                                         << g_fd.transpose();
  const Eigen::MatrixXd H = energy.hessian_dense(q, PsdProjection::kNone);
  ASSERT_GT(H.squaredNorm(), 0.0);
  EXPECT_LT((H - H.transpose()).norm(), 1e-12 * H.norm()) << "Hessian is not symmetric";
  const Eigen::MatrixXd H_fd =
      fd_hessian_from_gradient([&](const Configuration& c) { return energy.gradient(c); }, q, tol.fd_step);
  EXPECT_LT(relative_difference(H, H_fd), tol.hessian) << "analytic\n" << H << "\nfinite differences\n" << H_fd;
}

inline void expect_projected_hessian_psd(const Energy& energy, const Configuration& q) {
  for (PsdProjection p : {PsdProjection::kClamp, PsdProjection::kAbs}) {
    const Eigen::MatrixXd H = energy.hessian_dense(q, p);
    EXPECT_GE(min_eigenvalue(H), -1e-10 * std::max(1.0, H.norm())) << to_string(p);
  }
}

}  // namespace torsomorph::test
