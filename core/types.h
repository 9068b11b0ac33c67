#pragma once
/// @file
/// Basic numeric types shared by every folder. SI units inside (m, N, Pa, rad).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace torsomorph {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

/// Rigid transform X_AB: pose of frame B in frame A (Drake's monogram notation).
/// A point p_B expressed in B maps to p_A = R * p_B + t.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< orientation R_AB
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      ///< position p_AoBo_A [m]

  static Pose identity() { return {}; }
  /// X_AC = X_AB * X_BC.
  Pose operator*(const Pose& X_BC) const { return {R * X_BC.R, R * X_BC.t + t}; }
  /// X_BA from X_AB.
  Pose inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  /// p_A from p_B.
  Eigen::Vector3d apply(const Eigen::Vector3d& p_B) const { return R * p_B + t; }
};

}  // namespace torsomorph
