#pragma once
/// @file
/// Unknowns of a mechanics problem: rigid-body poses and free node positions, and the
/// layout of the Newton increment vector over them.

#include <vector>

#include <Eigen/Core>

#include "core/types.h"

namespace torsomorph {

/// Layout of the increment vector dx: bodies first, 6 entries each
/// (translation increment in world coordinates [m], then rotation increment in the body
/// frame [rad]), then free nodes, 3 entries each (world displacement [m]).
class DofLayout {
 public:
  DofLayout() = default;
  DofLayout(int num_bodies, int num_nodes);

  int num_bodies() const { return num_bodies_; }
  int num_nodes() const { return num_nodes_; }
  /// Total number of unknowns, 6 * bodies + 3 * nodes.
  int size() const { return 6 * num_bodies_ + 3 * num_nodes_; }
  /// First entry of body b: translation at [0, 3), rotation at [3, 6).
  int body(int b) const { return 6 * b; }
  int body_translation(int b) const { return 6 * b; }
  int body_rotation(int b) const { return 6 * b + 3; }
  /// First entry of free node n.
  int node(int n) const { return 6 * num_bodies_ + 3 * n; }

 private:
  int num_bodies_ = 0;
  int num_nodes_ = 0;
};

/// A point in the configuration space: poses X_WB of the rigid bodies and world positions
/// of the free nodes. Moves on the manifold with `retract`, the pose update every solver
/// and every finite-difference test uses.
class Configuration {
 public:
  Configuration() = default;
  Configuration(std::vector<Pose> bodies, Eigen::Matrix3Xd nodes);

  const DofLayout& layout() const { return layout_; }
  int num_bodies() const { return layout_.num_bodies(); }
  int num_nodes() const { return layout_.num_nodes(); }

  const Pose& body(int b) const { return bodies_[static_cast<size_t>(b)]; }
  Pose& body(int b) { return bodies_[static_cast<size_t>(b)]; }
  const std::vector<Pose>& bodies() const { return bodies_; }
  Eigen::Ref<const Eigen::Vector3d> node(int n) const { return nodes_.col(n); }
  Eigen::Ref<Eigen::Vector3d> node(int n) { return nodes_.col(n); }
  const Eigen::Matrix3Xd& nodes() const { return nodes_; }

  /// In place: t <- t + s u, R <- R exp([s w]x), x <- x + s d for increment dx = (u, w, d).
  void retract(const Eigen::Ref<const Eigen::VectorXd>& dx, double s = 1.0);
  /// Copy moved by s * dx.
  Configuration retracted(const Eigen::Ref<const Eigen::VectorXd>& dx, double s = 1.0) const;

 private:
  DofLayout layout_;
  std::vector<Pose> bodies_;
  Eigen::Matrix3Xd nodes_;
};

}  // namespace torsomorph
