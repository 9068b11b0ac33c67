#include "core/svg.h"

#include <gtest/gtest.h>

namespace torsomorph {
namespace {

TEST(SvgCanvas, FlipsYAndFitsTheViewBoxAroundTheShapes) {
  SvgCanvas svg;
  svg.polyline({Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 20)}, "#000", 1.0);
  svg.text(Eigen::Vector2d(5, 5), "a<b", 3.0);
  const std::string s = svg.str(5.0, 1.0);
  EXPECT_NE(s.find("points=\"0,-0 10,-20 \""), std::string::npos) << s;
  EXPECT_NE(s.find("viewBox=\"-5 -25 20 30\""), std::string::npos) << s;
  EXPECT_NE(s.find("a&lt;b"), std::string::npos);
}

}  // namespace
}  // namespace torsomorph
