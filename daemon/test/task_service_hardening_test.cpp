// The task service under the conditions a hostile or unlucky world makes: an e-stop that must
// outlive a restart, a full queue, a requeue sent twice, a cancel racing a task's start and
// end, an engine that throws, and a journal past its retention.
#include <gtest/gtest.h>

#include <thread>

#include "daemon/test/task_service_fixture.hpp"

namespace rfgrasp::daemon {
namespace {

using engine::TaskState;
using testing::retrieve;
using testing::TaskServiceTest;

TEST_F(TaskServiceTest, AnEstopIsLatchedAcrossARestartUntilReset) {
  auto queued = service_->submit(retrieve("1"), std::nullopt, "a");
  ASSERT_TRUE(runner_.waitStarted(1));
  ASSERT_TRUE(service_->emergencyStop("hand in the cell"));
  auto held = service_->submit(retrieve("2"), std::nullopt, "b");
  ASSERT_TRUE(held);
  // A crash: the service goes without a reset (as after kill -9, the journal is all that stays).
  service_.reset();
  runner_.setHold(false);
  open();
  auto cell = service_->cell();
  ASSERT_TRUE(cell);
  EXPECT_EQ(cell->mode, api::CellMode::kEmergencyStop);
  EXPECT_EQ(cell->fault, "emergency stop: hand in the cell");
  EXPECT_EQ(cell_.estops, 2);  // once on the request, once more as the new service came up
  service_->waitIdle(0.3);
  EXPECT_EQ(service_->task(held->task.id)->state, TaskState::kQueued);  // the queue is held
  ASSERT_TRUE(service_->reset());
  EXPECT_EQ(waitFinal(held->task.id).state, TaskState::kSucceeded);
  // Reset cleared the latch: the next start is not stopped.
  service_.reset();
  open();
  EXPECT_EQ(service_->cell()->mode, api::CellMode::kIdle);
}

class SmallQueueTest : public TaskServiceTest {
 protected:
  TaskServiceOptions options() const override {
    TaskServiceOptions o = TaskServiceTest::options();
    o.max_queued_tasks = 2;
    return o;
  }
};

TEST_F(SmallQueueTest, AFullQueueRefusesNewTasksButAnswersARepeatedKey) {
  ASSERT_TRUE(service_->submit(retrieve("1"), std::nullopt, "a"));
  ASSERT_TRUE(runner_.waitStarted(1));  // running: no longer queued
  ASSERT_TRUE(service_->submit(retrieve("2"), std::string("k-2"), "b"));
  ASSERT_TRUE(service_->submit(retrieve("3"), std::nullopt, "c"));
  auto full = service_->submit(retrieve("4"), std::nullopt, "d");
  ASSERT_FALSE(full);
  EXPECT_EQ(full.error().code, ErrorCode::kResourceExhausted);
  EXPECT_NE(full.error().message.find("2 tasks queued, api.limits.max_queued_tasks"),
            std::string::npos)
      << full.error().message;
  auto again = service_->submit(retrieve("2"), std::string("k-2"), "b");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_FALSE(again->created);
}

TEST_F(TaskServiceTest, ARequeueSentTwiceQueuesOneTask) {
  auto r = service_->submit(retrieve("1"), std::nullopt, "a");
  ASSERT_TRUE(runner_.waitStarted(1));
  ASSERT_TRUE(service_->cancel(r->task.id));
  EXPECT_EQ(waitFinal(r->task.id).state, TaskState::kCanceled);
  auto first = service_->requeue(r->task.id);
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_TRUE(first->created);
  auto second = service_->requeue(r->task.id);
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_FALSE(second->created);
  EXPECT_EQ(second->task.id, first->task.id);
  EXPECT_EQ(service_->tasks(std::nullopt, 100)->size(), 2u);
}

TEST_F(TaskServiceTest, CancelRacingStartAndFinishNeverLosesOrRevivesATask) {
  runner_.setHold(false);  // tasks run as soon as they start: starts and ends race the cancels
  constexpr int kTasks = 60;
  std::vector<std::string> ids;
  for (int i = 0; i < kTasks; ++i) {
    auto r = service_->submit(retrieve(std::to_string(i % 10)), std::nullopt, std::to_string(i));
    ASSERT_TRUE(r);
    ids.push_back(r->task.id);
  }
  std::vector<std::optional<api::TaskRecord>> answers(kTasks);
  std::thread canceller([&] {
    for (int i = kTasks - 1; i >= 0; --i) {
      auto c = service_->cancel(ids[static_cast<std::size_t>(i)]);
      if (c) answers[static_cast<std::size_t>(i)] = *c;
    }
  });
  canceller.join();
  ASSERT_TRUE(service_->waitIdle(30.0));
  const auto runs = runner_.runs().size();
  std::size_t ran = 0;
  for (int i = 0; i < kTasks; ++i) {
    const auto t = *service_->task(ids[static_cast<std::size_t>(i)]);
    ASSERT_TRUE(engine::isFinal(t.state)) << t.id << " " << engine::toString(t.state);
    const auto& a = answers[static_cast<std::size_t>(i)];
    if (t.state == TaskState::kSucceeded) {
      ++ran;
      // Succeeded: no cancel was acknowledged as "canceled before it started".
      EXPECT_FALSE(a && a->state == TaskState::kCanceled) << t.id;
    } else {
      ASSERT_EQ(t.state, TaskState::kCanceled) << t.id;
      EXPECT_TRUE(t.cancel_requested) << t.id;
      if (!t.started_at.empty()) ++ran;
      // Canceled before it started: it never ran.
      if (t.report.failure_reason == "canceled before it started") {
        EXPECT_TRUE(t.started_at.empty()) << t.id;
      }
    }
  }
  EXPECT_EQ(ran, runs);  // every run the engine made is a task whose record says it started
}

TEST_F(TaskServiceTest, AnEngineThatThrowsFailsItsTaskStopsTheArmAndTheServiceGoesOn) {
  runner_.setHold(false);
  runner_.throw_next = true;
  auto r = service_->submit(retrieve("1"), std::nullopt, "a");
  const auto t = waitFinal(r->task.id);
  EXPECT_EQ(t.state, TaskState::kFailed);
  EXPECT_EQ(t.report.failure_reason,
            "internal error: scripted engine failure; the arm was stopped");
  EXPECT_EQ(cell_.estops, 1);
  EXPECT_EQ(service_->cell()->mode, api::CellMode::kFault);
  ASSERT_TRUE(service_->reset());
  auto next = service_->submit(retrieve("2"), std::nullopt, "b");
  EXPECT_EQ(waitFinal(next->task.id).state, TaskState::kSucceeded);
}

class ShortRetentionTest : public TaskServiceTest {
 protected:
  TaskServiceOptions options() const override {
    TaskServiceOptions o = TaskServiceTest::options();
    o.retention.max_events = 3;
    o.retention.idempotency_keys_s = -1.0;  // every key is past retention at once
    return o;
  }
};

TEST_F(ShortRetentionTest, PruningKeepsTheNewestEventsAndForgetsOldKeys) {
  runner_.setHold(false);
  auto r = service_->submit(retrieve("1"), std::string("order-1"), "a");
  waitFinal(r->task.id);
  ASSERT_GT(*service_->lastEventId(), 3);
  service_->prune();
  auto kept = service_->eventsAfter(0, 1000);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->size(), 3u);
  EXPECT_EQ(kept->back().id, *service_->lastEventId());
  EXPECT_EQ(*service_->firstEventId(), kept->front().id);
  // The key is forgotten, the task kept: the same key makes a new task.
  EXPECT_FALSE(service_->task(r->task.id)->idempotency_key);
  auto again = service_->submit(retrieve("1"), std::string("order-1"), "a");
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->created);
}

}  // namespace
}  // namespace rfgrasp::daemon
