#pragma once
/// @file
/// Indexed triangle surfaces and the checks every bone and envelope mesh must pass.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace torsomorph {

/// A triangle surface: vertices (3 x n, model units) and triangles (3 x m vertex indices,
/// counter-clockwise seen from outside for a closed surface).
struct TriangleMesh {
  Eigen::Matrix3Xd vertices;
  Eigen::Matrix3Xi triangles;

  int num_vertices() const { return static_cast<int>(vertices.cols()); }
  int num_triangles() const { return static_cast<int>(triangles.cols()); }
};

/// Enclosed volume by the divergence theorem; positive for outward-oriented closed meshes.
double signed_volume(const TriangleMesh& mesh);
/// Total area.
double surface_area(const TriangleMesh& mesh);

/// Result of `check_closed_manifold`: empty `problem` when the mesh is a closed,
/// consistently oriented 2-manifold (every edge shared by exactly two triangles that
/// traverse it in opposite directions) without degenerate triangles or bad indices.
struct MeshCheck {
  std::string problem;
  int boundary_edges = 0;
  int non_manifold_edges = 0;
  int misoriented_edges = 0;
  int degenerate_triangles = 0;
  bool ok() const { return problem.empty(); }
};
MeshCheck check_closed_manifold(const TriangleMesh& mesh);

}  // namespace torsomorph
