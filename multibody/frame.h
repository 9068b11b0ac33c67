#pragma once
/// @file
/// Frames attached to rigid bodies.

#include "core/configuration.h"
#include "core/types.h"

namespace torsomorph {

/// Body index that stands for the fixed world frame.
inline constexpr int kWorld = -1;

/// A frame F fixed on body `body` (or on the world when body == kWorld), at pose X_BF in
/// the body frame [m].
struct Frame {
  int body = kWorld;
  Pose X_BF;
};

/// Pose of the body in the configuration, identity for the world.
inline Pose body_pose(const Configuration& q, int body) { return body == kWorld ? Pose{} : q.body(body); }

/// X_WF, the world pose of frame f in configuration q.
inline Pose world_pose(const Configuration& q, const Frame& f) { return body_pose(q, f.body) * f.X_BF; }

/// The frame on `body` that coincides with the world pose X_WF when the body is at X_WB.
inline Frame frame_at(int body, const Pose& X_WB, const Pose& X_WF) { return {body, X_WB.inverse() * X_WF}; }

}  // namespace torsomorph
