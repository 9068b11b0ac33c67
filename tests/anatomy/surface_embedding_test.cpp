#include "anatomy/surface_embedding.h"

#include <gtest/gtest.h>

#include "core/so3.h"
#include "tests/template_fixture.h"

namespace torsomorph {
namespace {

using Carrier = EmbeddedVertex::Carrier;

Eigen::Matrix3Xd cartilage_vertices(const TorsoTemplate& t) {
  int n = 0;
  for (const TissueRegion& r : t.tissue.regions) n += r.surface.num_vertices();
  Eigen::Matrix3Xd v(3, n);
  int k = 0;
  for (const TissueRegion& r : t.tissue.regions) {
    v.middleCols(k, r.surface.num_vertices()) = r.surface.vertices;
    k += r.surface.num_vertices();
  }
  return v;
}

int count(const SurfaceEmbedding& e, Carrier c) {
  int n = 0;
  for (const EmbeddedVertex& v : e.vertices) n += v.carrier == c;
  return n;
}

// Every vertex of the skin and of the cartilage bars lies in the tissue mesh or in a bone, and
// is carried to where it is at rest.
TEST(SurfaceEmbedding, EverySkinAndCartilageVertexIsInTheTissueOrOnABone) {
  const TorsoTemplate& t = test::coarse_template();
  for (const Eigen::Matrix3Xd& v : {t.tissue.skin.vertices, cartilage_vertices(t)}) {
    ASSERT_GT(v.cols(), 50);
    const SurfaceEmbedding e = embed_in_tissue(t, v);
    EXPECT_EQ(e.outside, 0);
    EXPECT_EQ(count(e, Carrier::kNearestTetrahedron), 0);
    for (const EmbeddedVertex& x : e.vertices) {
      if (x.carrier != Carrier::kTissue) continue;
      EXPECT_NEAR(x.weights.sum(), 1.0, 1e-12);
      EXPECT_GT(x.weights.minCoeff(), -1e-4);  // inside, up to the tolerance
    }
    EXPECT_LT((carried_vertices(e, t, t.tissue.mesh.nodes, rest_poses(t)) - v).cwiseAbs().maxCoeff(), 1e-9);
  }
  // The bars run from the ribs' ends to the sternum: the tetrahedra that hold their two cap
  // centres (a tube's last two vertices) have nodes that move with a bone.
  for (const TissueRegion& r : t.tissue.regions) {
    const SurfaceEmbedding e = embed_in_tissue(t, r.surface.vertices.rightCols(2));
    for (const EmbeddedVertex& cap : e.vertices) {
      if (cap.carrier == Carrier::kBone) continue;
      bool bound = false;
      for (int a = 0; a < 4; ++a) bound = bound || t.tissue.node_bone[static_cast<size_t>(t.tissue.mesh.tets(a, cap.tet))] >= 0;
      EXPECT_TRUE(bound) << r.name;
    }
  }
}

// The weights are the linear interpolation of the tetrahedron: an affine field of node
// displacements carries the vertices in tissue exactly; vertices in bones follow their bones.
TEST(SurfaceEmbedding, AnAffineTissueDeformationCarriesTheVerticesAffinelyAndBonesRigidly) {
  const TorsoTemplate& t = test::coarse_template();
  const Eigen::Matrix3Xd v = cartilage_vertices(t);
  const SurfaceEmbedding e = embed_in_tissue(t, v);
  Eigen::Matrix3d A;
  A << 1.05, 0.02, -0.03, 0.01, 0.97, 0.04, -0.02, 0.03, 1.02;
  const Eigen::Vector3d b(3.0, -7.0, 11.0);
  Eigen::Matrix3Xd nodes = (A * t.tissue.mesh.nodes).colwise() + b;
  std::vector<Pose> poses;
  const Pose m{exp_so3(Eigen::Vector3d(0.05, -0.1, 0.2)), Eigen::Vector3d(-4.0, 2.0, 9.0)};
  for (const TemplateBone& bone : t.bones) poses.push_back(m * bone.frame);
  const Eigen::Matrix3Xd x = carried_vertices(e, t, nodes, poses);
  for (Eigen::Index i = 0; i < v.cols(); ++i) {
    const EmbeddedVertex& ev = e.vertices[static_cast<size_t>(i)];
    const Eigen::Vector3d expected = ev.carrier == Carrier::kBone ? m.apply(v.col(i)) : Eigen::Vector3d(A * v.col(i) + b);
    EXPECT_LT((x.col(i) - expected).norm(), 1e-9) << i;
  }
}

// A point beyond the mesh is carried by its nearest tetrahedron (extrapolated) and counted.
TEST(SurfaceEmbedding, APointOutsideTheMeshIsCountedAndCarriedByTheNearestTetrahedron) {
  const TorsoTemplate& t = test::coarse_template();
  const Eigen::Vector3d top = t.tissue.mesh.nodes.rowwise().maxCoeff();
  Eigen::Matrix3Xd p(3, 2);
  p.col(0) = top + Eigen::Vector3d(20.0, 20.0, 20.0);
  p.col(1) = t.tissue.skin.vertices.col(0);
  const SurfaceEmbedding e = embed_in_tissue(t, p);
  EXPECT_EQ(e.outside, 1);
  EXPECT_EQ(e.vertices[0].carrier, Carrier::kNearestTetrahedron);
  EXPECT_LT(e.vertices[0].weights.minCoeff(), 0.0);
  // Extrapolated weights still carry a rigid motion exactly.
  const Pose m{exp_so3(Eigen::Vector3d(0.2, 0.1, -0.3)), Eigen::Vector3d(10.0, 0.0, -5.0)};
  Eigen::Matrix3Xd nodes = t.tissue.mesh.nodes;
  for (Eigen::Index i = 0; i < nodes.cols(); ++i) nodes.col(i) = m.apply(nodes.col(i));
  std::vector<Pose> poses;
  for (const TemplateBone& bone : t.bones) poses.push_back(m * bone.frame);
  const Eigen::Matrix3Xd x = carried_vertices(e, t, nodes, poses);
  EXPECT_LT((x.col(0) - m.apply(p.col(0))).norm(), 1e-8);
  EXPECT_THROW(carried_vertices(e, t, nodes.leftCols(3), poses), std::invalid_argument);
}

}  // namespace
}  // namespace torsomorph
