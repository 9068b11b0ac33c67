#pragma once
/// @file
/// A block of soft tissue meshed by TetGen around two rigid bones: the reference problem of
/// the coupled solver (tests and bench) until the template torso exists.

#include <memory>
#include <string>
#include <vector>

#include "coupling/embedded_tissue.h"
#include "meshing/tetrahedralize.h"
#include "multibody/target_spring.h"

namespace torsomorph {

struct SoftBlock {
  std::vector<std::string> bone_names;   ///< "bone_a", "bone_b"
  std::vector<TriangleMesh> bone_surfaces;  ///< at rest, in metres
  std::vector<Pose> bone_rest;            ///< bone frames at rest (box centres)
  VolumeMesh volume;
  std::unique_ptr<EmbeddedTissue> tissue;
  TargetSprings targets;  ///< bone_a pulled, bone_b held softly
  Configuration rest;
};

/// A 200 x 100 x 100 mm block (soft tissue, Material::soft_tissue()) around two 30 mm cubic
/// bones 80 mm apart. Bone A's target is moved by `pull` [m] and rotated by `twist` [rad]
/// about y, with weights 1e4 N/m and 10 N m/rad; bone B is held at rest by 100 N/m and
/// 1 N m/rad. `max_tet_volume` [m^3] sets the resolution (2e-7: about 10k tetrahedra).
SoftBlock make_soft_block(double max_tet_volume, const Eigen::Vector3d& pull = Eigen::Vector3d(0.01, 0.0, 0.0),
                          double twist = 0.1);

}  // namespace torsomorph
