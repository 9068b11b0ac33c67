#include "fem/box_grid.h"

#include <map>

#include <gtest/gtest.h>

#include "fem/tet_geometry.h"

namespace torsomorph {
namespace {

TEST(BoxGrid, FillsTheBoxWithPositiveConformingTetrahedra) {
  const Eigen::Vector3d lo(-0.1, 0.0, 0.2), hi(0.2, 0.1, 0.4);
  const TetMesh m = box_grid(lo, hi, Eigen::Vector3i(3, 2, 4));
  EXPECT_EQ(m.num_nodes(), 4 * 3 * 5);
  EXPECT_EQ(m.num_tets(), 6 * 24);
  double volume = 0.0;
  std::map<std::array<int, 3>, int> faces;
  for (int t = 0; t < m.num_tets(); ++t) {
    Matrix3x4d X;
    for (int a = 0; a < 4; ++a) X.col(a) = m.nodes.col(m.tets(a, t));
    const double v = tet_signed_volume(X);
    EXPECT_GT(v, 0.0);
    volume += v;
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> f;
      int n = 0;
      for (int a = 0; a < 4; ++a)
        if (a != skip) f[static_cast<size_t>(n++)] = m.tets(a, t);
      std::sort(f.begin(), f.end());
      ++faces[f];
    }
  }
  EXPECT_NEAR(volume, (hi - lo).prod(), 1e-15);
  // Conforming: every face is shared by at most two tetrahedra; boundary faces = 2 per cube face.
  int boundary = 0;
  for (const auto& [f, count] : faces) {
    EXPECT_LE(count, 2);
    boundary += count == 1;
  }
  EXPECT_EQ(boundary, 2 * 2 * (3 * 2 + 2 * 4 + 3 * 4));
}

}  // namespace
}  // namespace torsomorph
