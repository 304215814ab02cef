// End to end: start rfgraspd on the simulated cell and talk to it over HTTP as a client would.
#include <gtest/gtest.h>
#include <signal.h>

#include <Eigen/Core>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "plugins/sdk/plugin_abi.hpp"
#include "tests/e2e/daemon_fixture.hpp"
#include "tests/e2e/task_suite.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;

TEST_F(DaemonE2eTest, InventoryLocatesTheTagsOfTheScene) {
  auto cell = daemon_->get("/v1/cell");
  ASSERT_TRUE(cell);
  EXPECT_EQ(json::parse(cell->body)["mode"], "idle");
  EXPECT_EQ(json::parse(cell->body)["hardware"], "sim");
  expectInventoryOfOpenBlock(*daemon_);
}

TEST_F(DaemonE2eTest, BadRequestsAndFinishedTasksGetProblems) {
  auto bad = daemon_->post("/v1/tasks", R"({"kind": "retrieve", "epc": "xyz"})");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 422);
  EXPECT_EQ(bad->headers["content-type"], "application/problem+json");
  EXPECT_NE(json::parse(bad->body)["detail"].get<std::string>().find("24 hexadecimal digits"),
            std::string::npos);
  EXPECT_EQ(daemon_->get("/v1/tasks/t-404")->status, 404);
  // Idempotency: the same key and body give the same task.
  const std::string body = R"({"kind": "inventory"})";
  auto a = daemon_->post("/v1/tasks", body, {{"Idempotency-Key", "wms-order-1"}});
  auto b = daemon_->post("/v1/tasks", body, {{"Idempotency-Key", "wms-order-1"}});
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->status, 201);
  EXPECT_EQ(b->status, 200);
  const std::string id = json::parse(a->body)["id"];
  EXPECT_EQ(json::parse(b->body)["id"], id);
  daemon_->waitTask(id, 60, finished);
  auto again = daemon_->post("/v1/tasks/" + id + "/cancel");
  EXPECT_EQ(again->status, 409);
  EXPECT_NE(json::parse(again->body)["detail"].get<std::string>().find("already succeeded"),
            std::string::npos);
  // A tag that is not in the cell fails the task with a reason, not a crash.
  auto missing =
      daemon_->post("/v1/tasks", R"({"kind": "retrieve", "epc": "3034257BF400B78000000FFF"})");
  const json m = daemon_->waitTask(json::parse(missing->body)["id"], 120, finished);
  EXPECT_EQ(m["state"], "failed");
  EXPECT_NE(m.value("failure_reason", "").find("not seen"), std::string::npos) << m.dump(2);
}

TEST_F(DaemonE2eTest, EventStreamStartsWithASnapshotAndCarriesTaskEvents) {
  EventRecorder recorder(*daemon_, 60);
  auto created = daemon_->post("/v1/tasks", R"({"kind": "inventory"})");
  ASSERT_TRUE(created);
  const std::vector<client::Event> events = recorder.finish();
  ASSERT_GE(events.size(), 3u);
  EXPECT_EQ(events.front().type, "snapshot");
  EXPECT_TRUE(json::parse(events.front().data).contains("cell"));
  std::vector<std::string> types;
  long long last = 0;
  for (std::size_t i = 1; i < events.size(); ++i) {
    types.push_back(events[i].type);
    const long long id = std::stoll(events[i].id);
    EXPECT_GT(id, last);
    last = id;
  }
  EXPECT_EQ(types.front(), "task.created");
  EXPECT_EQ(types.back(), "task.finished");
  // Resuming after the first event replays the rest.
  std::vector<client::Event> replay;
  client::readEvents(daemon_->endpoint(), std::stoll(events[1].id), [&](const client::Event& e) {
    replay.push_back(e);
    return e.type != "task.finished";
  });
  ASSERT_EQ(replay.size(), events.size() - 1);  // snapshot + everything after events[1]
  EXPECT_EQ(replay[1].id, events[2].id);
}

