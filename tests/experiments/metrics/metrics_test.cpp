#include "experiments/metrics/metrics.h"

#include <gtest/gtest.h>

#include "experiments/fit/fit.h"
#include "meshing/primitives.h"
#include "tests/template_fixture.h"

namespace torsomorph {
namespace {

std::map<std::string, const TriangleMesh*> surfaces(const TorsoTemplate& t) {
  std::map<std::string, const TriangleMesh*> s;
  for (const TemplateBone& b : t.bones) s[b.name] = &b.surface;
  return s;
}

TEST(Metrics, TheSymmetricTemplateHasNoCurveNoHumpAndItsSagittalProfile) {
  const TorsoTemplate& t = test::coarse_template();
  const nlohmann::json m = compute_metrics(t.landmarks, surfaces(t));
  EXPECT_TRUE(m["curves"].empty());
  EXPECT_FALSE(m.contains("MT_Cobb_deg"));
  EXPECT_FALSE(m.contains("AVBR")) << "no main thoracic curve, no apex";
  for (int i = 1; i <= 12; ++i) {
    EXPECT_NEAR(m["RH_" + std::to_string(i) + "_mm"].get<double>(), 0.0, 1e-9);
    EXPECT_NEAR(m["RVA_L" + std::to_string(i) + "_deg"].get<double>(), m["RVA_R" + std::to_string(i) + "_deg"].get<double>(), 1e-9);
  }
  EXPECT_NEAR(m["RSD_7_12_mm"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(m["PLR_deg"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(m["STNT_x_mm"].get<double>(), 0.0, 1e-9);
  EXPECT_GT(m["STNT_y_mm"].get<double>(), 50.0);
  EXPECT_GT(m["TK_deg"].get<double>(), 30.0);
  EXPECT_GT(m["LL_deg"].get<double>(), 25.0);
}

TEST(Metrics, RibMetricsFollowMovedRibs) {
  const TorsoTemplate& t = test::coarse_template();
  TorsoTemplate moved = t;
  // Push the left rib 8 back by 7 mm and lift the right rib 12 by 4 mm.
  auto shift = [&](const std::string& name, const Eigen::Vector3d& d) {
    TriangleMesh& m = moved.bones[static_cast<size_t>(moved.bone_index(name))].surface;
    m.vertices.colwise() += d;
  };
  shift("rib_L8", Eigen::Vector3d(0, 0, -7));
  shift("rib_R12", Eigen::Vector3d(0, 4, 0));
  const nlohmann::json m = compute_metrics(t.landmarks, surfaces(moved));
  EXPECT_NEAR(m["RH_8_mm"].get<double>(), 7.0, 1e-9);
  // Right spread shrinks by 4 mm: |spread_L - spread_R| = 4 (if rib 12's lateral-most
  // point stays the same vertex).
  EXPECT_NEAR(m["RSD_7_12_mm"].get<double>(), 4.0, 1e-9);
}

}  // namespace
}  // namespace torsomorph
