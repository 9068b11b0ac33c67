#include "coupling/assembler.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace torsomorph {

double total_value(const EnergyList& energies, const Configuration& q) {
  double e = 0.0;
  for (const Energy* energy : energies) e += energy->value(q);
  return e;
}

Eigen::VectorXd total_gradient(const EnergyList& energies, const Configuration& q) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(q.layout().size());
  for (const Energy* energy : energies) energy->add_gradient(q, g);
  return g;
}

class SparseAssembler::PatternSink final : public HessianSink {
 public:
  PatternSink(SparseAssembler& a, int n) : a_(a), n_(n) {}
  void add(std::span<const int> dofs, const Eigen::Ref<const Eigen::MatrixXd>&) override {
    for (int d : dofs) {
      if (d < 0 || d >= n_) {
        throw std::out_of_range("Hessian block names unknown DOF " + std::to_string(d) + " of " + std::to_string(n_));
      }
    }
    a_.block_dofs_.insert(a_.block_dofs_.end(), dofs.begin(), dofs.end());
    a_.block_offsets_.push_back(static_cast<int>(a_.block_dofs_.size()));
  }
  bool wants_values() const override { return false; }

 private:
  SparseAssembler& a_;
  int n_;
};

class SparseAssembler::ValueSink final : public HessianSink {
 public:
  explicit ValueSink(SparseAssembler& a) : a_(a) {}
  void add(std::span<const int> dofs, const Eigen::Ref<const Eigen::MatrixXd>& block) override {
    const size_t nb = a_.block_offsets_.size() - 1;
    if (block_ >= nb) {
      mismatch_ = true;
      return;
    }
    const int begin = a_.block_offsets_[block_];
    const int size = a_.block_offsets_[block_ + 1] - begin;
    if (mismatch_ || size != static_cast<int>(dofs.size()) ||
        std::memcmp(a_.block_dofs_.data() + begin, dofs.data(), dofs.size() * sizeof(int)) != 0) {
      mismatch_ = true;
      return;
    }
    const int* slot = a_.slots_.data() + a_.slot_offsets_[block_];
    double* values = a_.values_.data();
    for (int j = 0; j < size; ++j) {
      for (int i = 0; i < size; ++i, ++slot) {
        if (*slot >= 0) values[*slot] += block(i, j);
      }
    }
    ++block_;
  }
  bool complete() const { return !mismatch_ && block_ + 1 == a_.block_offsets_.size(); }

 private:
  SparseAssembler& a_;
  size_t block_ = 0;
  bool mismatch_ = false;
};

void SparseAssembler::analyze(const EnergyList& energies, const Configuration& q) {
  const int n = q.layout().size();
  block_dofs_.clear();
  block_offsets_.assign(1, 0);
  PatternSink sink(*this, n);
  for (const Energy* e : energies) e->add_hessian(q, PsdProjection::kNone, sink);
  if (!build_pattern_by_group(n)) build_pattern_by_dof(n);
  values_.assign(pattern_.row_idx.size(), 0.0);
}

