#pragma once
/// @file
/// Structured tetrahedral grids of boxes (tests, benchmarks, phantoms).

#include <Eigen/Core>

#include "core/tet_mesh.h"

namespace torsomorph {

/// The box [lo, hi] split into cells.x * cells.y * cells.z cubes of six tetrahedra each
/// (Freudenthal-Kuhn subdivision: conforming, positively oriented). Region 0 everywhere.
/// Node (i, j, k) has index i + (cells.x + 1) * (j + (cells.y + 1) * k).
TetMesh box_grid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3i& cells);

}  // namespace torsomorph
