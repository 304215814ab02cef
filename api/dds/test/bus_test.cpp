// Publisher and Subscriber over a real Fast DDS domain, in one process, on the loopback only.
#include "api/dds/bus.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include "api/dds/test/inbox.hpp"

namespace rfgrasp::api::dds {
namespace {

using testing::Inbox;

/// A domain of its own per test process, so that parallel test runs do not meet; the cell id
/// is unique too, so that a stray participant on the same domain could not pass a check.
BusOptions uniqueBus() {
  BusOptions o;
  o.domain_id = 100 + static_cast<int>(::getpid() % 120);
  o.localhost_only = true;
  return o;
}

std::string uniqueCell() {
  return "test-" + std::to_string(::getpid()) + "-" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

TaskEventMsg event(const std::string& cell, std::int64_t seq, const std::string& type) {
  TaskEventMsg e;
  e.cell_id = cell;
  e.seq = seq;
  e.type = type;
  e.task_id = "t-" + std::to_string(seq);
  e.task_kind = "inventory";
  e.state = "running";
  e.phase = "exploring";
  e.message = "näive ütf-8 and \"quotes\"";
  e.data_json = R"({"phase": "exploring"})";
  e.at = "2024-05-01T10:00:00.000Z";
  e.stamp = {1714557600, 0};
  return e;
}

CellStateMsg cellState(const std::string& cell, const std::string& mode, int queued) {
  CellStateMsg s;
  s.cell_id = cell;
  s.name = "sim-default";
  s.hardware = "sim";
  s.mode = mode;
  s.fault = mode == "fault" ? "gripper stalled" : "";
  s.running_task = mode == "busy" ? "t-1" : "";
  s.queued_tasks = queued;
  s.q_rad = {3.14159, -1.2, 1.0, -1.37, -1.57, 0.0};
  s.gripper_width_m = 0.085;
  s.gripper_object_detected = true;
  s.plugins = {{"planner", "planner_rf_gbsp", "1.0.0", "planner_rf_gbsp@abc/2024", true},
               {"grasp_policy", "", "", "", false}};
  s.at = "2024-05-01T10:00:01.000Z";
  s.stamp = {1714557601, 0};
  return s;
}

TEST(DdsBusTest, TaskEventsArriveInOrderWithEveryField) {
  const auto bus = uniqueBus();
  const std::string cell = uniqueCell();
  Inbox<TaskEventMsg> inbox;
  SubscriberCallbacks cb;
  cb.on_task_event = inbox.sink();
  auto sub = Subscriber::create(bus, cb);
  ASSERT_TRUE(sub) << sub.error().message;
  auto pub = Publisher::create(bus);
  ASSERT_TRUE(pub) << pub.error().message;
  // Transient local with a reliable reader: events written before the match are delivered
  // too, so there is no need to wait for discovery first.
  constexpr int kEvents = 20;
  for (int i = 1; i <= kEvents; ++i) {
    ASSERT_TRUE((*pub)->publish(event(cell, i, i == kEvents ? "task.finished" : "task.phase")));
  }
  auto mine = [&](const TaskEventMsg& e) { return e.cell_id == cell; };
  const auto got = inbox.waitForCount(mine, kEvents);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kEvents));
  for (int i = 0; i < kEvents; ++i) {
    EXPECT_EQ(got[i], event(cell, i + 1, i + 1 == kEvents ? "task.finished" : "task.phase"));
  }
  EXPECT_EQ((*pub)->matchedReaders(kTaskEventsTopic), 1);
  EXPECT_EQ((*sub)->matchedWriters(kTaskEventsTopic), 1);
}

TEST(DdsBusTest, ALateJoinerGetsTheLastCellStateAndInventoryOnly) {
  const auto bus = uniqueBus();
  const std::string cell = uniqueCell();
  auto pub = Publisher::create(bus);
  ASSERT_TRUE(pub) << pub.error().message;
  ASSERT_TRUE((*pub)->publish(cellState(cell, "idle", 0)));
  ASSERT_TRUE((*pub)->publish(cellState(cell, "busy", 3)));
  const CellStateMsg last = cellState(cell, "fault", 2);
  ASSERT_TRUE((*pub)->publish(last));
  TagInventoryMsg inv;
  inv.cell_id = cell;
  inv.task_id = "t-9";
  inv.tags = {{"3034257BF400B7800000002A", "block", {0.66, 0.0, 0.0501}, 0.004, 31},
              {"3034257BF400C3400000002B", "", {0.75, -0.1, 0.1001}, 0.006, 12}};
  inv.at = "2024-05-01T10:00:02.000Z";
  inv.stamp = {1714557602, 500};
  ASSERT_TRUE((*pub)->publish(inv));

  // The subscriber joins after everything was written.
  Inbox<CellStateMsg> states;
  Inbox<TagInventoryMsg> tags;
  SubscriberCallbacks cb;
  cb.on_cell_state = states.sink();
  cb.on_tags = tags.sink();
  auto sub = Subscriber::create(bus, cb);
  ASSERT_TRUE(sub) << sub.error().message;
  auto mine = [&](const auto& m) { return m.cell_id == cell; };
  const auto state = states.waitFor(mine);
  ASSERT_TRUE(state);
  EXPECT_EQ(*state, last);
  const auto got = tags.waitFor(mine);
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, inv);
  // Keep last 1: the two older states are not replayed (a newer write would have arrived by
  // now behind the one already seen, since samples of one writer arrive in order).
  ASSERT_TRUE((*pub)->publish(cellState(cell, "idle", 0)));
  const auto all = states.waitForCount(mine, 2);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].mode, "fault");
  EXPECT_EQ(all[1].mode, "idle");
}

TEST(DdsBusTest, AnOutOfRangeDomainIsAnErrorThatSaysTheRange) {
  BusOptions o;
  o.domain_id = 233;
  auto pub = Publisher::create(o);
  ASSERT_FALSE(pub);
  EXPECT_EQ(pub.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(pub.error().message.find("0..232"), std::string::npos) << pub.error().message;
}

}  // namespace
}  // namespace rfgrasp::api::dds
