#include "api/dds/messages.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::api::dds {
namespace {

EventRecord event(const std::string& type, const std::string& data) {
  EventRecord e;
  e.id = 42;
  e.type = type;
  e.task_id = "t-7";
  e.data_json = data;
  e.at = "2024-05-01T10:00:00.000Z";
  return e;
}

TEST(DdsMessagesTest, LiftsTheWellKnownFieldsOutOfTheEventData) {
  const auto m = toMessage(
      event("task.finished", R"({"state": "failed", "reason": "tag not seen", "wall_s": 3.5})"),
      "cell-a");
  EXPECT_EQ(m.cell_id, "cell-a");
  EXPECT_EQ(m.seq, 42);
  EXPECT_EQ(m.type, "task.finished");
  EXPECT_EQ(m.task_id, "t-7");
  EXPECT_EQ(m.state, "failed");
  EXPECT_EQ(m.message, "tag not seen");
  EXPECT_EQ(m.phase, "");
  EXPECT_EQ(m.task_kind, "");
  EXPECT_EQ(m.at, "2024-05-01T10:00:00.000Z");
  EXPECT_EQ(m.stamp, (RosTime{1714557600, 0}));  // builtin_interfaces/Time of the same instant
  EXPECT_NE(m.data_json.find("wall_s"), std::string::npos);

  const auto created =
      toMessage(event("task.created", R"({"kind": "inventory", "state": "queued", "phase": "queued",
                                "failure_reason": "x"})"),
                "cell-a");
  EXPECT_EQ(created.task_kind, "inventory");
  EXPECT_EQ(created.state, "queued");
  EXPECT_EQ(created.phase, "queued");
  EXPECT_EQ(created.message, "x");
}

TEST(DdsMessagesTest, Rfc3339TimesBecomeRosTimes) {
  EXPECT_EQ(RosTime::fromRfc3339("2024-05-01T10:00:00.250Z"), (RosTime{1714557600, 250000000}));
  EXPECT_EQ(RosTime::fromRfc3339("1970-01-01T00:00:01Z"), (RosTime{1, 0}));
  EXPECT_EQ(RosTime::fromRfc3339("2024-05-01T10:00:00+02:00"), RosTime{});  // UTC only
  EXPECT_EQ(RosTime::fromRfc3339("yesterday"), RosTime{});
  EXPECT_EQ(RosTime::fromSeconds(1714557600.25), (RosTime{1714557600, 250000000}));
  EXPECT_EQ(RosTime::fromSeconds(0.9999999999).nanosec, 999999999u);
}

TEST(DdsMessagesTest, DataThatIsNotAnObjectLeavesTheFieldsEmpty) {
  for (const char* data : {"not json", "[1, 2]", R"({"state": 3, "phase": null})", ""}) {
    const auto m = toMessage(event("task.phase", data), "c");
    EXPECT_EQ(m.state, "") << data;
    EXPECT_EQ(m.phase, "") << data;
    EXPECT_EQ(m.message, "") << data;
    EXPECT_FALSE(m.data_json.empty()) << data;
  }
  EXPECT_EQ(toMessage(event("cell.reset", ""), "c").data_json, "{}");
}

TEST(DdsMessagesTest, CellStateCarriesModeTaskAndPlugins) {
  CellStatus c;
  c.name = "sim-default";
  c.hardware = "sim";
  c.mode = CellMode::kEmergencyStop;
  c.fault = "emergency stop: person in the cell";
  c.q_rad = {1, 2, 3, 4, 5, 6};
  c.gripper_width_m = 0.085;
  c.running_task = "t-3";
  c.queued_tasks = 2;
  PluginStatus p;
  p.slot = "planner";
  p.name = "planner_rf_gbsp";
  p.version = "1.0.0";
  p.loaded = true;
  const auto m = toMessage(c, {p}, "fleet-1");
  EXPECT_EQ(m.cell_id, "fleet-1");
  EXPECT_EQ(m.mode, "estop");
  EXPECT_EQ(m.fault, c.fault);
  EXPECT_EQ(m.running_task, "t-3");
  EXPECT_EQ(m.queued_tasks, 2);
  EXPECT_EQ(m.q_rad, c.q_rad);
  ASSERT_EQ(m.plugins.size(), 1u);
  EXPECT_EQ(m.plugins[0], (PluginVersionMsg{"planner", "planner_rf_gbsp", "1.0.0", "", true}));

  auto later = m;
  later.at = "later";
  EXPECT_TRUE(later.sameStateAs(m));
  later.queued_tasks = 1;
  EXPECT_FALSE(later.sameStateAs(m));
}

TEST(DdsMessagesTest, TagSigmaIsTheLargestStandardDeviation) {
  engine::InventoryEntry t;
  t.epc_hex = "3034257BF400B7800000002A";
  t.p_W = {0.66, 0.0, 0.05};
  t.Sigma_p = geometry::Mat3::Zero();
  t.Sigma_p.diagonal() << 1e-6, 4e-6, 9e-6;  // sigmas 1, 2, 3 mm
  t.read_count = 17;
  const auto m = toMessage({t}, "t-1", "c");
  ASSERT_EQ(m.tags.size(), 1u);
  EXPECT_EQ(m.task_id, "t-1");
  EXPECT_EQ(m.tags[0].epc, t.epc_hex);
  EXPECT_NEAR(m.tags[0].sigma_m, 0.003, 1e-12);
  EXPECT_EQ(m.tags[0].p_W_m, (std::array<double, 3>{0.66, 0.0, 0.05}));
  EXPECT_EQ(m.tags[0].read_count, 17);
}

}  // namespace
}  // namespace rfgrasp::api::dds
