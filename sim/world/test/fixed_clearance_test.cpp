#include "sim/world/fixed_clearance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/geometry/pose.hpp"
#include "core/robot/test/robot_test_support.hpp"

namespace rfgrasp::sim {
namespace {

using robot::test::cellHomeQ;
using robot::test::cellModel;

// The lowest point of the arm's collision shapes within 15 cm of the tcp (the tool's, not the
// base's on the table) at q, and the link it belongs to.
std::pair<double, std::string> lowestPoint(const JointVector& q) {
  const Vec3 tcp = cellModel().tcpPose(q).translation();
  double lowest = 1e9;
  std::string link;
  for (const robot::CollisionShape& s : cellModel().collisionShapes()) {
    const Pose T = *cellModel().linkPose(q, s.link) * s.T_L_S;
    if ((T.translation() - tcp).head<2>().norm() > 0.15) continue;
    double z = 1e9;
    if (s.kind == robot::CollisionShape::Kind::kBox) {
      for (int c = 0; c < 8; ++c) {
        const Vec3 corner(((c & 1) ? 0.5 : -0.5) * s.size_m.x(),
                          ((c & 2) ? 0.5 : -0.5) * s.size_m.y(),
                          ((c & 4) ? 0.5 : -0.5) * s.size_m.z());
        z = std::min(z, (T * corner).z());
      }
    } else if (s.kind == robot::CollisionShape::Kind::kCylinder) {
      const double az = std::abs(T.linear()(2, 2));
      z = T.translation().z() - az * 0.5 * s.size_m.z() -
          s.size_m.x() * std::sqrt(std::max(0.0, 1.0 - az * az));
    } else {
      z = T.translation().z() - s.size_m.x();
    }
    if (z < lowest) {
      lowest = z;
      link = s.link;
    }
  }
  return {lowest, link};
}

// A 40 x 40 cm plate, 1 cm thick, its top at top_m, centred under the tcp.
Scene plateUnderTheTool(double top_m, bool fixed) {
  const Vec3 tcp = cellModel().tcpPose(cellHomeQ()).translation();
  Scene s;
  Occluder plate;
  plate.name = "plate";
  plate.kind = OccluderKind::kWall;
  plate.size_m = Vec3(0.4, 0.4, 0.01);
  plate.T_W_O = geometry::poseFromXyzRpy(Vec3(tcp.x(), tcp.y(), top_m - 0.01), {0, 0, 0});
  plate.fixed = fixed;
  s.occluders.push_back(plate);
  return s;
}

TEST(FixedClearanceTest, TheDistanceToAFixedPlateUnderTheToolIsExact) {
  const auto [lowest, link] = lowestPoint(cellHomeQ());
  ASSERT_LT(lowest, 1.0);
  {
    const FixedClearance c(plateUnderTheTool(lowest - 0.03, true), cellModel());
    EXPECT_NEAR(c.distance(cellHomeQ()), 0.03, 0.0015);
    EXPECT_EQ(c.nearestLink(), link);
    EXPECT_EQ(c.nearestBody(), "plate");
  }
  {
    // 5 mm into it: how deep, negative.
    const FixedClearance c(plateUnderTheTool(lowest + 0.005, true), cellModel());
    EXPECT_NEAR(c.distance(cellHomeQ()), -0.005, 0.0015);
  }
  {
    // Further than asked about: the bound comes back, and no link is named.
    const FixedClearance c(plateUnderTheTool(lowest - 0.08, true), cellModel());
    EXPECT_DOUBLE_EQ(c.distance(cellHomeQ(), 0.05), 0.05);
    EXPECT_TRUE(c.nearestLink().empty());
  }
}

TEST(FixedClearanceTest, WhatTheArmCanPushAwayDoesNotCountAndPlaceBinsDo) {
  const auto [lowest, link] = lowestPoint(cellHomeQ());
  const Scene loose = plateUnderTheTool(lowest + 0.005, false);
  EXPECT_DOUBLE_EQ(FixedClearance(loose, cellModel()).distance(cellHomeQ(), 0.05), 0.05);
  Scene bins;
  bins.place_bins = loose.occluders;  // a place bin is fixed whatever its flag says
  EXPECT_LT(FixedClearance(bins, cellModel()).distance(cellHomeQ(), 0.05), 0.0);
}

}  // namespace
}  // namespace rfgrasp::sim
