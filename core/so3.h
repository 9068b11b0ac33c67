#pragma once
/// @file
/// SO(3) helpers: hat/vee, exponential and logarithm maps, their Jacobians, and the
/// scalar function behind the analytic derivatives of the log map.
///
/// Conventions: rotation vectors theta = angle * axis (rad); `exp_so3(w)` is Rodrigues'
/// formula; pose updates act on the right, R <- R * exp([w]x), so w is an increment
/// expressed in the body frame.

#include "core/types.h"

namespace torsomorph {

/// [v]x, the skew matrix with [v]x u = v x u.
Eigen::Matrix3d hat(const Eigen::Vector3d& v);
/// Inverse of hat for the skew-symmetric part: vee(S) = v with [v]x = (S - S^T) / 2.
Eigen::Vector3d vee(const Eigen::Matrix3d& S);

/// exp([w]x), accurate for |w| -> 0.
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w);
/// log(R) as a rotation vector with angle in [0, pi]; accurate near 0 and near pi.
Eigen::Vector3d log_so3(const Eigen::Matrix3d& R);

/// Right Jacobian J_r(w): exp([w + dw]x) ~= exp([w]x) exp([J_r(w) dw]x).
Eigen::Matrix3d right_jacobian_so3(const Eigen::Vector3d& w);
/// Inverse right Jacobian: log(exp([w]x) exp([d]x)) ~= w + J_r^{-1}(w) d.
Eigen::Matrix3d right_jacobian_inverse_so3(const Eigen::Vector3d& w);
/// Left Jacobian J_l(w) = J_r(-w): exp([w + dw]x) ~= exp([J_l(w) dw]x) exp([w]x).
Eigen::Matrix3d left_jacobian_so3(const Eigen::Vector3d& w);
/// Inverse left Jacobian: log(exp([d]x) exp([w]x)) ~= w + J_l^{-1}(w) d.
Eigen::Matrix3d left_jacobian_inverse_so3(const Eigen::Vector3d& w);

/// The log map written on the four linear features of a rotation matrix Q:
/// v = vee(Q) = (Q - Q^T)/2 as a vector and c = (trace(Q) - 1) / 2, so that
/// log(Q) = h(c) v with h(c) = acos(c) / sqrt(1 - c^2) (= angle / sin(angle)).
/// Returns h, dh/dc and d2h/dc2; a series in (1 - c) is used near c = 1, where h is
/// smooth but the closed form cancels. Valid for c in (-1, 1 + 1e-6].
struct LogScale {
  double h = 1.0;
  double dh = -1.0 / 3.0;
  double d2h = 4.0 / 15.0;
};
LogScale log_scale(double c);

/// Rotation matrix re-orthonormalized (nearest rotation via a unit quaternion).
Eigen::Matrix3d orthonormalized(const Eigen::Matrix3d& R);

}  // namespace torsomorph
