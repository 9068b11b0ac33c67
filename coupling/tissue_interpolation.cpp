#include "coupling/tissue_interpolation.h"

#include <algorithm>
#include <vector>

#include <Eigen/SVD>
#include <Eigen/Sparse>

#include "coupling/sparse_cholesky.h"

namespace torsomorph {

struct TissueInterpolation::Impl {
  const EmbeddedTissue* tissue = nullptr;
  Configuration rest;
  std::vector<bool> driving;                   // per bone
  Eigen::Matrix3Xd rest_nodes;                 // every mesh node at rest [m]
  Eigen::SparseMatrix<double> coupling;        // K_fe: free rows, embedded columns
  std::vector<int> embedded;                   // mesh node of each embedded column
  std::vector<int> free_node;                  // mesh node of each free row
  // CHOLMOD with AMD: one factorization per interpolation, where METIS's costlier ordering
  // does not pay for itself.
  SparseCholesky solver{CholeskyOptions{CholeskyOptions::Ordering::kAmd, true}};
  bool ok = false;
};

TissueInterpolation::TissueInterpolation(const EmbeddedTissue& tissue, const Configuration& rest, const std::vector<bool>& driving)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.tissue = &tissue;
  m.rest = rest;
  m.driving = driving.empty() ? std::vector<bool>(static_cast<size_t>(rest.num_bodies()), true) : driving;
  m.driving.resize(static_cast<size_t>(rest.num_bodies()), true);
  const TetMesh& mesh = tissue.elasticity().mesh();
  const EmbeddedNodes& nodes = tissue.nodes();
  m.rest_nodes = nodes.positions(rest);
  const int n = mesh.num_nodes();
  std::vector<int> column(static_cast<size_t>(n), -1), row(static_cast<size_t>(n), -1);
  for (int a = 0; a < n; ++a) {
    if (nodes.body(a) == kFreeNode || !m.driving[static_cast<size_t>(nodes.body(a))]) {
      row[static_cast<size_t>(a)] = static_cast<int>(m.free_node.size());
      m.free_node.push_back(a);
    } else {
      column[static_cast<size_t>(a)] = static_cast<int>(m.embedded.size());
      m.embedded.push_back(a);
    }
  }
  std::vector<Eigen::Triplet<double>> ff, fe;
  for (int e = 0; e < mesh.num_tets(); ++e) {
    Eigen::Matrix3d dm;
    const int t[4] = {mesh.tets(0, e), mesh.tets(1, e), mesh.tets(2, e), mesh.tets(3, e)};
    for (int k = 0; k < 3; ++k) dm.col(k) = m.rest_nodes.col(t[k + 1]) - m.rest_nodes.col(t[0]);
    const double volume = std::abs(dm.determinant()) / 6.0;
    if (!(volume > 0.0)) continue;
    const Eigen::Matrix3d inv = dm.inverse();
    Eigen::Matrix<double, 3, 4> grad;  // grad phi_a as columns
    for (int k = 0; k < 3; ++k) grad.col(k + 1) = inv.row(k).transpose();
    grad.col(0) = -(grad.col(1) + grad.col(2) + grad.col(3));
    for (int a = 0; a < 4; ++a) {
      const int r = row[static_cast<size_t>(t[a])];
      if (r < 0) continue;
      for (int b = 0; b < 4; ++b) {
        const double k = volume * grad.col(a).dot(grad.col(b));
        const int f = row[static_cast<size_t>(t[b])];
        if (f >= 0) ff.emplace_back(r, f, k);
        else fe.emplace_back(r, column[static_cast<size_t>(t[b])], k);
      }
    }
  }
  const int free = static_cast<int>(m.free_node.size());
  Eigen::SparseMatrix<double> kff(free, free);
  kff.setFromTriplets(ff.begin(), ff.end());
  m.coupling.resize(free, static_cast<int>(m.embedded.size()));
  m.coupling.setFromTriplets(fe.begin(), fe.end());
  if (free == 0) {
    m.ok = true;
    return;
  }
  // The upper triangle as the pattern and values SparseCholesky takes.
  const Eigen::SparseMatrix<double> upper = kff.triangularView<Eigen::Upper>();
  SymmetricPattern pattern;
  pattern.n = free;
  pattern.col_ptr.assign(upper.outerIndexPtr(), upper.outerIndexPtr() + free + 1);
  pattern.row_idx.assign(upper.innerIndexPtr(), upper.innerIndexPtr() + upper.nonZeros());
  pattern.diagonal.assign(static_cast<size_t>(free), -1);
  for (int c = 0; c < free; ++c) {
    for (int k = pattern.col_ptr[static_cast<size_t>(c)]; k < pattern.col_ptr[static_cast<size_t>(c) + 1]; ++k) {
      if (pattern.row_idx[static_cast<size_t>(k)] == c) pattern.diagonal[static_cast<size_t>(c)] = k;
    }
    if (pattern.diagonal[static_cast<size_t>(c)] < 0) return;  // a free node in no element: not ok
  }
  m.solver.analyze(pattern);
  m.ok = m.solver.factorize(std::vector<double>(upper.valuePtr(), upper.valuePtr() + upper.nonZeros())) && !m.embedded.empty();
}

