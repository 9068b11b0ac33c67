#pragma once
/// @file
/// Soft tissue coupled to rigid bones through embedded nodes.
///
/// Every tissue node is either free (three unknowns of the Configuration) or embedded in a
/// bone B, where it moves rigidly with it: x = t_B + R_B p_B, p_B fixed. Embedded nodes are
/// not unknowns: their forces and stiffness are mapped onto the bone's six unknowns by the
/// chain rule, including the term from the second derivative of the rotation,
/// H_ww += sym(c p_B^T) - (c . p_B) I with c = R_B^T g_x.

#include <vector>

#include "core/energy.h"
#include "fem/tet_elasticity.h"

namespace torsomorph {

/// Marker of a free node in the `node_body` list.
inline constexpr int kFreeNode = -1;

class EmbeddedTissue final : public Energy {
 public:
  /// `node_body[n]` is the bone node n is embedded in, or kFreeNode. Bone poses are taken
  /// from `bodies` (the rest configuration: p_B = X_WB^{-1} x_rest). Free nodes become the
  /// Configuration's nodes first_free_node, first_free_node + 1, ... in mesh order.
  EmbeddedTissue(TetElasticity elasticity, std::vector<int> node_body, const std::vector<Pose>& bodies,
                 int first_free_node = 0);

  std::string name() const override { return "tissue"; }
  double value(const Configuration& q) const override;
  void add_gradient(const Configuration& q, Eigen::Ref<Eigen::VectorXd> g) const override;
  void add_hessian(const Configuration& q, PsdProjection projection, HessianSink& sink) const override;

  const TetElasticity& elasticity() const { return elasticity_; }
  int num_free_nodes() const { return num_free_; }
  int num_embedded_nodes() const { return elasticity_.mesh().num_nodes() - num_free_; }
  /// Bone of node n, or kFreeNode.
  int node_body(int n) const { return node_body_[static_cast<size_t>(n)]; }
  /// Configuration node index of free node n (-1 for an embedded node).
  int free_index(int n) const { return free_index_[static_cast<size_t>(n)]; }

  /// Rest positions of the free nodes, the columns to put in a Configuration.
  Eigen::Matrix3Xd free_rest_positions() const;
  /// Current positions of all mesh nodes (free and embedded).
  Eigen::Matrix3Xd node_positions(const Configuration& q) const;

 private:
  struct Layout;  // unknowns of one element
  Layout element_layout(int e, const DofLayout& dofs) const;
  Eigen::Vector3d node_position(const Configuration& q, int n) const;
  /// Energy of element e and, optionally, its gradient and Hessian on the element's unknowns.
  using LocalVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 24, 1>;
  using LocalMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 24, 24>;
  double element(const Configuration& q, int e, const Layout& layout, LocalVector& g, LocalMatrix* H,
                 PsdProjection projection) const;

  TetElasticity elasticity_;
  std::vector<int> node_body_;
  std::vector<int> free_index_;
  Eigen::Matrix3Xd p_body_;     // p_B of embedded nodes (unused columns for free nodes)
  std::vector<char> rigid_;     // element with all nodes on one bone: no energy change
  int first_free_ = 0;
  int num_free_ = 0;
};

}  // namespace torsomorph