void SparseAssembler::build_pattern_by_dof(int n) {
  // Unique upper-triangle entries, plus the whole diagonal: the rows of each column counted,
  // placed, then sorted and made unique column by column.
  std::vector<std::int64_t> start(static_cast<size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) ++start[static_cast<size_t>(i) + 1];
  for (size_t b = 0; b + 1 < block_offsets_.size(); ++b) {
    const int* d = block_dofs_.data() + block_offsets_[b];
    const int s = block_offsets_[b + 1] - block_offsets_[b];
    for (int j = 0; j < s; ++j) {
      for (int i = 0; i < s; ++i) {
        if (d[i] <= d[j]) ++start[static_cast<size_t>(d[j]) + 1];
      }
    }
  }
  for (int c = 0; c < n; ++c) start[static_cast<size_t>(c) + 1] += start[static_cast<size_t>(c)];
  std::vector<int> rows(static_cast<size_t>(start[static_cast<size_t>(n)]));
  std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < n; ++i) rows[static_cast<size_t>(fill[static_cast<size_t>(i)]++)] = i;
  for (size_t b = 0; b + 1 < block_offsets_.size(); ++b) {
    const int* d = block_dofs_.data() + block_offsets_[b];
    const int s = block_offsets_[b + 1] - block_offsets_[b];
    for (int j = 0; j < s; ++j) {
      for (int i = 0; i < s; ++i) {
        if (d[i] <= d[j]) rows[static_cast<size_t>(fill[static_cast<size_t>(d[j])]++)] = d[i];
      }
    }
  }
  pattern_ = SymmetricPattern{};
  pattern_.n = n;
  pattern_.col_ptr.assign(static_cast<size_t>(n) + 1, 0);
  pattern_.diagonal.resize(static_cast<size_t>(n));
  pattern_.row_idx.reserve(rows.size() / 4);
  std::vector<int> seen(static_cast<size_t>(n), -1);  // column that last took this row
  std::vector<int> where(static_cast<size_t>(n), -1);  // slot of a row in the current column
  for (int c = 0; c < n; ++c) {
    const size_t first = pattern_.row_idx.size();
    for (std::int64_t k = start[static_cast<size_t>(c)]; k < start[static_cast<size_t>(c) + 1]; ++k) {
      const int r = rows[static_cast<size_t>(k)];
      if (seen[static_cast<size_t>(r)] == c) continue;
      seen[static_cast<size_t>(r)] = c;
      pattern_.row_idx.push_back(r);
    }
    std::sort(pattern_.row_idx.begin() + static_cast<std::ptrdiff_t>(first), pattern_.row_idx.end());
    pattern_.diagonal[static_cast<size_t>(c)] = static_cast<int>(pattern_.row_idx.size()) - 1;  // the largest row is c
    pattern_.col_ptr[static_cast<size_t>(c) + 1] = static_cast<int>(pattern_.row_idx.size());
    // Each entry of the column now holds its slot instead of its row.
    for (size_t s = first; s < pattern_.row_idx.size(); ++s) where[static_cast<size_t>(pattern_.row_idx[s])] = static_cast<int>(s);
    for (std::int64_t k = start[static_cast<size_t>(c)]; k < start[static_cast<size_t>(c) + 1]; ++k) {
      rows[static_cast<size_t>(k)] = where[static_cast<size_t>(rows[static_cast<size_t>(k)])];
    }
  }

  // The blocks' slots, visited in the order the rows were placed above.
  std::copy(start.begin(), start.end() - 1, fill.begin());
  for (int i = 0; i < n; ++i) ++fill[static_cast<size_t>(i)];  // past the diagonal entry placed first
  slots_.clear();
  std::int64_t entries = 0;
  for (size_t b = 0; b + 1 < block_offsets_.size(); ++b) {
    const std::int64_t s = block_offsets_[b + 1] - block_offsets_[b];
    entries += s * s;
  }
  slots_.reserve(static_cast<size_t>(entries));
  slot_offsets_.assign(1, 0);
  for (size_t b = 0; b + 1 < block_offsets_.size(); ++b) {
    const int* d = block_dofs_.data() + block_offsets_[b];
    const int s = block_offsets_[b + 1] - block_offsets_[b];
    for (int j = 0; j < s; ++j) {
      for (int i = 0; i < s; ++i) {
        slots_.push_back(d[i] <= d[j] ? rows[static_cast<size_t>(fill[static_cast<size_t>(d[j])]++)] : -1);
      }
    }
    slot_offsets_.push_back(static_cast<std::int64_t>(slots_.size()));
  }
}


