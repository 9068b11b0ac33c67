#pragma once
/// @file
/// Stable Neo-Hookean energy density (Smith, de Goes and Kim 2018, "Stable Neo-Hookean
/// Flesh Simulation", ACM TOG 37(2)):
///   psi(F) = a/2 (I_C - 3) + b/2 (J - alpha)^2 - a/2 log(I_C + 1) - psi_0,
/// with I_C = |F|_F^2, J = det F, a = 4 mu / 3, b = lambda + 5 mu / 6,
/// alpha = 1 + 3 a / (4 b), and psi_0 = psi(I) so that the rest state has zero energy.
///
/// Why this model: it is defined and smooth for every F, inverted elements (J <= 0)
/// included (no log J barrier that fails on inversion, unlike classic Neo-Hookean); its rest
/// state is stress free; and with the reparameterization above its small-strain response
/// equals linear elasticity with the given E and nu, so soft-tissue parameters keep their
/// textbook meaning.

#include <Eigen/Core>

#include "core/energy.h"
#include "fem/material.h"

namespace torsomorph {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;

class StableNeoHookean {
 public:
  StableNeoHookean() = default;
  explicit StableNeoHookean(const Material& m);

  /// psi(F) [J/m^3].
  double energy_density(const Eigen::Matrix3d& F) const;
  /// First Piola-Kirchhoff stress P = d psi / dF [Pa].
  Eigen::Matrix3d stress(const Eigen::Matrix3d& F) const;
  /// d vec(P) / d vec(F), 9 x 9, vec column-major.
  Matrix9d stress_derivative(const Eigen::Matrix3d& F) const;
  /// The same, projected to positive semi-definite (kClamp: negative eigenvalues set to
  /// zero; kAbs: replaced by their absolute values; kNone: unchanged) through its analytic
  /// eigensystem (Smith, de Goes and Kim 2019, "Analytic Eigensystems for Isotropic
  /// Distortion Energies", ACM TOG 38(1)): with F = U diag(s) V^T (U, V rotations, s_3 < 0
  /// when inverted), three twist modes U (e_i e_j^T - e_j e_i^T) V^T / sqrt 2 with
  /// eigenvalue 2 psi_I + psi_J s_k, three flip modes (the symmetric ones) with
  /// 2 psi_I - psi_J s_k, and three scaling modes U diag(w) V^T, w the eigenvectors of the
  /// 3 x 3 Hessian of psi over s. Equal, up to round-off, to an eigen-decomposition of the
  /// 9 x 9 matrix, at a fraction of its cost.
  Matrix9d stress_derivative(const Eigen::Matrix3d& F, PsdProjection projection) const;

  double a() const { return a_; }
  double b() const { return b_; }
  double alpha() const { return alpha_; }

 private:
  double a_ = 0.0, b_ = 0.0, alpha_ = 1.0, psi0_ = 0.0;
};

}  // namespace torsomorph
