// The RViz picture the bridge keeps, from events as the engine's codec writes them.
#include "daemon/scene_markers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "api/event_codecs.hpp"

namespace rfgrasp::daemon {
namespace {

using api::dds::MarkerMsg;
using geometry::Mat3;
using geometry::Vec3;

api::EventRecord record(const std::string& type, const engine::Event& e) {
  return {1, type, "t-1", api::toJson(e).dump(), "2024-05-01T10:00:00.000Z"};
}

TEST(SceneMarkersTest, PlannerStepsBecomeRegionEllipsoidsAndAPathAndANewTaskClearsThem) {
  SceneMarkers scene;
  engine::events::PlannerStep step;
  step.outcome = "step";
  step.termination = "none";
  // An axis-aligned Gaussian of sigmas 1, 2 and 3 cm, and one rotated 90 degrees about z.
  Mat3 S = Vec3(1e-4, 4e-4, 9e-4).asDiagonal();
  step.regions = {{Vec3(0.6, 0.0, 0.05), S, true}, {Vec3(0.7, 0.1, 0.05), S, false}};
  step.camera_path_W = {Vec3(0.5, 0.1, 0.5), Vec3(0.55, 0.05, 0.45), Vec3(0.6, 0.0, 0.4)};
  ASSERT_TRUE(scene.update(record("task.planner_step", step)));
  const auto ms = scene.markers({7, 0});
  ASSERT_EQ(ms.size(), 4u);  // DELETEALL, two regions, the path
  EXPECT_EQ(ms[0].action, MarkerMsg::kDeleteAll);
  const MarkerMsg& tag = ms[1];
  EXPECT_EQ(tag.ns, "occluded_regions");
  EXPECT_EQ(tag.type, MarkerMsg::kSphere);
  EXPECT_EQ(tag.frame_id, "world");
  EXPECT_EQ(tag.stamp, (api::dds::RosTime{7, 0}));
  EXPECT_GT(tag.color_rgba[0], 0.8f);  // the tag's region is red
  // 2-sigma ellipsoid: diameters 4 sigma, along the eigenvectors (sorted by the solver).
  std::array<double, 3> d = tag.scale;
  std::sort(d.begin(), d.end());
  EXPECT_NEAR(d[0], 0.04, 1e-9);
  EXPECT_NEAR(d[1], 0.08, 1e-9);
  EXPECT_NEAR(d[2], 0.12, 1e-9);
  const auto& q = tag.orientation_xyzw;
  EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-9);
  EXPECT_LT(ms[2].color_rgba[0], 0.5f);
  EXPECT_EQ(ms[3].type, MarkerMsg::kLineStrip);
  ASSERT_EQ(ms[3].points.size(), 3u);
  EXPECT_EQ(ms[3].points[1], (std::array<double, 3>{0.55, 0.05, 0.45}));

  engine::events::TagLocated fix{
      "3034257BF400B7800000002A", Vec3(0.66, 0.0, 0.05), 0.004, 1, 1200, 4.0, 0.003};
  ASSERT_TRUE(scene.update(record("task.tag_located", fix)));
  const auto with_fix = scene.markers({8, 0});
  ASSERT_EQ(with_fix.size(), 5u);
  EXPECT_EQ(with_fix[1].ns, "tag_fixes");
  EXPECT_NEAR(with_fix[1].scale[0], 6 * 0.004, 1e-9);  // 3-sigma sphere
  EXPECT_EQ(with_fix[1].text, fix.epc);

  EXPECT_TRUE(scene.update({2, "task.started", "t-2", "{}", ""}));
  EXPECT_EQ(scene.markers({9, 0}).size(), 1u);  // only the DELETEALL is left
  EXPECT_FALSE(scene.update({3, "task.phase", "t-2", "{\"phase\":\"exploring\"}", ""}));
  EXPECT_FALSE(scene.update({4, "task.planner_step", "t-2", "not json", ""}));
}

TEST(SceneMarkersTest, InventoryTagsAreThreeSigmaEllipsoidsOfTheirCovariance) {
  SceneMarkers scene;
  engine::InventoryEntry t;
  t.epc_hex = "3034257BF400B7800000002A";
  t.p_W = Vec3(0.66, 0.0, 0.05);
  t.Sigma_p = Vec3(4e-6, 9e-6, 1e-6).asDiagonal();
  scene.setTags({t});
  const auto ms = scene.markers({1, 0});
  ASSERT_EQ(ms.size(), 2u);
  EXPECT_EQ(ms[1].ns, "inventory");
  EXPECT_EQ(ms[1].position, (std::array<double, 3>{0.66, 0.0, 0.05}));
  std::array<double, 3> d = ms[1].scale;
  std::sort(d.begin(), d.end());
  EXPECT_NEAR(d[0], 0.006, 1e-9);
  EXPECT_NEAR(d[2], 0.018, 1e-9);
}

}  // namespace
}  // namespace rfgrasp::daemon
