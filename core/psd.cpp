#include "core/psd.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace torsomorph {

void project_psd(Eigen::Ref<Eigen::MatrixXd> A, PsdProjection projection) {
  if (projection == PsdProjection::kNone) return;
  // Fast path: a Cholesky factorization (n^3/6 flops) proves positive definiteness and
  // costs far less than the eigen-decomposition most blocks near rest do not need.
  if (Eigen::LLT<Eigen::MatrixXd>(A).info() == Eigen::Success) return;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (A + A.transpose()));
  Eigen::VectorXd l = eig.eigenvalues();
  if (l.minCoeff() >= 0.0) return;  // already PSD: keep the exact matrix
  for (Eigen::Index i = 0; i < l.size(); ++i) {
    if (l(i) < 0.0) l(i) = projection == PsdProjection::kAbs ? -l(i) : 0.0;
  }
  A = eig.eigenvectors() * l.asDiagonal() * eig.eigenvectors().transpose();
}

double min_eigenvalue(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (A + A.transpose()), Eigen::EigenvaluesOnly);
  return eig.eigenvalues().minCoeff();
}

}  // namespace torsomorph
