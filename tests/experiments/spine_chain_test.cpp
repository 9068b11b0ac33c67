#include "experiments/spine_chain.h"

#include <cmath>

#include <gtest/gtest.h>

namespace torsomorph {
namespace {

TEST(SpineChain, SeventeenVertebraeOnAHealthyProfileAtRest) {
  const SpineChain c = make_spine_chain(0.40, 40.0, 45.0);
  ASSERT_EQ(c.rest.num_bodies(), 17);
  EXPECT_EQ(c.joints.size(), 16);
  EXPECT_EQ(c.names.front(), "T1");
  EXPECT_EQ(c.names.back(), "L5");
  // Arc length T1..L5 as requested, symmetric (x = 0), superior first.
  double arc = 0.0;
  for (int i = 0; i + 1 < 17; ++i) {
    arc += (c.rest.body(i + 1).t - c.rest.body(i).t).norm();
    EXPECT_GT(c.rest.body(i).t.y(), c.rest.body(i + 1).t.y());
    EXPECT_EQ(c.rest.body(i).t.x(), 0.0);
  }
  EXPECT_NEAR(arc, 0.40, 0.002);
  // Kyphosis between T1 and T12 tilts, lordosis between T12 and L5 (in the sagittal plane).
  auto tilt = [&](int i) {
    const Eigen::Vector3d y = c.rest.body(i).R.col(1);
    return std::atan2(-y.z(), y.y()) * 180.0 / 3.14159265358979;
  };
  EXPECT_NEAR(tilt(11) - tilt(0), 40.0, 1e-9);
  EXPECT_NEAR(tilt(11) - tilt(16), 45.0, 1e-9);
  EXPECT_LT(c.joints.value(c.rest), 1e-20);
  // Thoracic joints above L1, lumbar from T12-L1 on.
  EXPECT_EQ(c.joints.stiffness(10).rotation, JointStiffness::thoracic().rotation);
  EXPECT_EQ(c.joints.stiffness(11).rotation, JointStiffness::lumbar().rotation);
  EXPECT_THROW(c.index("C7"), std::invalid_argument);
}

}  // namespace
}  // namespace torsomorph
