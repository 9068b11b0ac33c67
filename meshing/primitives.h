#pragma once
/// @file
/// Closed triangle surfaces of simple solids, outward oriented.

#include <Eigen/Core>

#include "core/types.h"
#include "meshing/triangle_mesh.h"

namespace torsomorph {

/// The box [lo, hi], each face split into n x n squares of two triangles.
TriangleMesh box_surface(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n = 1);
/// A sphere of radius r about c: an icosahedron subdivided `levels` times (20 * 4^levels triangles).
TriangleMesh icosphere(const Eigen::Vector3d& c, double r, int levels = 2);
/// An ellipsoid with semi-axes (a, b, c) along the axes of X, centred at X.t.
TriangleMesh ellipsoid(const Pose& X, const Eigen::Vector3d& semi_axes, int levels = 2);
/// The surface moved by X (vertices mapped by X.apply).
TriangleMesh transformed(const TriangleMesh& m, const Pose& X);

}  // namespace torsomorph
