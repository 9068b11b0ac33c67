#pragma once
/// @file
/// Validity checks of input surfaces with exact geometric predicates (CGAL, behind this
/// interface).

#include "meshing/tetrahedralize.h"

namespace torsomorph {

/// True when two triangles of the surface intersect other than at shared edges/vertices.
bool self_intersects(const TriangleMesh& mesh);
/// True when the two surfaces cross or touch (their enclosed volumes are not tested).
bool surfaces_intersect(const TriangleMesh& a, const TriangleMesh& b);

/// Throws std::invalid_argument naming the surface(s) at fault unless every surface is a
/// closed, outward-oriented manifold without self-intersections, no two surfaces intersect,
/// every hole and region lies inside the outer surface, and no hole or region lies inside
/// another one.
void check_volume_input(const VolumeMeshInput& input);

}  // namespace torsomorph
