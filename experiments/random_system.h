#pragma once
/// @file
/// Seeded random multibody systems for benchmarks and solver tests.

#include <cstdint>

#include "core/configuration.h"
#include "multibody/compliant_joint.h"
#include "multibody/target_spring.h"

namespace torsomorph {

struct RandomSystem {
  Configuration rest;
  CompliantJoints joints;
  TargetSprings targets;
};

/// `bodies` rigid bodies scattered in a 0.5 m cube, joined by a random spanning tree of
/// joints plus `extra_joints` joints between random near pairs (loops), with Table 2
/// stiffness scaled by a random factor in [0.5, 2]; target springs on `target_fraction`
/// of the bodies, pulling them by up to 20 mm and 0.3 rad. Deterministic for a seed.
RandomSystem make_random_system(int bodies, int extra_joints, double target_fraction, std::uint64_t seed);

}  // namespace torsomorph
