#pragma once
/// @file
/// Projection of small dense symmetric matrices onto the positive semi-definite cone.

#include <Eigen/Core>

#include "core/energy.h"

namespace torsomorph {

/// Projects the symmetric matrix A in place: with A = V diag(l) V^T, eigenvalues are
/// clamped at zero (kClamp) or replaced by |l| (kAbs); kNone leaves A unchanged.
/// Uses a self-adjoint eigen-solver; cost O(n^3), meant for element blocks (n <= ~30).
void project_psd(Eigen::Ref<Eigen::MatrixXd> A, PsdProjection projection);

/// The same for the fixed sizes of the element kernels (3 x 3 rotation terms, 9 x 9
/// stress derivatives): fixed-size factorizations, no heap, the same result.
void project_psd(Eigen::Matrix3d& A, PsdProjection projection);
void project_psd(Eigen::Matrix<double, 9, 9>& A, PsdProjection projection);

/// Smallest eigenvalue of the symmetric matrix A (for tests and diagnostics).
double min_eigenvalue(const Eigen::Ref<const Eigen::MatrixXd>& A);

}  // namespace torsomorph
