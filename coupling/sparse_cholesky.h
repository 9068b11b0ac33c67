#pragma once
/// @file
/// Supernodal sparse Cholesky (CHOLMOD) with the symbolic analysis done once per pattern.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "coupling/assembler.h"

namespace torsomorph {

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Fill-reducing ordering and symbolic factorization of the pattern (upper triangle).
  void analyze(const SymmetricPattern& pattern);
  bool analyzed() const;
  /// Numeric factorization of A + shift * I with A given by `values` on the analyzed
  /// pattern. Returns false when the matrix is not positive definite.
  bool factorize(const std::vector<double>& values, double shift = 0.0);
  /// x = (A + shift I)^{-1} b with the last successful factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  /// Entries of the factor L (after factorize) and floating-point operations of one
  /// factorization, as CHOLMOD counts them.
  double factor_nonzeros() const;
  double factor_flops() const;
  /// Name of the ordering CHOLMOD chose (AMD, METIS, ...).
  std::string ordering() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace torsomorph
