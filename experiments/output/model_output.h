#pragma once
/// @file
/// What a solved model looks like in ParaView: bones as one VTP with their names and
/// displacements, tissue as a VTU with deformation fields. Written in millimetres.

#include <string>
#include <vector>

#include "coupling/embedded_tissue.h"
#include "meshing/vtk_io.h"

namespace torsomorph {

/// Millimetres per metre: model files are in mm, the mechanics in SI.
inline constexpr double kMillimetresPerMetre = 1e3;

/// Bone surfaces (given at rest, metres, in the world frame of the rest poses) moved to
/// configuration q. Cell data: bone_id; point data: bone_id, displacement [mm].
PolyData bones_polydata(const std::vector<TriangleMesh>& rest_surfaces, const std::vector<Pose>& rest_poses,
                        const Configuration& q);

/// The tissue in configuration q. Point data: displacement [mm], bone (the bone a node is
/// embedded in, -1 free); cell data: region, strain_energy_density [J/m^3], J (det F).
TetGrid tissue_grid(const EmbeddedTissue& tissue, const Configuration& q);

}  // namespace torsomorph
