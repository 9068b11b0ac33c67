#include "experiments/fit/template_scaling.h"

#include <gtest/gtest.h>

#include "tests/template_fixture.h"

#include "coupling/assembler.h"
#include "experiments/fit/torso_model.h"
#include "anatomy/template_generator.h"

namespace torsomorph {
namespace {

TEST(TemplateScaling, ScalesLengthsWidthsAndKeepsARestState) {
  const TorsoTemplate& a = test::coarse_template();
  const Eigen::Vector3d s(0.9, 1.1, 1.1), offset(10.0, -20.0, 5.0);
  const TorsoTemplate b = scaled_template(a, s, offset);
  const Eigen::Vector3d d0 = a.landmark("T1.center")->position - a.landmark("L5.center")->position;
  const Eigen::Vector3d d1 = b.landmark("T1.center")->position - b.landmark("L5.center")->position;
  EXPECT_LT((d1 - s.cwiseProduct(d0)).norm(), 1e-9);
  EXPECT_NEAR(template_rib_cage_width(b, 6), 0.9 * template_rib_cage_width(a, 6), 1e-9);
  EXPECT_LT((b.landmark("L5.center")->position - (s.cwiseProduct(a.landmark("L5.center")->position) + offset)).norm(), 1e-9);
  // Frames stay rotations, the superior axis follows the transformed endplate normal.
  for (const TemplateBone& bone : b.bones) {
    EXPECT_LT((bone.frame.R.transpose() * bone.frame.R - Eigen::Matrix3d::Identity()).norm(), 1e-12) << bone.name;
    EXPECT_NEAR(bone.frame.R.determinant(), 1.0, 1e-12);
  }
  const Landmark* n = b.landmark("T7.upper_endplate");
  const TemplateBone& t7 = b.bones[static_cast<size_t>(b.bone_index("T7"))];
  EXPECT_GT(n->normal.dot(t7.frame.R.col(1)), 1.0 - 1e-9);
  // Still a rest state: zero energy and force, tissue positive.
  const TorsoModel model(b);
  const EnergyList e = model.energies();
  EXPECT_LT(std::abs(total_value(e, model.rest())), 1e-9);
  EXPECT_LT(total_gradient(e, model.rest()).norm(), 1e-6);
  EXPECT_THROW(scaled_template(a, Eigen::Vector3d(1, -1, 1), offset), std::invalid_argument);
}

}  // namespace
}  // namespace torsomorph