TEST_F(DaemonE2eTest, WrongAbiPluginIsRefusedAndTheOldOneKept) {
  auto before = json::parse(daemon_->get("/v1/plugins")->body);
  auto r = daemon_->post(
      "/v1/plugins/planner/reload",
      json{{"path", std::string(RFGRASP_PLUGIN_DIR) + "/libtest_plugin_wrong_abi.so"}}.dump());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  const std::string detail = json::parse(r->body)["detail"];
  EXPECT_NE(detail.find("but this host speaks ABI " + std::to_string(RFGRASP_PLUGIN_ABI_VERSION)),
            std::string::npos)
      << detail;
  EXPECT_NE(detail.find("keeping planner_rf_gbsp 1.0.0"), std::string::npos) << detail;
  auto after = json::parse(daemon_->get("/v1/plugins")->body);
  EXPECT_EQ(after["plugins"][0], before["plugins"][0]);
  EXPECT_FALSE(after["swaps"][0]["ok"].get<bool>());
  EXPECT_EQ(after["swaps"][0]["stage"], "open");
  // A good reload swaps and is recorded.
  auto ok = daemon_->post("/v1/plugins/planner/reload");
  EXPECT_EQ(ok->status, 200) << ok->body;
}

TEST_F(DaemonE2eTest, EstopAndResetOverTheApi) {
  auto s = daemon_->post("/v1/cell/estop", R"({"reason": "person in the cell"})");
  ASSERT_TRUE(s);
  EXPECT_EQ(json::parse(s->body)["mode"], "estop");
  auto queued = daemon_->post("/v1/tasks", R"({"kind": "inventory"})");
  const std::string id = json::parse(queued->body)["id"];
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_EQ(json::parse(daemon_->get("/v1/tasks/" + id)->body)["state"], "queued");
  auto reset = daemon_->post("/v1/cell/reset");
  ASSERT_EQ(reset->status, 200) << reset->body;
  // The queued task may already have started by the time the answer is written.
  const std::string mode = json::parse(reset->body)["mode"];
  EXPECT_TRUE(mode == "idle" || mode == "busy") << mode;
  EXPECT_FALSE(json::parse(reset->body).contains("fault")) << reset->body;
  EXPECT_EQ(daemon_->waitTask(id, 60, finished)["state"], "succeeded");
  auto metrics = daemon_->get("/metrics");
  EXPECT_NE(metrics->body.find("rfgrasp_tasks_finished_total{state=\"succeeded\"} 1"),
            std::string::npos);
}

TEST_F(DaemonE2eTest, SigtermInterruptsTheRunningTaskAndItSurvivesARestart) {
  auto created = daemon_->post("/v1/tasks", json{{"kind", "retrieve"}, {"epc", kTargetEpc}}.dump());
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const std::string id = json::parse(created->body)["id"];
  const json running = daemon_->waitTask(
      id, 120, [](const json& t) { return t["state"] != "queued" && t["phase"] != "localizing"; });
  ASSERT_EQ(running["state"], "running") << running.dump(2);
  EXPECT_EQ(daemon_->stop(SIGTERM), 0);
  ASSERT_TRUE(daemon_->start()) << daemon_->log();
  const json t = json::parse(daemon_->get("/v1/tasks/" + id)->body);
  EXPECT_EQ(t["state"], "interrupted");
  EXPECT_NE(t.value("failure_reason", "").find("SIGTERM"), std::string::npos) << t.dump(2);
  auto requeued = daemon_->post("/v1/tasks/" + id + "/requeue");
  ASSERT_EQ(requeued->status, 201) << requeued->body;
  const std::string id2 = json::parse(requeued->body)["id"];
  EXPECT_NE(id2, id);
  auto cancel = daemon_->post("/v1/tasks/" + id2 + "/cancel");
  EXPECT_EQ(cancel->status, 200);
  EXPECT_EQ(daemon_->waitTask(id2, 120, finished)["state"], "canceled");
}

}  // namespace
}  // namespace rfgrasp::e2e
