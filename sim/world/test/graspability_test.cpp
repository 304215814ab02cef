#include "sim/world/graspability.hpp"

#include <gtest/gtest.h>

#include "core/geometry/pose.hpp"
#include "core/robot/test/robot_test_support.hpp"

namespace rfgrasp::sim {
namespace {

using geometry::Vec3;

using robot::test::cellHomeQ;
using robot::test::cellModel;

// A bin of the given outer size centred at (x, y) on the table.
sim::Scene binAt(double x, double y, const Vec3& size, bool fixed) {
  sim::Scene s;
  sim::Occluder bin;
  bin.name = "bin";
  bin.kind = sim::OccluderKind::kBin;
  bin.size_m = size;
  bin.wall_thickness_m = 0.008;
  bin.T_W_O = geometry::poseFromXyzRpy(Vec3(x, y, 0.0), {0, 0, 0});
  bin.fixed = fixed;
  s.occluders.push_back(bin);
  return s;
}

constexpr double kApproach_m = 0.17;

TEST(GraspableAmongFixedTest, AnItemDeepInANarrowFixedBinIsNotGraspable) {
  // A 4 cm item on the floor of a bin 20 x 20 cm and 30 cm deep: the gripper fits, the wrist
  // and the forearm do not go down into it with it.
  const Vec3 top(0.6, 0.0, 0.008 + 0.04);
  EXPECT_TRUE(graspableAmongFixed(cellModel(), cellHomeQ(), top, kApproach_m, sim::Scene{}));
  EXPECT_FALSE(graspableAmongFixed(cellModel(), cellHomeQ(), top, kApproach_m,
                                   binAt(0.6, 0.0, Vec3(0.2, 0.2, 0.3), true)));
  // A bin the arm can push aside does not stop it; nor a shallow one.
  EXPECT_TRUE(graspableAmongFixed(cellModel(), cellHomeQ(), top, kApproach_m,
                                  binAt(0.6, 0.0, Vec3(0.2, 0.2, 0.3), false)));
  EXPECT_TRUE(graspableAmongFixed(cellModel(), cellHomeQ(), top, kApproach_m,
                                  binAt(0.6, 0.0, Vec3(0.2, 0.2, 0.12), true)));
}

TEST(FixedGraspClearanceTest, MeasuresTheRoomOfTheBestGraspAndAgreesWithGraspable) {
  const Vec3 top(0.6, 0.0, 0.008 + 0.04);
  // Nothing fixed: the cap.
  const auto free = fixedGraspClearance(cellModel(), cellHomeQ(), top, kApproach_m, sim::Scene{});
  ASSERT_TRUE(free);
  EXPECT_DOUBLE_EQ(*free, 0.05);
  EXPECT_DOUBLE_EQ(
      *fixedGraspClearance(cellModel(), cellHomeQ(), top, kApproach_m, sim::Scene{}, 0.02), 0.02);
  // Fixed bins 30 cm deep around it, wide to narrow: some room, then none; graspableAmongFixed
  // (fewer grasps) holds only where some is left.
  std::vector<double> room;
  for (double side : {0.45, 0.34, 0.28, 0.24, 0.20}) {
    const sim::Scene bin = binAt(0.6, 0.0, Vec3(side, side, 0.3), true);
    const auto c = fixedGraspClearance(cellModel(), cellHomeQ(), top, kApproach_m, bin);
    ASSERT_TRUE(c) << side;
    if (graspableAmongFixed(cellModel(), cellHomeQ(), top, kApproach_m, bin)) {
      EXPECT_GT(*c, 0.0) << side;
    }
    room.push_back(*c);
  }
  EXPECT_GT(room.front(), 0.0);
  EXPECT_LT(room.front(), 0.05);  // the wide bin's walls still come within 5 cm
  EXPECT_LT(room.back(), 0.0);    // the narrow one of the test above: every grasp meets it
  EXPECT_TRUE(std::ranges::is_sorted(room, std::greater<>()));  // the narrower, the less
  // A bin the arm can push aside is not counted.
  EXPECT_DOUBLE_EQ(*fixedGraspClearance(cellModel(), cellHomeQ(), top, kApproach_m,
                                        binAt(0.6, 0.0, Vec3(0.2, 0.2, 0.3), false)),
                   0.05);
  // Out of the arm's reach: no grasp to measure.
  EXPECT_FALSE(fixedGraspClearance(cellModel(), cellHomeQ(), Vec3(1.6, 0.0, 0.05), kApproach_m,
                                   sim::Scene{}));
}

TEST(GraspableAmongFixedTest, ACellsScenesPutTargetsOnlyWhereSuchAGraspExists) {
  sim::GeneratorOptions g;
  keepCellLayout(CellLayout{cellHomeQ(), Vec3(0.35, 0.5, 0.0), kApproach_m}, cellModel(), g);
  ASSERT_EQ(g.keep_clear.size(), 1u);
  ASSERT_TRUE(g.reachable);
  const Vec3 top(0.6, 0.0, 0.008 + 0.04);
  EXPECT_TRUE(g.reachable(top, sim::Scene{}));
  EXPECT_FALSE(g.reachable(top, binAt(0.6, 0.0, Vec3(0.2, 0.2, 0.3), true)));
  // Out of the arm's reach, however open the table.
  EXPECT_FALSE(g.reachable(Vec3(1.3, 0.0, 0.04), sim::Scene{}));
}

}  // namespace
}  // namespace rfgrasp::sim
