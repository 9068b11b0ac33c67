#pragma once
/// @file
/// Global scale and placement of a template (paper section 3.1).

#include "anatomy/torso_template.h"

namespace torsomorph {

/// The template scaled by diag(scale) = (transversal, longitudinal, sagittal) about the
/// origin, then translated by `offset` [mm]. Surfaces, cores, anchors, landmarks, joint
/// frames and tissue nodes follow; bone and joint frames keep their superior axis along the
/// transformed endplate normal. The result is again a rest state.
TorsoTemplate scaled_template(const TorsoTemplate& tpl, const Eigen::Vector3d& scale, const Eigen::Vector3d& offset);

/// Outer width of the rib cage at rib `level` (both ribs' x extent) [mm].
double template_rib_cage_width(const TorsoTemplate& tpl, int level);

}  // namespace torsomorph
