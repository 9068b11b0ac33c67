#include "coupling/sparse_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

namespace torsomorph {
namespace {

// Upper-triangle CSC of a dense symmetric matrix (all entries).
SymmetricPattern dense_pattern(int n, std::vector<double>& values, const Eigen::MatrixXd& A) {
  SymmetricPattern p;
  p.n = n;
  p.col_ptr.push_back(0);
  p.diagonal.resize(static_cast<size_t>(n));
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r <= c; ++r) {
      if (r == c) p.diagonal[static_cast<size_t>(c)] = static_cast<int>(p.row_idx.size());
      p.row_idx.push_back(r);
      values.push_back(A(r, c));
    }
    p.col_ptr.push_back(static_cast<int>(p.row_idx.size()));
  }
  return p;
}

TEST(SparseCholesky, SolvesPositiveDefiniteSystems) {
  const int n = 40;
  Eigen::MatrixXd M = Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXd A = M * M.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  std::vector<double> v;
  const SymmetricPattern p = dense_pattern(n, v, A);
  SparseCholesky chol;
  chol.analyze(p);
  ASSERT_TRUE(chol.factorize(v));
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  EXPECT_LT((A * chol.solve(b) - b).norm(), 1e-10 * b.norm());
  EXPECT_GT(chol.factor_nonzeros(), 0.0);
  // The same analysis is reused for new values.
  std::vector<double> v2;
  const Eigen::MatrixXd A2 = 2.0 * A;
  dense_pattern(n, v2, A2);
  ASSERT_TRUE(chol.factorize(v2));
  EXPECT_LT((A2 * chol.solve(b) - b).norm(), 1e-10 * b.norm());
}

TEST(SparseCholesky, ReportsIndefiniteMatricesAndFactorizesWithAShift) {
  const int n = 6;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n);
  A(3, 3) = -0.5;
  std::vector<double> v;
  const SymmetricPattern p = dense_pattern(n, v, A);
  SparseCholesky chol;
  chol.analyze(p);
  EXPECT_FALSE(chol.factorize(v));
  EXPECT_THROW(chol.solve(Eigen::VectorXd::Ones(n)), std::logic_error);
  ASSERT_TRUE(chol.factorize(v, 1.0));
  const Eigen::VectorXd x = chol.solve(Eigen::VectorXd::Ones(n));
  EXPECT_NEAR(x(3), 2.0, 1e-12);
  EXPECT_NEAR(x(0), 0.5, 1e-12);
}

}  // namespace
}  // namespace torsomorph