bool SparseAssembler::build_pattern_by_group(int n) {
  if (n % 3 != 0) return false;
  const size_t nb = block_offsets_.size() - 1;
  for (size_t b = 0; b < nb; ++b) {
    const int* d = block_dofs_.data() + block_offsets_[b];
    const int s = block_offsets_[b + 1] - block_offsets_[b];
    if (s % 3 != 0) return false;
    for (int k = 0; k < s; k += 3) {
      if (d[k] % 3 != 0 || d[k + 1] != d[k] + 1 || d[k + 2] != d[k] + 2) return false;
    }
  }
  const int ng = n / 3;
  // Group pattern, upper triangle with the diagonal group of every group some block names:
  // counted, placed in block order, then sorted and made unique per group column.
  std::vector<std::int64_t> start(static_cast<size_t>(ng) + 1, 0);
  std::vector<char> present(static_cast<size_t>(ng), 0);
  for (size_t b = 0; b < nb; ++b) {
    const int* d = block_dofs_.data() + block_offsets_[b];
    const int m = (block_offsets_[b + 1] - block_offsets_[b]) / 3;
    for (int q = 0; q < m; ++q) {
      const int gq = d[3 * q] / 3;
      present[static_cast<size_t>(gq)] = 1;
      for (int p = 0; p < m; ++p) {
        if (d[3 * p] <= d[3 * q]) ++start[static_cast<size_t>(gq) + 1];
      }
    }
  }
  for (int g = 0; g < ng; ++g) start[static_cast<size_t>(g) + 1] += start[static_cast<size_t>(g)];
  std::vector<int> rows(static_cast<size_t>(start[static_cast<size_t>(ng)]));
  std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
  for (size_t b = 0; b < nb; ++b) {
    const int* d = block_dofs_.data() + block_offsets_[b];
    const int m = (block_offsets_[b + 1] - block_offsets_[b]) / 3;
    for (int q = 0; q < m; ++q) {
      const int gq = d[3 * q] / 3;
      for (int p = 0; p < m; ++p) {
        if (d[3 * p] <= d[3 * q]) rows[static_cast<size_t>(fill[static_cast<size_t>(gq)]++)] = d[3 * p] / 3;
      }
    }
  }
  // Per group column: its sorted unique group rows (the diagonal group last), then each
  // placed entry rewritten as the index of its row within the column.
  std::vector<int> group_ptr(static_cast<size_t>(ng) + 1, 0), group_rows;
  group_rows.reserve(rows.size() / 4);
  std::vector<int> seen(static_cast<size_t>(ng), -1), where(static_cast<size_t>(ng), -1);
  for (int g = 0; g < ng; ++g) {
    const size_t first = group_rows.size();
    for (std::int64_t k = start[static_cast<size_t>(g)]; k < start[static_cast<size_t>(g) + 1]; ++k) {
      const int r = rows[static_cast<size_t>(k)];
      if (seen[static_cast<size_t>(r)] == g) continue;
      seen[static_cast<size_t>(r)] = g;
      group_rows.push_back(r);
    }
    std::sort(group_rows.begin() + static_cast<std::ptrdiff_t>(first), group_rows.end());
    group_ptr[static_cast<size_t>(g) + 1] = static_cast<int>(group_rows.size());
    for (size_t k = first; k < group_rows.size(); ++k) where[static_cast<size_t>(group_rows[k])] = static_cast<int>(k - first);
    for (std::int64_t k = start[static_cast<size_t>(g)]; k < start[static_cast<size_t>(g) + 1]; ++k) {
      rows[static_cast<size_t>(k)] = where[static_cast<size_t>(rows[static_cast<size_t>(k)])];
    }
  }
  // The dof pattern: column 3g + c holds rows 3r, 3r + 1, 3r + 2 of every group row r < g
  // and 3g .. 3g + c; a group no block names has its diagonal only.
  pattern_ = SymmetricPattern{};
  pattern_.n = n;
  pattern_.col_ptr.assign(static_cast<size_t>(n) + 1, 0);
  pattern_.diagonal.resize(static_cast<size_t>(n));
  for (int g = 0; g < ng; ++g) {
    const int above = present[static_cast<size_t>(g)] ? group_ptr[static_cast<size_t>(g) + 1] - group_ptr[static_cast<size_t>(g)] - 1 : 0;
    for (int c = 0; c < 3; ++c) {
      const int col = 3 * g + c;
      const int len = present[static_cast<size_t>(g)] ? 3 * above + c + 1 : 1;
      pattern_.col_ptr[static_cast<size_t>(col) + 1] = pattern_.col_ptr[static_cast<size_t>(col)] + len;
    }
  }
  pattern_.row_idx.resize(static_cast<size_t>(pattern_.col_ptr[static_cast<size_t>(n)]));
  for (int g = 0; g < ng; ++g) {
    for (int c = 0; c < 3; ++c) {
      const int col = 3 * g + c;
      int* out = pattern_.row_idx.data() + pattern_.col_ptr[static_cast<size_t>(col)];
      if (present[static_cast<size_t>(g)]) {
        for (int k = group_ptr[static_cast<size_t>(g)]; k < group_ptr[static_cast<size_t>(g) + 1] - 1; ++k) {
          for (int a = 0; a < 3; ++a) *out++ = 3 * group_rows[static_cast<size_t>(k)] + a;
        }
        for (int a = 0; a < c; ++a) *out++ = 3 * g + a;
      }
      *out = col;
      pattern_.diagonal[static_cast<size_t>(col)] = static_cast<int>(out - pattern_.row_idx.data());
    }
  }
  // Slots, visiting the blocks' group pairs in the order they were placed above.
  std::int64_t entries = 0;
  slot_offsets_.assign(1, 0);
  for (size_t b = 0; b < nb; ++b) {
    const std::int64_t s = block_offsets_[b + 1] - block_offsets_[b];
    entries += s * s;
    slot_offsets_.push_back(entries);
  }
  slots_.assign(static_cast<size_t>(entries), -1);
  std::copy(start.begin(), start.end() - 1, fill.begin());
  for (size_t b = 0; b < nb; ++b) {
    const int* d = block_dofs_.data() + block_offsets_[b];
    const int s = block_offsets_[b + 1] - block_offsets_[b];
    const int m = s / 3;
    int* slot = slots_.data() + slot_offsets_[b];
    for (int q = 0; q < m; ++q) {
      const int gq = d[3 * q] / 3;
      const int last = group_ptr[static_cast<size_t>(gq) + 1] - group_ptr[static_cast<size_t>(gq)] - 1;  // the diagonal group's index
      for (int p = 0; p < m; ++p) {
        if (d[3 * p] > d[3 * q]) continue;
        const int k = rows[static_cast<size_t>(fill[static_cast<size_t>(gq)]++)];
        for (int c = 0; c < 3; ++c) {
          const int base = pattern_.col_ptr[static_cast<size_t>(d[3 * q] + c)] + 3 * k;
          for (int a = 0; a < 3; ++a) {
            // Within the diagonal group only the upper triangle (a <= c) is stored.
            if (k == last && a > c) continue;
            slot[static_cast<size_t>(3 * q + c) * static_cast<size_t>(s) + static_cast<size_t>(3 * p + a)] = base + a;
          }
        }
      }
    }
  }
  return true;
}

