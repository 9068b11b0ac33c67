#pragma once
/// @file
/// Points that are either free (three unknowns of a Configuration each) or embedded in a
/// bone B, where they move rigidly with it: x = t_B + R_B p_B, with p_B fixed at rest.
///
/// This is the mapping every energy on such points shares (soft tissue now; contact and
/// interpenetration later): positions, the 3 x 6 Jacobian of an embedded point with respect
/// to its bone's increments (u, w) of Configuration::retract,
///   dx/du = I,  dx/dw = -R_B [p_B]x,
/// and the term from the second derivative of the rotation for a force-gradient g on the
/// point, on the bone's (w, w) block:
///   sym(c p_B^T) - (c . p_B) I,  c = R_B^T g.
/// `pull_back` applies the chain rule to a group of up to four points (a tetrahedron, a
/// point and a triangle): gradient and Hessian with respect to the points' coordinates in,
/// gradient and Hessian with respect to the group's unknowns (free coordinates and the
/// six increments of each distinct bone) out.

#include <vector>

#include "core/configuration.h"
#include "core/psd.h"

namespace torsomorph {

/// Marker of a free node in a `node_body` list.
inline constexpr int kFreeNode = -1;

class EmbeddedNodes {
 public:
  static constexpr int kMaxGroup = 4;  ///< points in one group of pull_back
  using LocalVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6 * kMaxGroup, 1>;
  using LocalMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6 * kMaxGroup, 6 * kMaxGroup>;

  EmbeddedNodes() = default;
  /// `node_body[n]` is the bone point n is embedded in, or kFreeNode; `rest` holds the
  /// points at rest (world), `bodies` the bone poses at rest (p_B = X_WB^{-1} x_rest). Free
  /// points become the Configuration's nodes first_free_node, first_free_node + 1, ... in
  /// order. Throws std::invalid_argument for a binding to an unknown bone.
  EmbeddedNodes(std::vector<int> node_body, const Eigen::Matrix3Xd& rest, const std::vector<Pose>& bodies, int first_free_node = 0);

  int size() const { return static_cast<int>(node_body_.size()); }
  int num_free() const { return num_free_; }
  /// Bone of point n, or kFreeNode.
  int body(int n) const { return node_body_[static_cast<size_t>(n)]; }
  /// Configuration node index of free point n (-1 for an embedded point).
  int free_index(int n) const { return free_index_[static_cast<size_t>(n)]; }
  /// p_B of an embedded point (its position in its bone's frame).
  Eigen::Vector3d body_point(int n) const { return p_body_.col(n); }

  Eigen::Vector3d position(const Configuration& q, int n) const;
  Eigen::Matrix3Xd positions(const Configuration& q) const;
  /// Rest positions of the free points, the columns to put in a Configuration.
  Eigen::Matrix3Xd free_rest_positions() const;

  /// dx/d(u, w) of embedded point n: [I, -R_B [p_B]x]. Undefined for a free point.
  Eigen::Matrix<double, 3, 6> body_jacobian(const Configuration& q, int n) const;
  /// The rotation term on the bone's (w, w) block for a force-gradient g on point n.
  Eigen::Matrix3d rotation_term(const Configuration& q, int n, const Eigen::Vector3d& g) const;

  /// The unknowns of a group of points: free coordinates and each distinct bone's six.
  struct Group {
    int points = 0;
    int nodes[kMaxGroup];
    int size = 0;                // local unknowns
    int dofs[6 * kMaxGroup];     // global index of each local unknown
    int column[kMaxGroup];       // first local unknown of point a (free: its 3; embedded: its bone's 6)
    bool embedded[kMaxGroup];
    int body_count = 0;
    int bodies[kMaxGroup];       // distinct bones, in first-seen order
    int body_column[kMaxGroup];
  };
  Group group(const int* nodes, int count, const DofLayout& dofs) const;

  /// Chain rule for a group: `gx` (and `Hx`) with respect to the 3 * points coordinates of
  /// its points, to `g` (and, when H is given, `H`) on the group's unknowns; Hx is read only
  /// when H is given. With a projection, each bone's rotation term is projected to PSD on
  /// its own (Hx is expected projected already), so that H stays PSD.
  void pull_back(const Configuration& q, const Group& group, const Eigen::Ref<const Eigen::VectorXd>& gx,
                 const Eigen::Ref<const Eigen::MatrixXd>& Hx, LocalVector& g, LocalMatrix* H, PsdProjection projection) const;

 private:
  std::vector<int> node_body_;
  std::vector<int> free_index_;
  Eigen::Matrix3Xd p_body_;  // p_B of embedded points (unused columns for free points)
  Eigen::Matrix3Xd rest_free_;
  int first_free_ = 0;
  int num_free_ = 0;
};

}  // namespace torsomorph
