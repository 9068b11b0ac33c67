#include "fem/stable_neo_hookean.h"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace torsomorph {

namespace {

Eigen::Matrix3d cofactor(const Eigen::Matrix3d& F) {
  Eigen::Matrix3d C;
  C.col(0) = F.col(1).cross(F.col(2));
  C.col(1) = F.col(2).cross(F.col(0));
  C.col(2) = F.col(0).cross(F.col(1));
  return C;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

StableNeoHookean::StableNeoHookean(const Material& m) {
  m.validate();
  const double mu = m.lame_mu(), lambda = m.lame_lambda();
  a_ = 4.0 * mu / 3.0;
  b_ = lambda + 5.0 * mu / 6.0;
  alpha_ = 1.0 + 3.0 * a_ / (4.0 * b_);
  psi0_ = 0.0;
  psi0_ = energy_density(Eigen::Matrix3d::Identity());
}

double StableNeoHookean::energy_density(const Eigen::Matrix3d& F) const {
  const double Ic = F.squaredNorm();
  const double J = F.determinant();
  return 0.5 * a_ * (Ic - 3.0) + 0.5 * b_ * (J - alpha_) * (J - alpha_) - 0.5 * a_ * std::log1p(Ic) - psi0_;
}

Eigen::Matrix3d StableNeoHookean::stress(const Eigen::Matrix3d& F) const {
  const double Ic = F.squaredNorm();
  const double J = F.determinant();
  return a_ * (1.0 - 1.0 / (Ic + 1.0)) * F + b_ * (J - alpha_) * cofactor(F);
}

Matrix9d StableNeoHookean::stress_derivative(const Eigen::Matrix3d& F) const {
  const double Ic = F.squaredNorm();
  const double J = F.determinant();
  const Vector9d f = Eigen::Map<const Vector9d>(F.data());
  const Eigen::Matrix3d C = cofactor(F);
  const Vector9d g = Eigen::Map<const Vector9d>(C.data());
  Matrix9d H = a_ * (1.0 - 1.0 / (Ic + 1.0)) * Matrix9d::Identity();
  H += (2.0 * a_ / ((Ic + 1.0) * (Ic + 1.0))) * f * f.transpose();
  H += b_ * g * g.transpose();
  // Hessian of J: blocks (i, j) over the columns f_i of F.
  const double s = b_ * (J - alpha_);
  const Eigen::Matrix3d S0 = s * skew(F.col(0)), S1 = s * skew(F.col(1)), S2 = s * skew(F.col(2));
  H.block<3, 3>(0, 3) -= S2;
  H.block<3, 3>(0, 6) += S1;
  H.block<3, 3>(3, 0) += S2;
  H.block<3, 3>(3, 6) -= S0;
  H.block<3, 3>(6, 0) -= S1;
  H.block<3, 3>(6, 3) += S0;
  return H;
}

}  // namespace torsomorph
