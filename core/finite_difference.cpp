#include "core/finite_difference.h"

#include <algorithm>

namespace torsomorph {

namespace {

Eigen::VectorXd unit(int n, int i, double h) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  e(i) = h;
  return e;
}

}  // namespace

Eigen::VectorXd fd_gradient(const ScalarFunction& f, const Configuration& q, double h) {
  const int n = q.layout().size();
  Eigen::VectorXd g(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd e = unit(n, i, h);
    g(i) = (f(q.retracted(e)) - f(q.retracted(-e))) / (2.0 * h);
  }
  return g;
}

Eigen::MatrixXd fd_hessian_from_gradient(const VectorFunction& g, const Configuration& q, double h) {
  const int n = q.layout().size();
  Eigen::MatrixXd H(n, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd e = unit(n, i, h);
    H.col(i) = (g(q.retracted(e)) - g(q.retracted(-e))) / (2.0 * h);
  }
  return 0.5 * (H + H.transpose());
}

Eigen::MatrixXd fd_hessian_from_energy(const ScalarFunction& f, const Configuration& q, double h) {
  const int n = q.layout().size();
  Eigen::MatrixXd H(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      const Eigen::VectorXd ei = unit(n, i, h);
      const Eigen::VectorXd ej = unit(n, j, h);
      const double v = f(q.retracted(ei + ej)) - f(q.retracted(ei - ej)) - f(q.retracted(ej - ei)) +
                       f(q.retracted(-ei - ej));
      H(i, j) = H(j, i) = v / (4.0 * h * h);
    }
  }
  return H;
}

double relative_difference(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                           double floor) {
  const double scale = std::max({a.norm(), b.norm(), floor});
  return (a - b).norm() / scale;
}

}  // namespace torsomorph
