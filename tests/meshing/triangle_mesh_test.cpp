#include "meshing/triangle_mesh.h"

#include <gtest/gtest.h>

namespace torsomorph {
namespace {

TriangleMesh cube(double s) {
  TriangleMesh m;
  m.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) m.vertices.col(i) = s * Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  // Outward counter-clockwise faces.
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  m.triangles.resize(3, 12);
  for (int t = 0; t < 12; ++t) m.triangles.col(t) = Eigen::Vector3i(f[t][0], f[t][1], f[t][2]);
  return m;
}

TEST(TriangleMesh, ClosedCubeHasItsVolumeAndArea) {
  const TriangleMesh m = cube(2.0);
  EXPECT_TRUE(check_closed_manifold(m).ok()) << check_closed_manifold(m).problem;
  EXPECT_NEAR(signed_volume(m), 8.0, 1e-12);
  EXPECT_NEAR(surface_area(m), 24.0, 1e-12);
}

TEST(TriangleMesh, DetectsOpenFlippedAndBadMeshes) {
  TriangleMesh open = cube(1.0);
  open.triangles.conservativeResize(3, 11);
  MeshCheck c = check_closed_manifold(open);
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.boundary_edges, 3);
  EXPECT_NE(c.problem.find("open"), std::string::npos);

  TriangleMesh flipped = cube(1.0);
  std::swap(flipped.triangles(1, 0), flipped.triangles(2, 0));
  c = check_closed_manifold(flipped);
  EXPECT_EQ(c.misoriented_edges, 3);
  EXPECT_FALSE(c.ok());

  TriangleMesh bad = cube(1.0);
  bad.triangles(0, 3) = 99;
  EXPECT_NE(check_closed_manifold(bad).problem.find("names vertex 99"), std::string::npos);
  EXPECT_FALSE(check_closed_manifold(TriangleMesh{}).ok());
}

}  // namespace
}  // namespace torsomorph
