#include "experiments/fit/torso_model.h"

#include <gtest/gtest.h>

#include "tests/template_fixture.h"

#include "coupling/newton_solver.h"
#include "anatomy/template_generator.h"

namespace torsomorph {
namespace {

TEST(TorsoModel, TemplateAtRestHasZeroEnergyAndGradient) {
  for (bool tissue : {true, false}) {
    SCOPED_TRACE(tissue);
    const TorsoModel model(test::coarse_template(), {.soft_tissue = tissue});
    EXPECT_EQ(model.tissue() != nullptr, tissue);
    // Without tissue the 20 cartilage joints join the 41 others.
    EXPECT_EQ(model.joints().size(), tissue ? 41 : 61);
    const EnergyList e = model.energies();
    const double energy = total_value(e, model.rest());
    EXPECT_LT(std::abs(energy), 1e-9);
    EXPECT_LT(total_gradient(e, model.rest()).norm(), 1e-6);
  }
}

TEST(TorsoModel, PullingTheApexBendsTheSpineAndTheSolveConverges) {
  for (bool tissue : {true, false}) {
    SCOPED_TRACE(tissue);
    TorsoModel model(test::coarse_template(), {.soft_tissue = tissue});
    const int t8 = model.bone("T8");
    Pose target = model.rest().body(t8);
    target.t.x() -= 0.015;  // 15 mm to the patient's right
    model.targets().add("T8", Frame{t8, Pose{}}, target,
                        TargetWeights{Eigen::Vector3d::Constant(1e5), Eigen::Vector3d::Constant(100.0)});
    model.targets().add("L5", Frame{model.bone("L5"), Pose{}}, model.rest().body(model.bone("L5")),
                        TargetWeights{Eigen::Vector3d::Constant(1e5), Eigen::Vector3d::Constant(1e3)});
    model.targets().add("T1", Frame{model.bone("T1"), Pose{}}, model.rest().body(model.bone("T1")),
                        TargetWeights{Eigen::Vector3d::Constant(1e5), Eigen::Vector3d::Constant(100.0)});
    Configuration q = model.rest();
    const NewtonReport r = newton_solve(model.energies(), q);
    ASSERT_TRUE(r.converged) << r.status;
    for (size_t k = 1; k < r.history.size(); ++k) EXPECT_LE(r.history[k].energy, r.history[k - 1].energy * (1 + 1e-12));
    const double moved = q.body(t8).t.x() - model.rest().body(t8).t.x();
    EXPECT_LT(moved, -0.005);
    EXPECT_GT(moved, -0.015);
    // The ribs of T8 follow their vertebra.
    EXPECT_LT(q.body(model.bone("rib_L8")).t.x() - model.rest().body(model.bone("rib_L8")).t.x(), -0.002);
  }
}

}  // namespace
}  // namespace torsomorph
