#include "core/so3.h"

#include <algorithm>
#include <cmath>

namespace torsomorph {

Eigen::Matrix3d hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(),
       v.z(), 0.0, -v.x(),
       -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& S) {
  return 0.5 * Eigen::Vector3d(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

namespace {

// sin(x)/x, (1 - cos x)/x^2 and (x - sin x)/x^3, with Taylor series for small x.
struct RodriguesCoefficients {
  double a, b, c;
};

RodriguesCoefficients rodrigues(double x) {
  const double x2 = x * x;
  if (x < 1e-4) {
    return {1.0 - x2 / 6.0 + x2 * x2 / 120.0, 0.5 - x2 / 24.0 + x2 * x2 / 720.0,
            1.0 / 6.0 - x2 / 120.0 + x2 * x2 / 5040.0};
  }
  return {std::sin(x) / x, (1.0 - std::cos(x)) / x2, (x - std::sin(x)) / (x2 * x)};
}

}  // namespace

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const RodriguesCoefficients k = rodrigues(w.norm());
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() + k.a * W + k.b * W * W;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const Eigen::Vector3d v = vee(R);
  if (c > -0.9) {
    return log_scale(c).h * v;
  }
  // Near pi, sin(angle) -> 0 and v loses the axis: take the axis from the symmetric part,
  // R + R^T = 2 cos(a) I + 2 (1 - cos a) n n^T, and its sign from v.
  const double angle = std::atan2(v.norm(), c);
  const Eigen::Matrix3d B = (0.5 * (R + R.transpose()) - c * Eigen::Matrix3d::Identity()) / (1.0 - c);
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Eigen::Vector3d n = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
  if (n.dot(v) < 0.0) n = -n;
  return angle * n.normalized();
}

Eigen::Matrix3d right_jacobian_so3(const Eigen::Vector3d& w) {
  const RodriguesCoefficients k = rodrigues(w.norm());
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() - k.b * W + k.c * W * W;
}

Eigen::Matrix3d left_jacobian_so3(const Eigen::Vector3d& w) { return right_jacobian_so3(-w); }

Eigen::Matrix3d right_jacobian_inverse_so3(const Eigen::Vector3d& w) {
  const double x = w.norm();
  const Eigen::Matrix3d W = hat(w);
  // J_r^{-1} = I + W/2 + (1/x^2 - (1 + cos x) / (2 x sin x)) W^2
  double d;
  if (x < 1e-4) {
    d = 1.0 / 12.0 + x * x / 720.0;
  } else {
    d = 1.0 / (x * x) - (1.0 + std::cos(x)) / (2.0 * x * std::sin(x));
  }
  return Eigen::Matrix3d::Identity() + 0.5 * W + d * W * W;
}

Eigen::Matrix3d left_jacobian_inverse_so3(const Eigen::Vector3d& w) {
  return right_jacobian_inverse_so3(-w);
}

LogScale log_scale(double c) {
  const double e = 1.0 - c;
  if (e < 0.1) {
    // h(1 - e) = sum_k a_k e^k with a_0 = 1, a_{k+1} = a_k (k + 1) / (2k + 3).
    // Twenty terms: the ratio of consecutive terms is about e/2 <= 0.05.
    double h = 0.0, dh = 0.0, d2h = 0.0;
    double a = 1.0;
    double ek = 1.0;  // e^k
    double ek1 = 0.0;  // e^(k-1)
    double ek2 = 0.0;  // e^(k-2)
    for (int k = 0; k < 20; ++k) {
      h += a * ek;
      dh += k * a * ek1;
      d2h += k * (k - 1) * a * ek2;
      a *= (k + 1.0) / (2.0 * k + 3.0);
      ek2 = ek1;
      ek1 = ek;
      ek *= e;
    }
    // d/dc = -d/de
    return {h, -dh, d2h};
  }
  const double s2 = 1.0 - c * c;
  const double h = std::acos(c) / std::sqrt(s2);
  const double dh = (c * h - 1.0) / s2;
  const double d2h = ((h + c * dh) * s2 + 2.0 * c * (c * h - 1.0)) / (s2 * s2);
  return {h, dh, d2h};
}

Eigen::Matrix3d orthonormalized(const Eigen::Matrix3d& R) {
  return Eigen::Quaterniond(R).normalized().toRotationMatrix();
}

}  // namespace torsomorph
