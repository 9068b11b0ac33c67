#include "core/psd.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "tests/test_util.h"

namespace torsomorph {
namespace {

Eigen::MatrixXd random_symmetric(test::Random& rnd, int n) {
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = rnd.uniform();
  return A + A.transpose();
}

TEST(Psd, ClampRemovesNegativeEigenvaluesAndKeepsPositiveOnes) {
  test::Random rnd(11);
  for (int n : {3, 6, 12, 24}) {
    const Eigen::MatrixXd A = random_symmetric(rnd, n);
    ASSERT_LT(min_eigenvalue(A), 0.0);
    Eigen::MatrixXd P = A;
    project_psd(P, PsdProjection::kClamp);
    EXPECT_GE(min_eigenvalue(P), -1e-12 * A.norm());
    EXPECT_LT((P - P.transpose()).norm(), 1e-12 * A.norm());
    // Positive eigen-pairs are untouched: P - A is negative semi-definite, A's positive part remains.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
    for (int i = 0; i < n; ++i) {
      const double l = eig.eigenvalues()(i);
      const Eigen::VectorXd v = eig.eigenvectors().col(i);
      EXPECT_NEAR(v.dot(P * v), std::max(l, 0.0), 1e-10 * A.norm());
    }
  }
}

TEST(Psd, FixedSizeOverloadsGiveWhatTheDynamicOneGives) {
  test::Random rnd(13);
  for (PsdProjection p : {PsdProjection::kClamp, PsdProjection::kAbs, PsdProjection::kNone}) {
    const Eigen::MatrixXd A9 = random_symmetric(rnd, 9), A3 = random_symmetric(rnd, 3);
    Eigen::MatrixXd D9 = A9, D3 = A3;
    Eigen::Matrix<double, 9, 9> F9 = A9;
    Eigen::Matrix3d F3 = A3;
    project_psd(D9, p);
    project_psd(D3, p);
    project_psd(F9, p);
    project_psd(F3, p);
    EXPECT_LT((Eigen::MatrixXd(F9) - D9).norm(), 1e-12 * A9.norm());
    EXPECT_LT((Eigen::MatrixXd(F3) - D3).norm(), 1e-12 * A3.norm());
    if (p != PsdProjection::kNone) {
      EXPECT_GE(min_eigenvalue(F9), -1e-12 * A9.norm());
    }
  }
}

TEST(Psd, AbsFlipsNegativeEigenvalues) {
  test::Random rnd(12);
  const Eigen::MatrixXd A = random_symmetric(rnd, 8);
  Eigen::MatrixXd P = A;
  project_psd(P, PsdProjection::kAbs);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ea(A), ep(P);
  Eigen::VectorXd expected = ea.eigenvalues().cwiseAbs();
  std::sort(expected.data(), expected.data() + expected.size());
  EXPECT_LT((ep.eigenvalues() - expected).norm(), 1e-10);
}

TEST(Psd, NoneAndAlreadyPsdMatricesAreLeftExactlyUnchanged) {
  test::Random rnd(13);
  const Eigen::MatrixXd A = random_symmetric(rnd, 6);
  Eigen::MatrixXd P = A;
  project_psd(P, PsdProjection::kNone);
  EXPECT_EQ(P, A);
  const Eigen::MatrixXd S = A * A.transpose();
  P = S;
  project_psd(P, PsdProjection::kClamp);
  EXPECT_EQ(P, S);
}

}  // namespace
}  // namespace torsomorph
