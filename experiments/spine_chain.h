#pragma once
/// @file
/// A spine of 17 rigid vertebrae (T1..L5) joined by the paper's Table 2 joints, on a
/// healthy sagittal profile. The solver's reference problem (tests, demo, bench) until the
/// full template torso exists.

#include <memory>
#include <string>
#include <vector>

#include "core/configuration.h"
#include "multibody/compliant_joint.h"
#include "multibody/target_spring.h"

namespace torsomorph {

/// Names T1..T12, L1..L5.
const std::vector<std::string>& vertebra_names();

struct SpineChain {
  std::vector<std::string> names;  ///< body i is names[i], T1 first
  Configuration rest;              ///< vertebra centres and frames at rest [m]
  CompliantJoints joints;          ///< 16 intervertebral joints, zero energy at rest
  TargetSprings targets;           ///< empty until targets are added
  int index(const std::string& name) const;
};

/// Vertebral body centres from published body heights (Panjabi et al. 1991, 1992) and disc
/// heights, scaled to a spine of `t1_l5_length` [m] between the T1 and L5 centres, curved to
/// a thoracic kyphosis and lumbar lordosis of the given angles [deg] (Mac-Thiong et al. 2004
/// adolescent means by default). Body frames: x patient's left, y along the spine,
/// z anterior. Joints at the mid-point between centres, thoracic stiffness above L1, lumbar
/// from T12-L1 down.
SpineChain make_spine_chain(double t1_l5_length = 0.40, double kyphosis_deg = 40.0, double lordosis_deg = 45.0);

/// Pulls three vertebrae of the chain to the poses of a right thoracic scoliosis: T1 shifted
/// to the patient's right, the apex T8 shifted right, bent and axially rotated, L5 held at
/// rest; `apex_rotation_weight` sets the apex rotation weights [N m/rad] (the paper uses up
/// to 1e12). Returns the indices of the three springs.
std::vector<int> add_scoliosis_targets(SpineChain& chain, double apex_rotation_weight = 1e5);

}  // namespace torsomorph
