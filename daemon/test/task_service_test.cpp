#include "daemon/task_service.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "daemon/test/task_service_fixture.hpp"

namespace rfgrasp::daemon {
namespace {

using engine::TaskState;
using testing::retrieve;
using testing::TaskServiceTest;

TEST_F(TaskServiceTest, RunsATaskToSuccessAndJournalsIt) {
  runner_.setHold(false);
  auto r = service_->submit(retrieve("1"), std::nullopt, "fp");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->created);
  const auto done = waitFinal(r->task.id);
  EXPECT_EQ(done.state, TaskState::kSucceeded);
  EXPECT_DOUBLE_EQ(done.report.traveled_m, 1.25);
  EXPECT_FALSE(done.started_at.empty());
  EXPECT_FALSE(done.finished_at.empty());
  auto events = service_->eventsAfter(0);
  ASSERT_TRUE(events);
  std::vector<std::string> types;
  for (const auto& e : *events) types.push_back(e.type);
  const std::vector<std::string> expected = {"task.created", "task.started", "task.phase",
                                             "task.grasp_attempt", "task.finished"};
  EXPECT_EQ(types, expected);
  for (std::size_t i = 1; i < events->size(); ++i) EXPECT_GT((*events)[i].id, (*events)[i - 1].id);
  EXPECT_NE(service_->metrics().find("rfgrasp_tasks_finished_total{state=\"succeeded\"} 1"),
            std::string::npos);
}

TEST_F(TaskServiceTest, HigherPriorityRunsFirstOneAtATime) {
  auto a = service_->submit(retrieve("1"), std::nullopt, "a");
  ASSERT_TRUE(runner_.waitStarted(1));
  auto low = service_->submit(retrieve("2", 0), std::nullopt, "b");
  auto high = service_->submit(retrieve("3", 9), std::nullopt, "c");
  EXPECT_EQ(service_->cell()->mode, api::CellMode::kBusy);
  EXPECT_EQ(service_->cell()->queued_tasks, 2);
  runner_.setHold(false);
  waitFinal(low->task.id);
  const auto runs = runner_.runs();
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].epc_hex, a->task.spec.epc_hex);
  EXPECT_EQ(runs[1].epc_hex, high->task.spec.epc_hex);
  EXPECT_EQ(runs[2].epc_hex, low->task.spec.epc_hex);
}

TEST_F(TaskServiceTest, CancelQueuedRunningAndFinished) {
  auto running = service_->submit(retrieve("1"), std::nullopt, "a");
  ASSERT_TRUE(runner_.waitStarted(1));
  auto queued = service_->submit(retrieve("2"), std::nullopt, "b");
  auto c1 = service_->cancel(queued->task.id);
  ASSERT_TRUE(c1);
  EXPECT_EQ(c1->state, TaskState::kCanceled);
  auto c2 = service_->cancel(running->task.id);
  ASSERT_TRUE(c2);
  EXPECT_TRUE(c2->cancel_requested);
  const auto canceled = waitFinal(running->task.id);
  EXPECT_EQ(canceled.state, TaskState::kCanceled);
  // The final record keeps the request (the worker's own writes must not drop it).
  EXPECT_TRUE(canceled.cancel_requested);
  // Once the record is final the cell is free (no task left the queue meanwhile).
  EXPECT_EQ(service_->cell()->running_task, "");
  EXPECT_EQ(service_->cell()->mode, api::CellMode::kIdle);
  auto again = service_->cancel(running->task.id);
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_EQ(again.error().message,
            "task " + running->task.id + " already canceled; there is nothing to cancel");
  EXPECT_EQ(service_->cancel("t-999").error().code, ErrorCode::kNotFound);
}

TEST_F(TaskServiceTest, IdempotencyKeys) {
  runner_.setHold(false);
  auto a = service_->submit(retrieve("1"), std::string("wms-42"), "fp-1");
  auto b = service_->submit(retrieve("1"), std::string("wms-42"), "fp-1");
  ASSERT_TRUE(a && b);
  EXPECT_TRUE(a->created);
  EXPECT_FALSE(b->created);
  EXPECT_EQ(a->task.id, b->task.id);
  auto c = service_->submit(retrieve("2"), std::string("wms-42"), "fp-2");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("already used for task " + a->task.id), std::string::npos);
}

