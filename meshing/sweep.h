#pragma once
/// @file
/// Closed tubes swept along centrelines (ribs, costal cartilage).

#include <vector>

#include <Eigen/Core>

#include "meshing/triangle_mesh.h"

namespace torsomorph {

/// A closed, outward-oriented tube along `centre` (at least 2 points) with an elliptical
/// cross-section at each point: semi-axis `a[i]` along `up[i]` (made orthogonal to the
/// tangent) and `b[i]` along the third axis; `sides` vertices around; flat end caps.
/// The caller keeps the curvature radius above the cross-section so that it does not fold.
TriangleMesh sweep_tube(const std::vector<Eigen::Vector3d>& centre, const std::vector<Eigen::Vector3d>& up,
                        const std::vector<double>& a, const std::vector<double>& b, int sides);

}  // namespace torsomorph
