#include "coupling/embedded_nodes.h"

#include <stdexcept>
#include <string>

#include "core/so3.h"

namespace torsomorph {

EmbeddedNodes::EmbeddedNodes(std::vector<int> node_body, const Eigen::Matrix3Xd& rest, const std::vector<Pose>& bodies,
                             int first_free_node)
    : node_body_(std::move(node_body)), first_free_(first_free_node) {
  const int n = static_cast<int>(node_body_.size());
  if (rest.cols() != n) {
    throw std::invalid_argument("embedded nodes: " + std::to_string(n) + " bindings for " + std::to_string(rest.cols()) + " points");
  }
  free_index_.assign(static_cast<size_t>(n), -1);
  p_body_ = Eigen::Matrix3Xd::Zero(3, n);
  for (int i = 0; i < n; ++i) {
    const int b = node_body_[static_cast<size_t>(i)];
    if (b == kFreeNode) {
      free_index_[static_cast<size_t>(i)] = first_free_ + num_free_++;
    } else if (b < 0 || b >= static_cast<int>(bodies.size())) {
      throw std::invalid_argument("embedded nodes: node " + std::to_string(i) + " is bound to bone " + std::to_string(b) + " of " +
                                  std::to_string(bodies.size()));
    } else {
      p_body_.col(i) = bodies[static_cast<size_t>(b)].inverse().apply(rest.col(i));
    }
  }
  rest_free_.resize(3, num_free_);
  for (int i = 0; i < n; ++i) {
    if (free_index_[static_cast<size_t>(i)] >= 0) rest_free_.col(free_index_[static_cast<size_t>(i)] - first_free_) = rest.col(i);
  }
}

Eigen::Vector3d EmbeddedNodes::position(const Configuration& q, int n) const {
  const int b = node_body_[static_cast<size_t>(n)];
  if (b == kFreeNode) return q.node(free_index_[static_cast<size_t>(n)]);
  return q.body(b).apply(p_body_.col(n));
}

Eigen::Matrix3Xd EmbeddedNodes::positions(const Configuration& q) const {
  Eigen::Matrix3Xd x(3, size());
  for (int i = 0; i < size(); ++i) x.col(i) = position(q, i);
  return x;
}

Eigen::Matrix3Xd EmbeddedNodes::free_rest_positions() const { return rest_free_; }

Eigen::Matrix<double, 3, 6> EmbeddedNodes::body_jacobian(const Configuration& q, int n) const {
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>().setIdentity();
  J.rightCols<3>() = -q.body(body(n)).R * hat(p_body_.col(n));
  return J;
}

Eigen::Matrix3d EmbeddedNodes::rotation_term(const Configuration& q, int n, const Eigen::Vector3d& g) const {
  const Eigen::Vector3d p = p_body_.col(n);
  const Eigen::Vector3d c = q.body(body(n)).R.transpose() * g;
  return 0.5 * (c * p.transpose() + p * c.transpose()) - c.dot(p) * Eigen::Matrix3d::Identity();
}

EmbeddedNodes::Group EmbeddedNodes::group(const int* nodes, int count, const DofLayout& dofs) const {
  if (count < 1 || count > kMaxGroup) throw std::invalid_argument("embedded nodes: a group has 1 to 4 points");
  Group l;
  l.points = count;
  for (int a = 0; a < count; ++a) {
    const int node = nodes[a];
    l.nodes[a] = node;
    const int b = node_body_[static_cast<size_t>(node)];
    l.embedded[a] = b != kFreeNode;
    if (!l.embedded[a]) {
      l.column[a] = l.size;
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
    l.column[a] = l.body_column[slot];
  }
  return l;
}

void EmbeddedNodes::pull_back(const Configuration& q, const Group& l, const Eigen::Ref<const Eigen::VectorXd>& gx,
                              const Eigen::Ref<const Eigen::MatrixXd>& Hx, LocalVector& g, LocalMatrix* H,
                              PsdProjection projection) const {
  if (l.body_count == 0) {  // free points only: the local unknowns are their coordinates
    g = gx;
    if (H) *H = Hx;
    return;
  }
  // J^T gx and J^T Hx J, where J (the Jacobian of the points' coordinates with respect to
  // the group's unknowns) is an identity block for a free point and the 3 x 6 body
  // Jacobian for an embedded one: block by block, with fixed-size products.
  Eigen::Matrix<double, 3, 6> Jb[kMaxGroup];
  for (int a = 0; a < l.points; ++a) {
    if (l.embedded[a]) Jb[a] = body_jacobian(q, l.nodes[a]);
  }
  g = LocalVector::Zero(l.size);
  for (int a = 0; a < l.points; ++a) {
    const Eigen::Vector3d ga = gx.segment<3>(3 * a);
    if (l.embedded[a]) g.segment<6>(l.column[a]) += Jb[a].transpose() * ga;
    else g.segment<3>(l.column[a]) += ga;
  }
  if (!H) return;
  *H = LocalMatrix::Zero(l.size, l.size);
  for (int a = 0; a < l.points; ++a) {
    for (int b = 0; b < l.points; ++b) {
      const Eigen::Matrix3d Hab = Hx.block<3, 3>(3 * a, 3 * b);
      const int ca = l.column[a], cb = l.column[b];
      if (l.embedded[a] && l.embedded[b]) H->block<6, 6>(ca, cb) += Jb[a].transpose() * Hab * Jb[b];
      else if (l.embedded[a]) H->block<6, 3>(ca, cb) += Jb[a].transpose() * Hab;
      else if (l.embedded[b]) H->block<3, 6>(ca, cb) += Hab * Jb[b];
      else H->block<3, 3>(ca, cb) += Hab;
    }
  }
  for (int s = 0; s < l.body_count; ++s) {
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int a = 0; a < l.points; ++a) {
      if (l.embedded[a] && l.column[a] == l.body_column[s]) C += rotation_term(q, l.nodes[a], gx.segment<3>(3 * a));
    }
    project_psd(C, projection);
    H->block<3, 3>(l.body_column[s] + 3, l.body_column[s] + 3) += C;
  }
}

}  // namespace torsomorph