TissueInterpolation::~TissueInterpolation() = default;

bool TissueInterpolation::ok() const { return impl_->ok; }

Eigen::Matrix3Xd TissueInterpolation::interpolate(const Configuration& q) const {
  const Impl& m = *impl_;
  const EmbeddedNodes& nodes = m.tissue->nodes();
  Eigen::Matrix3Xd x = m.rest_nodes;
  Eigen::MatrixXd boundary(static_cast<Eigen::Index>(m.embedded.size()), 3);
  for (size_t c = 0; c < m.embedded.size(); ++c) {
    const int a = m.embedded[c];
    x.col(a) = nodes.position(q, a);
    boundary.row(static_cast<Eigen::Index>(c)) = (x.col(a) - m.rest_nodes.col(a)).transpose();
  }
  if (!m.ok || m.free_node.empty()) return x;
  const Eigen::MatrixXd rhs = -(m.coupling * boundary);
  Eigen::MatrixXd u(rhs.rows(), 3);
  for (int k = 0; k < 3; ++k) u.col(k) = m.solver.solve(rhs.col(k));
  if (!u.allFinite()) return x;
  for (size_t f = 0; f < m.free_node.size(); ++f) {
    const int a = m.free_node[f];
    x.col(a) = m.rest_nodes.col(a) + u.row(static_cast<Eigen::Index>(f)).transpose();
  }
  return x;
}

void TissueInterpolation::apply(Configuration& q) const {
  const EmbeddedNodes& nodes = impl_->tissue->nodes();
  const Eigen::Matrix3Xd x = interpolate(q);
  for (int a = 0; a < nodes.size(); ++a) {
    if (nodes.body(a) == kFreeNode) q.node(nodes.free_index(a)) = x.col(a);
  }
}

std::vector<Pose> TissueInterpolation::carried_bones(const Configuration& q) const {
  const Impl& m = *impl_;
  const EmbeddedNodes& nodes = m.tissue->nodes();
  const Eigen::Matrix3Xd x = interpolate(q);
  std::vector<Pose> out = q.bodies();
  std::vector<std::vector<int>> members(static_cast<size_t>(q.num_bodies()));
  for (int a = 0; a < nodes.size(); ++a) {
    const int b = nodes.body(a);
    if (b != kFreeNode && !m.driving[static_cast<size_t>(b)]) members[static_cast<size_t>(b)].push_back(a);
  }
  for (int b = 0; b < q.num_bodies(); ++b) {
    const std::vector<int>& on = members[static_cast<size_t>(b)];
    if (m.driving[static_cast<size_t>(b)]) continue;
    out[static_cast<size_t>(b)] = m.rest.body(b);
    if (on.size() < 3) continue;
    Eigen::Matrix3Xd from(3, static_cast<Eigen::Index>(on.size())), to(3, static_cast<Eigen::Index>(on.size()));
    for (size_t k = 0; k < on.size(); ++k) {
      from.col(static_cast<Eigen::Index>(k)) = m.rest_nodes.col(on[k]);
      to.col(static_cast<Eigen::Index>(k)) = x.col(on[k]);
    }
    out[static_cast<size_t>(b)] = best_rigid_motion(from, to) * m.rest.body(b);
  }
  return out;
}

Pose best_rigid_motion(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
  Pose M;
  M.R.setIdentity();
  const Eigen::Index n = from.cols();
  if (n == 0) {
    M.t.setZero();
    return M;
  }
  const Eigen::Vector3d cf = from.rowwise().mean(), ct = to.rowwise().mean();
  if (n >= 3) {
    const Eigen::Matrix3d C = (to.colwise() - ct) * (from.colwise() - cf).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    M.R = svd.matrixU() * d * svd.matrixV().transpose();
  }
  M.t = ct - M.R * cf;
  return M;
}

int count_collapsed_elements(const EmbeddedTissue& tissue, const Configuration& q, double min_volume_ratio) {
  const TetElasticity& el = tissue.elasticity();
  const Eigen::Matrix3Xd x = tissue.node_positions(q);
  int count = 0;
  for (int e = 0; e < el.num_elements(); ++e) {
    if (!(el.deformation_gradient(e, el.gather(e, x)).determinant() > min_volume_ratio)) ++count;
  }
  return count;
}

}  // namespace torsomorph
