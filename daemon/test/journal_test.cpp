#include "daemon/journal.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "api/codecs.hpp"

namespace rfgrasp::daemon {
namespace {

class JournalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("rfgrasp-journal-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "journal.db").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  static api::TaskRecord retrieve(const std::string& epc, int priority = 0) {
    api::TaskRecord t;
    t.spec.epc_hex = epc;
    t.spec.priority = priority;
    t.created_at = api::nowRfc3339();
    t.request_fingerprint = epc;
    return t;
  }
  std::filesystem::path dir_;
  std::string path_;
};

TEST_F(JournalTest, TasksAndEventsSurviveReopening) {
  std::string id;
  {
    auto j = Journal::open(path_);
    ASSERT_TRUE(j) << j.error().message;
    auto ins = (*j)->insertTask(retrieve("3034257BF7194E4000000001"));
    ASSERT_TRUE(ins) << ins.error().message;
    EXPECT_TRUE(ins->created);
    id = ins->task.id;
    EXPECT_EQ(id, "t-1");
    auto t = ins->task;
    t.state = engine::TaskState::kSucceeded;
    t.report.traveled_m = 2.5;
    t.report.phases.push_back({engine::Phase::kExploring, 0.1, 3.0});
    ASSERT_TRUE((*j)->updateTask(t));
    ASSERT_TRUE((*j)->appendEvent({0, "task.finished", id, "{\"state\": \"succeeded\"}", ""}));
  }
  auto j = Journal::open(path_);
  ASSERT_TRUE(j);
  auto t = (*j)->task(id);
  ASSERT_TRUE(t && *t);
  EXPECT_EQ((*t)->state, engine::TaskState::kSucceeded);
  EXPECT_DOUBLE_EQ((*t)->report.traveled_m, 2.5);
  ASSERT_EQ((*t)->report.phases.size(), 1u);
  EXPECT_EQ((*t)->report.phases[0].phase, engine::Phase::kExploring);
  auto events = (*j)->eventsAfter(0);
  ASSERT_TRUE(events);
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ((*events)[0].type, "task.finished");
  EXPECT_EQ(*(*j)->lastEventId(), 1);
  // Ids keep growing after a restart.
  auto second = (*j)->insertTask(retrieve("3034257BF7194E4000000002"));
  ASSERT_TRUE(second);
  EXPECT_EQ(second->task.id, "t-2");
}

TEST_F(JournalTest, IdempotencyKeyReturnsTheFirstTask) {
  auto j = Journal::open(path_);
  ASSERT_TRUE(j);
  auto a = retrieve("3034257BF7194E4000000001");
  a.idempotency_key = "order-17";
  auto first = (*j)->insertTask(a);
  ASSERT_TRUE(first);
  auto again = (*j)->insertTask(a);
  ASSERT_TRUE(again);
  EXPECT_FALSE(again->created);
  EXPECT_EQ(again->task.id, first->task.id);
  EXPECT_EQ((*j)->tasks(std::nullopt)->size(), 1u);
}

TEST_F(JournalTest, QueueOrderIsPriorityThenArrival) {
  auto j = Journal::open(path_);
  ASSERT_TRUE(j);
  (*j)->insertTask(retrieve("3034257BF7194E4000000001", 0));
  (*j)->insertTask(retrieve("3034257BF7194E4000000002", 5));
  (*j)->insertTask(retrieve("3034257BF7194E4000000003", 0));
  auto q = (*j)->queuedTasks();
  ASSERT_TRUE(q);
  ASSERT_EQ(q->size(), 3u);
  EXPECT_EQ((*q)[0].id, "t-2");
  EXPECT_EQ((*q)[1].id, "t-1");
  EXPECT_EQ((*q)[2].id, "t-3");
}

TEST_F(JournalTest, RunningTasksBecomeInterruptedOnRecovery) {
  auto j = Journal::open(path_);
  ASSERT_TRUE(j);
  auto t = (*j)->insertTask(retrieve("3034257BF7194E4000000001"))->task;
  t.state = engine::TaskState::kRunning;
  ASSERT_TRUE((*j)->updateTask(t));
  auto interrupted = (*j)->interruptRunningTasks("power loss");
  ASSERT_TRUE(interrupted);
  ASSERT_EQ(interrupted->size(), 1u);
  auto back = (*j)->task(t.id);
  EXPECT_EQ((*back)->state, engine::TaskState::kInterrupted);
  EXPECT_EQ((*back)->report.failure_reason, "power loss");
}

TEST_F(JournalTest, UnwritablePathIsAClearError) {
  auto j = Journal::open("/proc/no-such-dir/journal.db");
  ASSERT_FALSE(j);
  EXPECT_NE(j.error().message.find("/proc/no-such-dir/journal.db"), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::daemon
