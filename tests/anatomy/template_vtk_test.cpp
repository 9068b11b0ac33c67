#include "anatomy/template_vtk.h"

#include <set>

#include <gtest/gtest.h>

#include "anatomy/surface_embedding.h"
#include "core/so3.h"
#include "meshing/triangle_mesh.h"
#include "tests/scratch.h"
#include "tests/template_fixture.h"

namespace torsomorph {
namespace {

// A rigid motion of the whole template [mm].
Pose motion() { return {exp_so3(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d(5.0, -12.0, 40.0)}; }

std::vector<Pose> moved_poses(const TorsoTemplate& t, const Pose& m) {
  std::vector<Pose> poses;
  for (const TemplateBone& b : t.bones) poses.push_back(m * b.frame);
  return poses;
}

Eigen::Matrix3Xd moved_nodes(const TorsoTemplate& t, const Pose& m) {
  Eigen::Matrix3Xd x = t.tissue.mesh.nodes;
  for (Eigen::Index i = 0; i < x.cols(); ++i) x.col(i) = m.apply(x.col(i));
  return x;
}

TEST(TemplateVtk, TheSkinIsTheTemplatesClosedOutwardSkinAndMovesWithTheTissue) {
  const TorsoTemplate& t = test::coarse_template();
  const PolyData rest = tissue_surface(t, t.tissue.mesh.nodes, rest_poses(t), TissueSurface::skin, kTemplateFrame);
  const TriangleMesh skin{rest.points, rest.triangles};
  ASSERT_GT(skin.num_triangles(), 100);
  EXPECT_EQ(skin.triangles, t.tissue.skin.triangles);
  EXPECT_LT((skin.vertices - t.tissue.skin.vertices).cwiseAbs().maxCoeff(), 1e-9) << "carried to itself at rest";
  EXPECT_TRUE(check_closed_manifold(skin).ok()) << check_closed_manifold(skin).problem;
  // Outward, and enclosing what the template's own skin encloses.
  EXPECT_NEAR(signed_volume(skin) / signed_volume(t.tissue.skin), 1.0, 0.05);
  const Pose m = motion();
  const PolyData moved = tissue_surface(t, moved_nodes(t, m), moved_poses(t, m), TissueSurface::skin, kTemplateFrame);
  ASSERT_EQ(moved.triangles, rest.triangles);
  const DataField* disp = moved.point_field("displacement_mm");
  const DataField* at_rest = moved.point_field("rest_position_mm");
  ASSERT_NE(disp, nullptr);
  ASSERT_NE(at_rest, nullptr);
  EXPECT_LT((at_rest->values - rest.points).norm(), 1e-9);
  for (Eigen::Index i = 0; i < moved.points.cols(); ++i) {
    EXPECT_LT((moved.points.col(i) - m.apply(rest.points.col(i))).norm(), 1e-9);
  }
  EXPECT_LT((disp->values - (moved.points - rest.points)).norm(), 1e-9);
  EXPECT_GT(disp->values.norm(), 1.0);
}

TEST(TemplateVtk, TheCartilageSurfaceIsTheTemplatesBarsEachFaceNamedByItsRegion) {
  const TorsoTemplate& t = test::coarse_template();
  const PolyData c = tissue_surface(t, t.tissue.mesh.nodes, rest_poses(t), TissueSurface::cartilage, kTemplateFrame);
  ASSERT_GT(c.triangles.cols(), 50);
  const TriangleMesh m{c.points, c.triangles};
  EXPECT_GT(signed_volume(m), 0.0) << "outward";
  const StringField* name = c.cell_string("cartilage_name");
  const DataField* id = c.cell_field("cartilage_id");
  const StringField* names = c.field_data.string("cartilage_names");
  ASSERT_NE(name, nullptr);
  ASSERT_NE(id, nullptr);
  ASSERT_NE(names, nullptr);
  ASSERT_EQ(names->count(), static_cast<int>(t.tissue.regions.size()));
  std::set<std::string> seen;
  for (Eigen::Index f = 0; f < c.triangles.cols(); ++f) {
    const int r = static_cast<int>(id->values(0, f));
    ASSERT_GE(r, 0);
    EXPECT_EQ(name->values[static_cast<size_t>(f)], names->values[static_cast<size_t>(r)]);
    seen.insert(name->values[static_cast<size_t>(f)]);
    // The face's corners are vertices of the region it is named after (at rest, where they are).
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d corner = c.points.col(c.triangles(k, f));
      const double d = (t.tissue.regions[static_cast<size_t>(r)].surface.vertices.colwise() - corner).colwise().norm().minCoeff();
      EXPECT_LT(d, 1e-9) << name->values[static_cast<size_t>(f)];
    }
  }
  EXPECT_EQ(seen.size(), t.tissue.regions.size()) << "every cartilage has faces";
}

TEST(TemplateVtk, EveryArrayHasAUnitAndAMeaningAndEveryIdItsName) {
  const TorsoTemplate& t = test::coarse_template();
  std::vector<Pose> poses;
  for (const TemplateBone& b : t.bones) poses.push_back(motion() * b.frame);
  const PolyData bones = bones_polydata(t, poses, "test frame");
  const TetGrid tissue = tissue_grid(t, moved_nodes(t, motion()), "test frame");
  const PolyData skin = tissue_surface(t, t.tissue.mesh.nodes, rest_poses(t), TissueSurface::skin, "test frame");
  const PolyData cartilage = tissue_surface(t, t.tissue.mesh.nodes, rest_poses(t), TissueSurface::cartilage, "test frame");
  const PolyData landmarks = landmarks_polydata(template_landmarks(t, "template"), "test frame");
  for (const PolyData* d : {&bones, &skin, &cartilage, &landmarks}) {
    EXPECT_TRUE(undescribed_arrays(*d).empty()) << undescribed_arrays(*d).front();
    ASSERT_NE(d->field_data.string("frame"), nullptr);
    EXPECT_EQ(d->field_data.string("frame")->values.at(0), "test frame");
    const StringField* names = d->field_data.string("array_name");
    EXPECT_EQ(names->count(), d->field_data.string("array_unit")->count());
    EXPECT_EQ(names->count(), d->field_data.string("array_meaning")->count());
  }
  EXPECT_TRUE(undescribed_arrays(tissue).empty()) << undescribed_arrays(tissue).front();
  // Names beside ids.
  const StringField* bone_names = bones.field_data.string("bone_names");
  ASSERT_EQ(bone_names->count(), static_cast<int>(t.bones.size()));
  const DataField* bone_id = bones.cell_field("bone_id");
  const StringField* bone_name = bones.cell_string("bone_name");
  for (Eigen::Index c = 0; c < bones.triangles.cols(); c += 97) {
    EXPECT_EQ(bone_name->values[static_cast<size_t>(c)], bone_names->values[static_cast<size_t>(bone_id->values(0, c))]);
  }
  const DataField* node_bone = tissue.point_field("embedded_bone_id");
  const StringField* node_name = tissue.point_string("embedded_bone_name");
  int free = 0;
  for (Eigen::Index n = 0; n < tissue.points.cols(); ++n) {
    const int b = static_cast<int>(node_bone->values(0, n));
    free += b < 0;
    EXPECT_EQ(node_name->values[static_cast<size_t>(n)], b < 0 ? "free" : t.bones[static_cast<size_t>(b)].name);
  }
  EXPECT_GT(free, 0);
  EXPECT_EQ(tissue.field_data.string("region_names")->values.at(1), "costal_cartilage");
  // The bones moved rigidly: the displacement is the motion of the rest positions.
  const DataField* rest = bones.point_field("rest_position_mm");
  for (Eigen::Index i = 0; i < bones.points.cols(); i += 101) {
    EXPECT_LT((bones.points.col(i) - motion().apply(rest->values.col(i))).norm(), 1e-9);
  }
  // Landmark roles: indices into role_names.
  EXPECT_EQ(landmarks.field_data.string("role_names")->values, std::vector<std::string>{"template"});
  EXPECT_EQ(landmarks.point_string("landmark_name")->count(), static_cast<int>(t.landmarks.size()));
}

TEST(TemplateVtk, AnUndescribedArrayIsFound) {
  PolyData d;
  d.points = Eigen::Matrix3Xd::Zero(3, 1);
  describe_frame(d.field_data, "f");
  d.point_data.push_back(DataField::scalar("pressure_Pa", Eigen::VectorXd::Zero(1)));
  EXPECT_EQ(undescribed_arrays(d), std::vector<std::string>{"pressure_Pa"});
  describe_array(d.field_data, "pressure_Pa", "Pa", "a pressure");
  EXPECT_TRUE(undescribed_arrays(d).empty());
}

}  // namespace
}  // namespace torsomorph