bool SparseAssembler::scatter(const EnergyList& energies, const Configuration& q, const std::function<void(HessianSink&)>& emit) {
  bool rebuilt = false;
  if (!analyzed() || pattern_.n != q.layout().size()) {
    analyze(energies, q);
    rebuilt = true;
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    std::fill(values_.begin(), values_.end(), 0.0);
    ValueSink sink(*this);
    emit(sink);
    if (sink.complete()) return rebuilt;
    analyze(energies, q);
    rebuilt = true;
  }
  throw std::logic_error("SparseAssembler: the energies emit a different block sequence at every call");
}

bool SparseAssembler::assemble(const EnergyList& energies, const Configuration& q, PsdProjection projection) {
  return scatter(energies, q, [&](HessianSink& sink) {
    for (const Energy* e : energies) e->add_hessian(q, projection, sink);
  });
}

bool SparseAssembler::assemble_all(const EnergyList& energies, const Configuration& q, PsdProjection projection, double& energy,
                                   Eigen::VectorXd& g) {
  return scatter(energies, q, [&](HessianSink& sink) {
    g = Eigen::VectorXd::Zero(q.layout().size());
    energy = 0.0;
    for (const Energy* e : energies) energy += e->add_all(q, g, projection, sink);
  });
}

Eigen::MatrixXd SparseAssembler::dense() const {
  const int n = pattern_.n;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int c = 0; c < n; ++c) {
    for (int k = pattern_.col_ptr[static_cast<size_t>(c)]; k < pattern_.col_ptr[static_cast<size_t>(c) + 1]; ++k) {
      const int r = pattern_.row_idx[static_cast<size_t>(k)];
      H(r, c) = values_[static_cast<size_t>(k)];
      H(c, r) = values_[static_cast<size_t>(k)];
    }
  }
  return H;
}

FixedUnknowns::FixedUnknowns(const SymmetricPattern& p, const std::vector<int>& unknowns) {
  if (unknowns.empty()) return;
  fixed_.assign(static_cast<size_t>(p.n), 0);
  for (int d : unknowns) {
    if (d < 0 || d >= p.n) throw std::invalid_argument("fixed unknown " + std::to_string(d) + " is out of range [0, " + std::to_string(p.n) + ")");
    fixed_[static_cast<size_t>(d)] = 1;
  }
  for (int j = 0; j < p.n; ++j) {
    for (int k = p.col_ptr[static_cast<size_t>(j)]; k < p.col_ptr[static_cast<size_t>(j) + 1]; ++k) {
      const int i = p.row_idx[static_cast<size_t>(k)];
      if (!fixed_[static_cast<size_t>(i)] && !fixed_[static_cast<size_t>(j)]) continue;
      (i == j ? diagonal_ : off_diagonal_).push_back(k);
    }
  }
}

void FixedUnknowns::apply(std::vector<double>& values) const {
  for (int k : off_diagonal_) values[static_cast<size_t>(k)] = 0.0;
  for (int k : diagonal_) values[static_cast<size_t>(k)] = 1.0;
}

void FixedUnknowns::apply(Eigen::VectorXd& g) const {
  if (fixed_.empty()) return;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    if (fixed_[static_cast<size_t>(i)]) g(i) = 0.0;
  }
}

Eigen::VectorXd symmetric_product(const SymmetricPattern& p, const std::vector<double>& values, const Eigen::VectorXd& x) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(p.n);
  for (int j = 0; j < p.n; ++j) {
    const double xj = x(j);
    double yj = 0.0;
    for (int k = p.col_ptr[static_cast<size_t>(j)]; k < p.col_ptr[static_cast<size_t>(j) + 1]; ++k) {
      const int i = p.row_idx[static_cast<size_t>(k)];
      const double a = values[static_cast<size_t>(k)];
      if (i == j) {
        yj += a * xj;
      } else {
        y(i) += a * xj;
        yj += a * x(i);
      }
    }
    y(j) += yj;
  }
  return y;
}

}  // namespace torsomorph
