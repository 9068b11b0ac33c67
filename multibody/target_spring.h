#pragma once
/// @file
/// Fitting springs that pull a frame on a bone towards a target pose (Koutras et al.
/// 2022, Eq. 1).

#include <string>

#include "multibody/spring6_energy.h"

namespace torsomorph {

/// Weights of one target spring, in the bone frame's local axes (Eq. 1's k_x and k_theta).
struct TargetWeights {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< [N/m]
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();     ///< [N m/rad]
};

/// E_fitting = sum_i dtheta_i^T diag(k_theta,i) dtheta_i + dx_i^T diag(k_x,i) dx_i with
/// dtheta_i = AxisAngle(R_i^T R*_i) and dx_i = R_i^T (x_i - x*_i): exactly the paper's
/// Eq. 1 (no factor 1/2, so a weight w acts as a spring of stiffness 2w).
/// Weights up to about 1e12 act as near-constraints: the projected Hessian is the
/// Gauss-Newton J^T K J (eigen-clamping the exact one left a near-singular direction), and
/// the solver's convergence test is affine invariant, so they do not wreck the solve.
class TargetSprings final : public Spring6Energy {
 public:
  std::string name() const override { return "targets"; }

  /// Adds a spring from frame `f` on a body to the world pose X_W_target; returns its index.
  int add(std::string name, const Frame& f, const Pose& X_W_target, const TargetWeights& w);

  Pose target(int i) const { return element(i).b.X_BF; }
  void set_target(int i, const Pose& X_W_target);
  TargetWeights weights(int i) const;
  void set_weights(int i, const TargetWeights& w);
};

}  // namespace torsomorph
