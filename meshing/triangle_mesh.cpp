#include "meshing/triangle_mesh.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>

namespace torsomorph {

double signed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (int t = 0; t < m.num_triangles(); ++t) {
    const Eigen::Vector3d a = m.vertices.col(m.triangles(0, t));
    const Eigen::Vector3d b = m.vertices.col(m.triangles(1, t));
    const Eigen::Vector3d c = m.vertices.col(m.triangles(2, t));
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

double surface_area(const TriangleMesh& m) {
  double area = 0.0;
  for (int t = 0; t < m.num_triangles(); ++t) {
    const Eigen::Vector3d a = m.vertices.col(m.triangles(0, t));
    const Eigen::Vector3d b = m.vertices.col(m.triangles(1, t));
    const Eigen::Vector3d c = m.vertices.col(m.triangles(2, t));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

MeshCheck check_closed_manifold(const TriangleMesh& m) {
  MeshCheck check;
  if (m.num_triangles() == 0) {
    check.problem = "the mesh has no triangles";
    return check;
  }
  // For every undirected edge: how often it is traversed in each direction.
  std::map<std::pair<int, int>, std::pair<int, int>> edges;
  for (int t = 0; t < m.num_triangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int i = m.triangles(k, t);
      if (i < 0 || i >= m.num_vertices()) {
        check.problem = "triangle " + std::to_string(t) + " names vertex " + std::to_string(i) + " of " +
                        std::to_string(m.num_vertices());
        return check;
      }
    }
    const int a = m.triangles(0, t), b = m.triangles(1, t), c = m.triangles(2, t);
    const Eigen::Vector3d n = (m.vertices.col(b) - m.vertices.col(a)).cross(m.vertices.col(c) - m.vertices.col(a));
    if (a == b || b == c || a == c || n.norm() == 0.0) ++check.degenerate_triangles;
    const int v[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const int i = v[k], j = v[(k + 1) % 3];
      auto& e = edges[{std::min(i, j), std::max(i, j)}];
      (i < j ? e.first : e.second) += 1;
    }
  }
  for (const auto& [edge, count] : edges) {
    const int total = count.first + count.second;
    if (total == 1) ++check.boundary_edges;
    else if (total > 2) ++check.non_manifold_edges;
    else if (count.first != 1) ++check.misoriented_edges;
  }
  if (check.boundary_edges) check.problem = "the surface is open: " + std::to_string(check.boundary_edges) + " boundary edges";
  else if (check.non_manifold_edges) check.problem = std::to_string(check.non_manifold_edges) + " non-manifold edges";
  else if (check.misoriented_edges) check.problem = std::to_string(check.misoriented_edges) + " inconsistently oriented edges";
  else if (check.degenerate_triangles) check.problem = std::to_string(check.degenerate_triangles) + " degenerate triangles";
  return check;
}

}  // namespace torsomorph
