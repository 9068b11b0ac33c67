#include "experiments/output/model_output.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>
#include <unistd.h>

#include "anatomy/surface_embedding.h"
#include "experiments/case/case_file.h"
#include "experiments/fit/fit.h"
#include "meshing/vtk_io.h"
#include "tests/command.h"
#include "tests/template_fixture.h"

namespace torsomorph {
namespace {

namespace fs = std::filesystem;

const FitResult& bones_only_fit() {
  static const FitResult r = [] {
    FitSettings s;
    s.soft_tissue = false;
    return fit(read_case(test::example("rt_ll")), test::coarse_template(), FitParams{}, s);
  }();
  return r;
}

// targets.vtp: one line per spring from the fitted frame to its target, in bone order, each
// with the residual the fit reports for that spring.
TEST(ModelOutput, TargetsAreOneLineFromTheFittedFrameToItsTargetPerSpringInBoneOrder) {
  const FitResult& r = bones_only_fit();
  ASSERT_TRUE(r.converged());
  const PolyData d = targets_polydata(*r.model, r.target_springs, r.solution, kCaseFrame);
  const int n = r.target_springs.size();
  ASSERT_GT(n, 10);
  ASSERT_EQ(d.points.cols(), 2 * n);
  ASSERT_EQ(d.lines.cols(), n);
  const StringField* names = d.cell_string("target_name");
  const StringField* bones = d.cell_string("bone_name");
  const DataField* terr = d.cell_field("translation_error_mm");
  const DataField* role = d.point_field("role_id");
  ASSERT_TRUE(names && bones && terr && role);
  std::map<std::string, double> residual;
  for (const TargetResidual& t : r.residuals) residual[t.name] = t.translation_error_mm;
  int last_bone = -1;
  for (int k = 0; k < n; ++k) {
    EXPECT_EQ(d.lines(0, k), 2 * k);
    EXPECT_EQ(d.lines(1, k), 2 * k + 1);
    EXPECT_EQ(role->values(0, 2 * k), 0.0);
    EXPECT_EQ(role->values(0, 2 * k + 1), 1.0);
    const std::string& name = names->values[static_cast<size_t>(k)];
    const int bone = r.model->bone(bones->values[static_cast<size_t>(k)]);
    EXPECT_GE(bone, last_bone) << name;
    last_bone = bone;
    // The line's length is the translation error the fit reports.
    ASSERT_TRUE(residual.count(name)) << name;
    EXPECT_NEAR(terr->values(0, k), residual.at(name), 1e-9) << name;
    EXPECT_NEAR((d.points.col(2 * k) - d.points.col(2 * k + 1)).norm(), residual.at(name), 1e-9) << name;
  }
  EXPECT_GT(terr->values.maxCoeff(), 0.01);  // the fit does not reach every target exactly
}

// joints.vtp: a vertex per joint with its energy, zero at rest and positive where the fit
// bent the spine.
TEST(ModelOutput, JointsCarryTheirEnergyZeroAtRestAndPositiveWhenBent) {
  const FitResult& r = bones_only_fit();
  const PolyData rest = joints_polydata(*r.model, r.model->rest(), kCaseFrame);
  const PolyData bent = joints_polydata(*r.model, r.solution, kCaseFrame);
  ASSERT_EQ(rest.points.cols(), r.model->joints().size());
  EXPECT_TRUE(rest.vertex_cells);
  const DataField* e0 = rest.point_field("energy_J");
  const DataField* e1 = bent.point_field("energy_J");
  ASSERT_TRUE(e0 && e1);
  EXPECT_LT(e0->values.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(e1->values.maxCoeff(), 1e-6);
  const StringField* kinds = bent.point_string("joint_kind");
  ASSERT_TRUE(kinds);
  // Without tissue the cartilage is joints too.
  EXPECT_NE(std::find(kinds->values.begin(), kinds->values.end(), "costal_cartilage"), kinds->values.end());
}

// The skin where a configuration moves the tissue: at rest, the template's own skin;
// moved 10 mm to the left with the whole torso, 10 mm to the left.
TEST(ModelOutput, TheDeformedSkinIsWhereTheConfigurationPutsTheTissue) {
  const TorsoModel model(test::coarse_template());
  const TorsoTemplate& t = model.template_data();
  const TissueSurfaces s = deformed_tissue_surfaces(model, model.rest(), kCaseFrame);
  const PolyData skin = tissue_surfaces(t, t.tissue.mesh.nodes, rest_poses(t), kCaseFrame).first;
  ASSERT_GT(skin.points.cols(), 50);
  EXPECT_LT((skin.points - t.tissue.skin.vertices).cwiseAbs().maxCoeff(), 1e-9);
  ASSERT_EQ(s.skin.points.cols(), skin.points.cols());
  EXPECT_LT((s.skin.points - skin.points).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(s.cartilage.triangles.cols(), 0);
  Configuration q = model.rest();
  const Eigen::Vector3d left(0.010, 0.0, 0.0);
  for (int b = 0; b < q.num_bodies(); ++b) q.body(b).t += left;
  for (int n = 0; n < q.num_nodes(); ++n) q.node(n) += left;
  const TissueSurfaces moved = deformed_tissue_surfaces(model, q, kCaseFrame);
  EXPECT_LT(((moved.skin.points - skin.points).colwise() - 1e3 * left).cwiseAbs().maxCoeff(), 1e-9);
  const TorsoModel bones(test::coarse_template(), TorsoModelOptions{.soft_tissue = false, .joint_stiffness_scale = 1.0, .segment_scales = {}});
  EXPECT_EQ(deformed_tissue_surfaces(bones, bones.rest(), kCaseFrame).skin.points.cols(), 0);
}

// The files of model.pvd: each one listed is written and reads back; targets.vtp only with
// springs, the tissue's files only with tissue.
TEST(ModelOutput, WritesEveryFileItListsAndTargetsOnlyWithSprings) {
  const fs::path dir = fs::temp_directory_path() / ("torsomorph_model_output_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const FitResult& r = bones_only_fit();
  auto in = [&](const std::string& sub) {
    fs::create_directories(dir / sub);
    return [&, sub](const std::string& f) { return dir / sub / f; };
  };
  const ModelFiles with = write_model_files(*r.model, r.target_springs, r.solution, {}, kCaseFrame, in("with"), TissueSurfaces{});
  const ModelFiles without = write_model_files(*r.model, TargetSprings{}, r.solution, {}, kCaseFrame, in("without"), TissueSurfaces{});
  auto names = [](const ModelFiles& m) {
    std::vector<std::string> n;
    for (const PvdEntry& e : m.pvd) n.push_back(e.file);
    return n;
  };
  EXPECT_EQ(names(with), (std::vector<std::string>{"bones.vtp", "targets.vtp", "joints.vtp", "landmarks.vtp"}));
  EXPECT_EQ(names(without), (std::vector<std::string>{"bones.vtp", "joints.vtp", "landmarks.vtp"}));
  for (const std::string& f : names(with)) {
    ASSERT_TRUE(fs::exists(dir / "with" / f)) << f;
    EXPECT_GT(read_vtp(dir / "with" / f).points.cols(), 0) << f;
  }
  EXPECT_FALSE(fs::exists(dir / "without" / "targets.vtp"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace torsomorph
