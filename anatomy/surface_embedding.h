#pragma once
/// @file
/// Surfaces of the template carried by the deformed tissue and the bones: each vertex of a
/// template surface (the skin, a cartilage bar) is embedded at rest in the tetrahedron of the
/// tissue mesh that holds it (barycentric weights) or, inside a bone, in that bone (its
/// coordinates in the bone's frame), and follows them as a fit moves nodes and bones. The
/// output surfaces are then the template's own smooth surfaces, deformed, not faces of the
/// tetrahedra.

#include <vector>

#include <Eigen/Core>

#include "anatomy/torso_template.h"
#include "core/types.h"

namespace torsomorph {

/// Where one vertex is carried from.
struct EmbeddedVertex {
  enum class Carrier { kTissue, kBone, kNearestTetrahedron };
  Carrier carrier = Carrier::kTissue;
  int tet = -1;                                    ///< kTissue, kNearestTetrahedron: the tetrahedron
  Eigen::Vector4d weights = Eigen::Vector4d::Zero();  ///< its barycentric weights (sum 1; extrapolated for kNearestTetrahedron)
  int bone = -1;                                   ///< kBone: the bone's index
  Eigen::Vector3d local = Eigen::Vector3d::Zero();  ///< kBone: the vertex in the bone's rest frame [mm]
};

struct SurfaceEmbedding {
  std::vector<EmbeddedVertex> vertices;
  /// Vertices neither in a tetrahedron (within the tolerance) nor in a bone: carried by the
  /// nearest tetrahedron's weights, extrapolated.
  int outside = 0;
};

/// Embeds `vertices` [mm], given at rest, in the tissue mesh and bones of `rest` (which must
/// have tissue). A vertex within `tolerance_mm` of a tetrahedron (on a face of the mesh's
/// boundary, for example) counts as in it; bones are tried for vertices in no tetrahedron
/// (the bones' cores are holes of the mesh).
SurfaceEmbedding embed_in_tissue(const TorsoTemplate& rest, const Eigen::Matrix3Xd& vertices, double tolerance_mm = 1e-3);

/// The embedded vertices where the tissue nodes (`nodes_mm`, the mesh's order) and the bones
/// (`bone_poses_mm`: X_WB of each bone, translation in mm) put them.
Eigen::Matrix3Xd carried_vertices(const SurfaceEmbedding& e, const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm,
                                  const std::vector<Pose>& bone_poses_mm);

/// The rest poses of `rest`'s bones (their frames).
std::vector<Pose> rest_poses(const TorsoTemplate& rest);

}  // namespace torsomorph
