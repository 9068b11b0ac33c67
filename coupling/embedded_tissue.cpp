#include "coupling/embedded_tissue.h"

#include <stdexcept>
#include <string>

#include "core/psd.h"
#include "core/so3.h"

namespace torsomorph {

struct EmbeddedTissue::Layout {
  int size = 0;               // local unknowns
  int dofs[24];               // global index of each local unknown
  int node_column[4];         // first local unknown of node a (free: its 3; embedded: its bone's 6)
  bool embedded[4];
  int body_count = 0;
  int bodies[4];              // distinct bones of the element, in first-seen order
  int body_column[4];
};

EmbeddedTissue::EmbeddedTissue(TetElasticity elasticity, std::vector<int> node_body, const std::vector<Pose>& bodies,
                               int first_free_node)
    : elasticity_(std::move(elasticity)), node_body_(std::move(node_body)), first_free_(first_free_node) {
  const TetMesh& mesh = elasticity_.mesh();
  const int n = mesh.num_nodes();
  if (static_cast<int>(node_body_.size()) != n) {
    throw std::invalid_argument("embedded tissue: " + std::to_string(node_body_.size()) + " node bindings for " +
                                std::to_string(n) + " nodes");
  }
  free_index_.assign(static_cast<size_t>(n), -1);
  p_body_ = Eigen::Matrix3Xd::Zero(3, n);
  for (int i = 0; i < n; ++i) {
    const int b = node_body_[static_cast<size_t>(i)];
    if (b == kFreeNode) {
      free_index_[static_cast<size_t>(i)] = first_free_ + num_free_++;
    } else if (b < 0 || b >= static_cast<int>(bodies.size())) {
      throw std::invalid_argument("embedded tissue: node " + std::to_string(i) + " is bound to bone " +
                                  std::to_string(b) + " of " + std::to_string(bodies.size()));
    } else {
      p_body_.col(i) = bodies[static_cast<size_t>(b)].inverse().apply(mesh.nodes.col(i));
    }
  }
  rigid_.assign(static_cast<size_t>(mesh.num_tets()), 0);
  for (int e = 0; e < mesh.num_tets(); ++e) {
    const int b0 = node_body_[static_cast<size_t>(mesh.tets(0, e))];
    bool same = b0 != kFreeNode;
    for (int k = 1; k < 4 && same; ++k) same = node_body_[static_cast<size_t>(mesh.tets(k, e))] == b0;
    rigid_[static_cast<size_t>(e)] = same;
  }
}

Eigen::Matrix3Xd EmbeddedTissue::free_rest_positions() const {
  Eigen::Matrix3Xd x(3, num_free_);
  for (int i = 0; i < elasticity_.mesh().num_nodes(); ++i) {
    if (free_index_[static_cast<size_t>(i)] >= 0) x.col(free_index_[static_cast<size_t>(i)] - first_free_) = elasticity_.mesh().nodes.col(i);
  }
  return x;
}

Eigen::Vector3d EmbeddedTissue::node_position(const Configuration& q, int n) const {
  const int b = node_body_[static_cast<size_t>(n)];
  if (b == kFreeNode) return q.node(free_index_[static_cast<size_t>(n)]);
  return q.body(b).apply(p_body_.col(n));
}

Eigen::Matrix3Xd EmbeddedTissue::node_positions(const Configuration& q) const {
  const int n = elasticity_.mesh().num_nodes();
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0; i < n; ++i) x.col(i) = node_position(q, i);
  return x;
}

EmbeddedTissue::Layout EmbeddedTissue::element_layout(int e, const DofLayout& dofs) const {
  Layout l;
  for (int a = 0; a < 4; ++a) {
    const int node = elasticity_.mesh().tets(a, e);
    const int b = node_body_[static_cast<size_t>(node)];
    l.embedded[a] = b != kFreeNode;
    if (!l.embedded[a]) {
      l.node_column[a] = l.size;
      for (int k = 0; k < 3; ++k) l.dofs[l.size++] = dofs.node(free_index_[static_cast<size_t>(node)]) + k;
      continue;
    }
    int slot = -1;
    for (int j = 0; j < l.body_count; ++j) {
      if (l.bodies[j] == b) slot = j;
    }
    if (slot < 0) {
      slot = l.body_count++;
      l.bodies[slot] = b;
      l.body_column[slot] = l.size;
      for (int k = 0; k < 6; ++k) l.dofs[l.size++] = dofs.body(b) + k;
    }
    l.node_column[a] = l.body_column[slot];
  }
  return l;
}

