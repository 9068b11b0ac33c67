#include "meshing/tetrahedralize.h"

#include <gtest/gtest.h>

#include "meshing/primitives.h"
#include "meshing/surface_checks.h"

namespace torsomorph {
namespace {

// A 10 cm block with two bone-like holes and a spherical region, in metres.
VolumeMeshInput block_input() {
  VolumeMeshInput in;
  in.outer = {"skin", box_surface(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.10, 0.06, 0.06), 2)};
  in.holes.push_back({"bone_a", box_surface(Eigen::Vector3d(0.015, 0.02, 0.02), Eigen::Vector3d(0.035, 0.04, 0.04))});
  in.holes.push_back({"bone_b", ellipsoid(Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.075, 0.03, 0.03)},
                                          Eigen::Vector3d(0.012, 0.008, 0.008), 2)});
  in.regions.push_back({"cartilage", icosphere(Eigen::Vector3d(0.05, 0.03, 0.03), 0.007, 2)});
  return in;
}

double tet_volume(const TetMesh& m, int t) {
  const Eigen::Vector3d x0 = m.nodes.col(m.tets(0, t));
  return (m.nodes.col(m.tets(1, t)) - x0).dot((m.nodes.col(m.tets(2, t)) - x0).cross(m.nodes.col(m.tets(3, t)) - x0)) / 6.0;
}

TEST(Tetrahedralize, MeshesTheVolumeBetweenSkinAndBonesWithRegionsAndTaggedNodes) {
  const VolumeMeshInput in = block_input();
  TetgenOptions opt;
  opt.max_volume = 2e-7;
  const VolumeMesh vm = tetrahedralize(in, opt);
  const TetMesh& m = vm.mesh;
  ASSERT_GT(m.num_tets(), 500);
  double volume = 0.0, region_volume = 0.0;
  for (int t = 0; t < m.num_tets(); ++t) {
    const double v = tet_volume(m, t);
    EXPECT_GT(v, 0.0);
    EXPECT_LE(v, opt.max_volume * (1 + 1e-9));
    volume += v;
    if (m.region(t) == 1) region_volume += v;
    else EXPECT_EQ(m.region(t), 0);
  }
  const double expected = signed_volume(in.outer.mesh) - signed_volume(in.holes[0].mesh) - signed_volume(in.holes[1].mesh);
  EXPECT_NEAR(volume, expected, 1e-9 * expected);
  EXPECT_NEAR(region_volume, signed_volume(in.regions[0].mesh), 1e-9);
  // Tagged nodes lie on their hole's surface: inside its bounding box, and every hole got nodes.
  int tagged[2] = {0, 0};
  for (int n = 0; n < m.num_nodes(); ++n) {
    const int h = vm.node_hole(n);
    if (h < 0) continue;
    ++tagged[h];
    Eigen::AlignedBox3d box = in.holes[static_cast<size_t>(h)].mesh.bounds();
    box.extend(box.min() - Eigen::Vector3d::Constant(1e-9)).extend(box.max() + Eigen::Vector3d::Constant(1e-9));
    EXPECT_TRUE(box.contains(m.nodes.col(n)));
    EXPECT_LT(distance_to_surface(in.holes[static_cast<size_t>(h)].mesh, m.nodes.col(n)), 1e-12);
  }
  EXPECT_GE(tagged[0], in.holes[0].mesh.num_vertices());
  EXPECT_GE(tagged[1], in.holes[1].mesh.num_vertices());
  int outer = 0;
  for (bool b : vm.node_on_outer) outer += b;
  EXPECT_GE(outer, in.outer.mesh.num_vertices());
  const DihedralRange d = dihedral_angles(m);
  EXPECT_GT(d.min_deg, 3.0);
  EXPECT_LT(d.max_deg, 177.0);
}

TEST(Tetrahedralize, MaximumVolumeControlsResolution) {
  VolumeMeshInput in = block_input();
  TetgenOptions coarse, fine;
  coarse.max_volume = 1e-5;
  fine.max_volume = 1e-7;
  EXPECT_GT(tetrahedralize(in, fine).mesh.num_tets(), 2 * tetrahedralize(in, coarse).mesh.num_tets());
}

void expect_refused(const VolumeMeshInput& in, const std::string& message) {
  try {
    tetrahedralize(in);
    FAIL() << "accepted input that should fail with: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(Tetrahedralize, RefusesBadSurfacesWithTheirNames) {
  VolumeMeshInput open = block_input();
  open.holes[0].mesh.triangles.conservativeResize(3, open.holes[0].mesh.num_triangles() - 1);
  expect_refused(open, "surface 'bone_a': the surface is open");

  VolumeMeshInput overlap = block_input();
  overlap.holes[1].mesh = transformed(overlap.holes[1].mesh, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.035, 0, 0)});
  expect_refused(overlap, "surface 'bone_a' and surface 'bone_b' intersect");

  VolumeMeshInput outside = block_input();
  outside.holes[1].mesh = transformed(outside.holes[1].mesh, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.5, 0, 0)});
  expect_refused(outside, "surface 'bone_b' is not inside the outer surface 'skin'");

  VolumeMeshInput nested = block_input();
  nested.regions[0].mesh = icosphere(Eigen::Vector3d(0.025, 0.03, 0.03), 0.004, 1);
  expect_refused(nested, "surface 'cartilage' lies inside surface 'bone_a'");

  VolumeMeshInput flipped = block_input();
  flipped.holes[0].mesh.triangles.row(1).swap(flipped.holes[0].mesh.triangles.row(2));
  expect_refused(flipped, "surface 'bone_a': encloses a negative volume");

  VolumeMeshInput crossing = block_input();
  TriangleMesh& skin = crossing.outer.mesh;
  // Push one vertex of the skin through the opposite face: the surface crosses itself.
  int top = 0;
  for (int i = 0; i < skin.num_vertices(); ++i) {
    if (std::abs(skin.vertices(0, i) - 0.05) < 1e-9 && std::abs(skin.vertices(1, i) - 0.06) < 1e-9 &&
        std::abs(skin.vertices(2, i) - 0.03) < 1e-9) top = i;
  }
  skin.vertices(1, top) = -0.05;
  expect_refused(crossing, "surface 'skin': intersects itself");
}

TEST(SurfaceChecks, DetectIntersectionsBetweenAndWithinSurfaces) {
  const TriangleMesh a = icosphere(Eigen::Vector3d::Zero(), 1.0, 1);
  EXPECT_FALSE(self_intersects(a));
  EXPECT_TRUE(surfaces_intersect(a, icosphere(Eigen::Vector3d(1.5, 0, 0), 1.0, 1)));
  EXPECT_FALSE(surfaces_intersect(a, icosphere(Eigen::Vector3d(3.0, 0, 0), 1.0, 1)));
  EXPECT_FALSE(surfaces_intersect(a, icosphere(Eigen::Vector3d::Zero(), 0.5, 1))) << "nested is not crossing";
}

}  // namespace
}  // namespace torsomorph
