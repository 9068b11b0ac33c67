#include "fem/stable_neo_hookean.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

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

Matrix9d StableNeoHookean::stress_derivative(const Eigen::Matrix3d& F, PsdProjection projection) const {
  Matrix9d H = stress_derivative(F);
  if (projection == PsdProjection::kNone) return H;
  // Rotation-variant SVD: det U = det V = 1, the sign of det F on s_3.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  Eigen::Vector3d s = svd.singularValues();
  if (U.determinant() < 0.0) {
    U.col(2) = -U.col(2);
    s(2) = -s(2);
  }
  if (V.determinant() < 0.0) {
    V.col(2) = -V.col(2);
    s(2) = -s(2);
  }
  // psi as a function of I = |F|^2 and J = det F, and its derivatives (psi_IJ = 0).
  const double Ic = s.squaredNorm(), J = s.prod();
  const double psi_I = 0.5 * a_ * (1.0 - 1.0 / (Ic + 1.0));
  const double psi_II = 0.5 * a_ / ((Ic + 1.0) * (Ic + 1.0));
  const double psi_J = b_ * (J - alpha_), psi_JJ = b_;
  // Removing l q q^T of a unit eigenvector q moves its eigenvalue l to 0 (clamp); removing
  // 2 l q q^T moves it to -l (abs).
  const double factor = projection == PsdProjection::kAbs ? 2.0 : 1.0;
  auto remove = [&](double l, const Eigen::Matrix3d& Q) {
    const Eigen::Map<const Vector9d> q(Q.data());
    H.noalias() -= (factor * l) * q * q.transpose();
  };
  const double r = std::sqrt(0.5);
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double twist = 2.0 * psi_I + psi_J * s(k), flip = 2.0 * psi_I - psi_J * s(k);
    if (twist < 0.0) remove(twist, r * (U.col(i) * V.col(j).transpose() - U.col(j) * V.col(i).transpose()));
    if (flip < 0.0) remove(flip, r * (U.col(i) * V.col(j).transpose() + U.col(j) * V.col(i).transpose()));
  }
  Eigen::Matrix3d A;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    A(i, i) = 2.0 * psi_I + 4.0 * psi_II * s(i) * s(i) + psi_JJ * s(j) * s(j) * s(k) * s(k);
    A(i, j) = A(j, i) = 4.0 * psi_II * s(i) * s(j) + psi_JJ * s(i) * s(j) * s(k) * s(k) + psi_J * s(k);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  for (int m = 0; m < 3; ++m) {
    const double l = eig.eigenvalues()(m);
    if (l < 0.0) remove(l, U * eig.eigenvectors().col(m).asDiagonal() * V.transpose());
  }
  return H;
}

}  // namespace torsomorph