double EmbeddedTissue::element(const Configuration& q, int e, const Layout& l, LocalVector& g, LocalMatrix* H,
                               PsdProjection projection) const {
  Matrix3x4d xe;
  for (int a = 0; a < 4; ++a) xe.col(a) = node_position(q, elasticity_.mesh().tets(a, e));
  Vector12d gx;
  Matrix12d Hx;
  const double energy = elasticity_.derivatives(e, xe, gx, H ? &Hx : nullptr, projection);
  if (l.body_count == 0) {  // four free nodes: the local unknowns are the node coordinates
    g = gx;
    if (H) *H = Hx;
    return energy;
  }

  // Jacobian of the 12 node coordinates with respect to the element's unknowns.
  LocalMatrix J = LocalMatrix::Zero(12, l.size);
  for (int a = 0; a < 4; ++a) {
    const int c = l.node_column[a];
    J.block<3, 3>(3 * a, c).setIdentity();
    if (l.embedded[a]) {
      const int node = elasticity_.mesh().tets(a, e);
      const Pose& X = q.body(node_body_[static_cast<size_t>(node)]);
      J.block<3, 3>(3 * a, c + 3) = -X.R * hat(p_body_.col(node));
    }
  }
  g = J.transpose() * gx;
  if (!H) return energy;
  *H = J.transpose() * Hx * J;
  // Second derivative of the rotation, per bone, projected on its own when asked so that
  // the sum stays PSD.
  for (int s = 0; s < l.body_count; ++s) {
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    const Pose& X = q.body(l.bodies[s]);
    for (int a = 0; a < 4; ++a) {
      if (!l.embedded[a] || l.node_column[a] != l.body_column[s]) continue;
      const Eigen::Vector3d p = p_body_.col(elasticity_.mesh().tets(a, e));
      const Eigen::Vector3d c = X.R.transpose() * gx.segment<3>(3 * a);
      C += 0.5 * (c * p.transpose() + p * c.transpose()) - c.dot(p) * Eigen::Matrix3d::Identity();
    }
    if (projection != PsdProjection::kNone) {
      Eigen::MatrixXd Cm = C;
      project_psd(Cm, projection);
      C = Cm;
    }
    H->block<3, 3>(l.body_column[s] + 3, l.body_column[s] + 3) += C;
  }
  return energy;
}

double EmbeddedTissue::value(const Configuration& q) const {
  double sum = 0.0;
  const TetMesh& mesh = elasticity_.mesh();
  for (int e = 0; e < mesh.num_tets(); ++e) {
    if (rigid_[static_cast<size_t>(e)]) continue;
    Matrix3x4d xe;
    for (int a = 0; a < 4; ++a) xe.col(a) = node_position(q, mesh.tets(a, e));
    sum += elasticity_.energy(e, xe);
  }
  return sum;
}

void EmbeddedTissue::add_gradient(const Configuration& q, Eigen::Ref<Eigen::VectorXd> g) const {
  LocalVector ge;
  for (int e = 0; e < elasticity_.num_elements(); ++e) {
    if (rigid_[static_cast<size_t>(e)]) continue;
    const Layout l = element_layout(e, q.layout());
    element(q, e, l, ge, nullptr, PsdProjection::kNone);
    for (int i = 0; i < l.size; ++i) g(l.dofs[i]) += ge(i);
  }
}

void EmbeddedTissue::add_hessian(const Configuration& q, PsdProjection projection, HessianSink& sink) const {
  LocalVector ge;
  LocalMatrix He;
  for (int e = 0; e < elasticity_.num_elements(); ++e) {
    if (rigid_[static_cast<size_t>(e)]) continue;
    const Layout l = element_layout(e, q.layout());
    element(q, e, l, ge, &He, projection);
    sink.add(std::span<const int>(l.dofs, static_cast<size_t>(l.size)), He);
  }
}

}  // namespace torsomorph