TEST_F(TaskServiceTest, ShutdownInterruptsTheRunningTaskAndRestartRequeues) {
  auto r = service_->submit(retrieve("1"), std::nullopt, "a");
  ASSERT_TRUE(runner_.waitStarted(1));
  service_->shutdown("SIGTERM");
  auto t = service_->task(r->task.id);
  EXPECT_EQ(t->state, TaskState::kInterrupted);
  EXPECT_EQ(t->report.failure_reason, "SIGTERM");
  EXPECT_FALSE(service_->submit(retrieve("2"), std::nullopt, "b"));  // not taking tasks
  // A new daemon on the same journal sees it and can run it again.
  service_.reset();
  runner_.setHold(false);
  open();
  auto back = service_->task(r->task.id);
  EXPECT_EQ(back->state, TaskState::kInterrupted);
  auto again = service_->requeue(r->task.id);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_NE(again->task.id, r->task.id);
  EXPECT_TRUE(again->created);
  EXPECT_EQ(again->task.requeued_from, r->task.id);
  EXPECT_EQ(waitFinal(again->task.id).state, TaskState::kSucceeded);
  auto bad = service_->requeue(again->task.id);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("only interrupted, failed or canceled"), std::string::npos);
}

TEST_F(TaskServiceTest, EmergencyStopHaltsAndBlocksUntilReset) {
  auto r = service_->submit(retrieve("1"), std::nullopt, "a");
  ASSERT_TRUE(runner_.waitStarted(1));
  auto s = service_->emergencyStop("operator pressed e-stop");
  ASSERT_TRUE(s);
  EXPECT_EQ(cell_.estops, 1);
  const auto t = waitFinal(r->task.id);
  EXPECT_EQ(t.state, TaskState::kFailed);
  EXPECT_EQ(t.report.failure_reason, "emergency stop: operator pressed e-stop");
  EXPECT_EQ(service_->cell()->mode, api::CellMode::kEmergencyStop);
  // Queued work waits while the cell is stopped.
  runner_.setHold(false);
  auto queued = service_->submit(retrieve("2"), std::nullopt, "b");
  service_->waitIdle(0.3);
  EXPECT_EQ(service_->task(queued->task.id)->state, TaskState::kQueued);
  cell_.latched = true;
  auto refused = service_->reset();
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().message, "e-stop button still pressed");
  cell_.latched = false;
  ASSERT_TRUE(service_->reset());
  EXPECT_EQ(waitFinal(queued->task.id).state, TaskState::kSucceeded);
}

TEST_F(TaskServiceTest, HardwareFaultPutsTheCellInFault) {
  runner_.setHold(false);
  runner_.next.state = TaskState::kFailed;
  runner_.next.failure_reason = "camera delivered no frame";
  runner_.next.cell_fault = "camera delivered no frame";
  auto r = service_->submit(retrieve("1"), std::nullopt, "a");
  EXPECT_EQ(waitFinal(r->task.id).state, TaskState::kFailed);
  auto cell = service_->cell();
  EXPECT_EQ(cell->mode, api::CellMode::kFault);
  EXPECT_EQ(cell->fault, "camera delivered no frame");
  runner_.next = engine::TaskReport{};
  runner_.next.state = TaskState::kSucceeded;
  auto queued = service_->submit(retrieve("2"), std::nullopt, "b");
  service_->waitIdle(0.3);
  EXPECT_EQ(service_->task(queued->task.id)->state, TaskState::kQueued);
  ASSERT_TRUE(service_->reset());
  EXPECT_EQ(waitFinal(queued->task.id).state, TaskState::kSucceeded);
}

TEST_F(TaskServiceTest, ReadinessNamesTheCellsFaultAndTheDeviceThatIsNotReady) {
  ASSERT_TRUE(service_->ready());
  cell_.not_ready = "RF reader: not connected";
  auto r = service_->ready();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "RF reader: not connected");
  cell_.not_ready.clear();
  ASSERT_TRUE(service_->emergencyStop("operator pressed e-stop"));
  r = service_->ready();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message,
            "cell: emergency stop: operator pressed e-stop; release it, then POST /v1/cell/reset");
  ASSERT_TRUE(service_->reset());
  EXPECT_TRUE(service_->ready());
}

TEST_F(TaskServiceTest, SubscribersGetEveryEventInOrder) {
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::int64_t> ids;
  auto sub = service_->subscribe([&](const api::EventRecord& e) {
    std::lock_guard lock(m);
    ids.push_back(e.id);
    cv.notify_all();
  });
  runner_.setHold(false);
  ASSERT_TRUE(service_->submit(retrieve("1"), std::nullopt, "a"));
  std::unique_lock lock(m);
  EXPECT_TRUE(cv.wait_for(lock, std::chrono::seconds(10), [&] { return ids.size() >= 5; }));
  EXPECT_EQ(ids.size(), 5u);
  for (std::size_t i = 1; i < ids.size(); ++i) EXPECT_EQ(ids[i], ids[i - 1] + 1);
}

TEST_F(TaskServiceTest, AReloadRefusedByThePluginIsTheRequestsFaultNotTheDaemons) {
  // A self-test failure comes back as the plugin's kInternal; the API promises 422.
  auto bad = service_->reloadPlugin("planner", "bad_selftest.so");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(bad.error().message, "planner reload failed at self_test: wrong answer");
  EXPECT_EQ(service_->reloadPlugin("nope", "").error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace rfgrasp::daemon
