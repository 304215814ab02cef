#include "core/engine/place_goal.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::engine {
namespace {

rf::TagEstimate fixAt(const geometry::Vec3& p, double sigma_m) {
  rf::TagEstimate e;
  e.p_W = p;
  e.Sigma_p = geometry::Mat3::Identity() * sigma_m * sigma_m;
  return e;
}

TEST(PlaceGoalTest, ATagDroppedIntoABinIsFoundWithinItsReachBelowItsDropPoint) {
  // The drop point 12 cm over a 15 cm bin at (0.4, -0.4); its reach 20 cm.
  const PlaceGoal bin = binGoal("place_bin", {0.4, -0.4, 0.27}, 0.2);
  EXPECT_EQ(bin.name, "bin place_bin");
  EXPECT_TRUE(atGoal(fixAt({0.45, -0.35, 0.04}, 0.003), bin, 3.0));   // on its floor
  EXPECT_TRUE(atGoal(fixAt({0.40, -0.21, 0.10}, 0.003), bin, 3.0));   // 19 cm across
  EXPECT_FALSE(atGoal(fixAt({0.62, -0.45, 0.11}, 0.003), bin, 3.0));  // fallen out, 22 cm off
  EXPECT_FALSE(atGoal(fixAt({0.40, -0.40, 0.40}, 0.003), bin, 3.0));  // still held above it
  // A fix's uncertainty goes to it: 22 cm off with a 1 cm sigma is within 20 cm + 3 sigma.
  EXPECT_TRUE(atGoal(fixAt({0.62, -0.40, 0.11}, 0.01), bin, 3.0));
  EXPECT_FALSE(atGoal(fixAt({0.62, -0.40, 0.11}, 0.01), bin, 1.0));
}

TEST(PlaceGoalTest, ATagPutDownAtAPlacePositionIsFoundAboutIt) {
  const PlaceGoal at = positionGoal({0.5, 0.1, 0.05}, 0.1);
  EXPECT_EQ(at.name, "[0.500 0.100 0.050]");
  EXPECT_TRUE(atGoal(fixAt({0.52, 0.12, 0.03}, 0.003), at, 3.0));
  EXPECT_TRUE(atGoal(fixAt({0.50, 0.10, 0.14}, 0.003), at, 3.0));   // 9 cm above it
  EXPECT_FALSE(atGoal(fixAt({0.50, 0.10, 0.17}, 0.003), at, 3.0));  // 12 cm above: not let go
  EXPECT_FALSE(atGoal(fixAt({0.65, 0.10, 0.02}, 0.003), at, 3.0));  // rolled 15 cm away
}

}  // namespace
}  // namespace rfgrasp::engine
