#include "core/psd.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace torsomorph {

namespace {

template <class Matrix, class Target>
void project(Target& A, PsdProjection projection) {
  if (projection == PsdProjection::kNone) return;
  // Fast path: a Cholesky factorization (n^3/6 flops) proves positive definiteness and
  // costs far less than the eigen-decomposition most blocks near rest do not need.
  if (Eigen::LLT<Matrix>(A).info() == Eigen::Success) return;
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(0.5 * (A + A.transpose()));
  auto l = eig.eigenvalues().eval();
  if (l.minCoeff() >= 0.0) return;  // already PSD: keep the exact matrix
  for (Eigen::Index i = 0; i < l.size(); ++i) {
    if (l(i) < 0.0) l(i) = projection == PsdProjection::kAbs ? -l(i) : 0.0;
  }
  A = eig.eigenvectors() * l.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

void project_psd(Eigen::Ref<Eigen::MatrixXd> A, PsdProjection projection) { project<Eigen::MatrixXd>(A, projection); }
void project_psd(Eigen::Matrix3d& A, PsdProjection projection) { project<Eigen::Matrix3d>(A, projection); }
void project_psd(Eigen::Matrix<double, 9, 9>& A, PsdProjection projection) { project<Eigen::Matrix<double, 9, 9>>(A, projection); }

double min_eigenvalue(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (A + A.transpose()), Eigen::EigenvaluesOnly);
  return eig.eigenvalues().minCoeff();
}

}  // namespace torsomorph
