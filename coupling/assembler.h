#pragma once
/// @file
/// Sparse assembly of the objective's Hessian with a pattern computed once.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/energy.h"

namespace torsomorph {

/// The terms of an objective, summed.
using EnergyList = std::vector<const Energy*>;

double total_value(const EnergyList& energies, const Configuration& q);
Eigen::VectorXd total_gradient(const EnergyList& energies, const Configuration& q);

/// Upper triangle of a symmetric sparse matrix in compressed sparse column form
/// (sorted row indices in each column, every diagonal entry present).
struct SymmetricPattern {
  int n = 0;
  std::vector<int> col_ptr;  ///< n + 1 entries
  std::vector<int> row_idx;  ///< nnz entries
  std::vector<int> diagonal; ///< position of (i, i) in row_idx, n entries
  std::int64_t nnz() const { return static_cast<std::int64_t>(row_idx.size()); }
};

/// Assembles sum of the energies' Hessians. The first call (or `analyze`) records the
/// sequence of blocks and builds the pattern and a map from every block entry to its slot;
/// later calls only scatter values. If an energy emits a different block sequence (which
/// the Energy contract forbids for one problem), the pattern is rebuilt and `assemble`
/// returns true so the caller can redo its symbolic factorization.
class SparseAssembler {
 public:
  void analyze(const EnergyList& energies, const Configuration& q);
  /// Fills values() for configuration q; returns true when the pattern had to be rebuilt.
  bool assemble(const EnergyList& energies, const Configuration& q, PsdProjection projection);
  /// assemble() and, in the same pass (Energy::add_all), the total energy and gradient
  /// (g is resized and zeroed first).
  bool assemble_all(const EnergyList& energies, const Configuration& q, PsdProjection projection, double& energy, Eigen::VectorXd& g);

  bool analyzed() const { return pattern_.n > 0; }
  const SymmetricPattern& pattern() const { return pattern_; }
  const std::vector<double>& values() const { return values_; }
  std::vector<double>& values() { return values_; }
  /// The assembled matrix as a full (both triangles) Eigen matrix, for tests.
  Eigen::MatrixXd dense() const;

 private:
  class PatternSink;
  class ValueSink;
  /// Zeroes the values, lets `emit` hand every block to a value sink, and rebuilds the
  /// pattern (once) when the block sequence changed; true when it was rebuilt.
  bool scatter(const EnergyList& energies, const Configuration& q, const std::function<void(HessianSink&)>& emit);
  friend class PatternSink;
  friend class ValueSink;
  /// The pattern and slots from the recorded blocks: dof by dof (any block), or through
  /// the pattern of 3-dof groups when every block lists whole groups (3k, 3k+1, 3k+2 in a
  /// row: a node, a bone's translation or rotation), nine times fewer entries to sort.
  /// Both give the same pattern and slots.
  void build_pattern_by_dof(int n);
  bool build_pattern_by_group(int n);

  SymmetricPattern pattern_;
  std::vector<double> values_;
  std::vector<int> block_dofs_;     // concatenated dof lists of the recorded blocks
  std::vector<int> block_offsets_;  // start of each block in block_dofs_, plus end
  std::vector<std::int64_t> slot_offsets_;  // start of each block's entries in slots_
  std::vector<int> slots_;          // value slot of every block entry, column-major; -1 below diagonal
};

/// Dirichlet conditions on an assembled system: the listed unknowns are held at zero
/// increment, their gradient entries ignored and their Hessian rows and columns replaced by
/// the identity. Indices out of range throw std::invalid_argument.
class FixedUnknowns {
 public:
  FixedUnknowns() = default;
  FixedUnknowns(const SymmetricPattern& pattern, const std::vector<int>& unknowns);
  bool empty() const { return off_diagonal_.empty() && diagonal_.empty(); }
  bool fixed(int i) const { return !fixed_.empty() && fixed_[static_cast<size_t>(i)]; }
  void apply(std::vector<double>& hessian_values) const;
  void apply(Eigen::VectorXd& g) const;

 private:
  std::vector<char> fixed_;  // per unknown
  std::vector<int> off_diagonal_, diagonal_;  // value slots of fixed rows and columns
};

/// y = A x for A given by its upper triangle on `pattern`.
Eigen::VectorXd symmetric_product(const SymmetricPattern& pattern, const std::vector<double>& values, const Eigen::VectorXd& x);

}  // namespace torsomorph
