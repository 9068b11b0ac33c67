#include "coupling/embedded_tissue.h"

#include <stdexcept>
#include <string>


namespace torsomorph {

EmbeddedTissue::EmbeddedTissue(TetElasticity elasticity, std::vector<int> node_body, const std::vector<Pose>& bodies,
                               int first_free_node)
    : elasticity_(std::move(elasticity)) {
  const TetMesh& mesh = elasticity_.mesh();
  if (static_cast<int>(node_body.size()) != mesh.num_nodes()) {
    throw std::invalid_argument("embedded tissue: " + std::to_string(node_body.size()) + " node bindings for " +
                                std::to_string(mesh.num_nodes()) + " nodes");
  }
  nodes_ = EmbeddedNodes(std::move(node_body), mesh.nodes, bodies, first_free_node);
  rigid_.assign(static_cast<size_t>(mesh.num_tets()), 0);
  for (int e = 0; e < mesh.num_tets(); ++e) {
    const int b0 = nodes_.body(mesh.tets(0, e));
    bool same = b0 != kFreeNode;
    for (int k = 1; k < 4 && same; ++k) same = nodes_.body(mesh.tets(k, e)) == b0;
    rigid_[static_cast<size_t>(e)] = same;
  }
}

Matrix3x4d EmbeddedTissue::element_positions(const Configuration& q, int e) const {
  Matrix3x4d xe;
  for (int a = 0; a < 4; ++a) xe.col(a) = nodes_.position(q, elasticity_.mesh().tets(a, e));
  return xe;
}

EmbeddedNodes::Group EmbeddedTissue::element_group(int e, const DofLayout& dofs) const {
  const int tet[4] = {elasticity_.mesh().tets(0, e), elasticity_.mesh().tets(1, e), elasticity_.mesh().tets(2, e),
                      elasticity_.mesh().tets(3, e)};
  return nodes_.group(tet, 4, dofs);
}

double EmbeddedTissue::element(const Configuration& q, int e, const EmbeddedNodes::Group& group, EmbeddedNodes::LocalVector& g,
                               EmbeddedNodes::LocalMatrix* H, PsdProjection projection) const {
  Vector12d gx;
  Matrix12d Hx;
  const double energy = elasticity_.derivatives(e, element_positions(q, e), gx, H ? &Hx : nullptr, projection);
  nodes_.pull_back(q, group, gx, Hx, g, H, projection);
  return energy;
}

double EmbeddedTissue::value(const Configuration& q) const {
  double sum = 0.0;
  for (int e = 0; e < elasticity_.num_elements(); ++e) {
    if (!rigid_[static_cast<size_t>(e)]) sum += elasticity_.energy(e, element_positions(q, e));
  }
  return sum;
}

void EmbeddedTissue::add_gradient(const Configuration& q, Eigen::Ref<Eigen::VectorXd> g) const {
  EmbeddedNodes::LocalVector ge;
  for (int e = 0; e < elasticity_.num_elements(); ++e) {
    if (rigid_[static_cast<size_t>(e)]) continue;
    const EmbeddedNodes::Group l = element_group(e, q.layout());
    element(q, e, l, ge, nullptr, PsdProjection::kNone);
    for (int i = 0; i < l.size; ++i) g(l.dofs[i]) += ge(i);
  }
}

void EmbeddedTissue::add_hessian(const Configuration& q, PsdProjection projection, HessianSink& sink) const {
  EmbeddedNodes::LocalVector ge;
  EmbeddedNodes::LocalMatrix He;
  for (int e = 0; e < elasticity_.num_elements(); ++e) {
    if (rigid_[static_cast<size_t>(e)]) continue;
    const EmbeddedNodes::Group l = element_group(e, q.layout());
    element(q, e, l, ge, &He, projection);
    sink.add(std::span<const int>(l.dofs, static_cast<size_t>(l.size)), He);
  }
}

}  // namespace torsomorph
