#include "api/router.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace rfgrasp::api {
namespace {

using nlohmann::json;

// A service that keeps tasks in memory: enough to check routing, codes and auth.
class MemoryService final : public Service {
 public:
  Expected<SubmitResult> submit(const engine::TaskSpec& spec,
                                const std::optional<std::string>& key,
                                const std::string& fp) override {
    for (const auto& t : tasks_) {
      if (key && t.idempotency_key == key) {
        if (t.request_fingerprint != fp) return fail(ErrorCode::kFailedPrecondition, "key reused");
        return SubmitResult{t, false};
      }
    }
    TaskRecord t;
    t.id = "t-" + std::to_string(tasks_.size() + 1);
    t.spec = spec;
    t.idempotency_key = key;
    t.request_fingerprint = fp;
    tasks_.push_back(t);
    return SubmitResult{t, true};
  }
  Expected<TaskRecord> task(const std::string& id) override {
    for (const auto& t : tasks_)
      if (t.id == id) return t;
    return fail(ErrorCode::kNotFound, "no task '" + id + "'");
  }
  Expected<std::vector<TaskRecord>> tasks(std::optional<engine::TaskState>, int) override {
    return tasks_;
  }
  Expected<TaskRecord> cancel(const std::string& id) override {
    auto t = task(id);
    if (!t) return t;
    return fail(ErrorCode::kFailedPrecondition, "task " + id + " already succeeded");
  }
  Expected<TaskRecord> requeue(const std::string& id) override { return task(id); }
  Expected<std::vector<engine::InventoryEntry>> tags() override { return std::vector<engine::InventoryEntry>{}; }
  Expected<CellStatus> cell() override { return CellStatus{}; }
  Expected<CellStatus> emergencyStop(const std::string& reason) override {
    last_estop = reason;
    return CellStatus{};
  }
  Expected<CellStatus> reset() override { return CellStatus{}; }
  Expected<std::vector<PluginStatus>> plugins() override { return std::vector<PluginStatus>{}; }
  Expected<std::vector<SwapView>> swaps() override { return std::vector<SwapView>{}; }
  Expected<PluginStatus> reloadPlugin(const std::string& slot, const std::string&) override {
    return PluginStatus{slot, "x", "1.0.0", "", "", true};
  }
  Expected<std::int64_t> lastEventId() override { return 0; }
  Expected<std::vector<EventRecord>> eventsAfter(std::int64_t) override {
    return std::vector<EventRecord>{};
  }
  std::unique_ptr<Subscription> subscribe(std::function<void(const EventRecord&)>) override {
    return nullptr;
  }
  bool live() override { return true; }
  Expected<void> ready() override { return {}; }
  std::string metrics() override { return "rfgrasp_up 1\n"; }
  std::vector<TaskRecord> tasks_;
  std::string last_estop;
};

HttpRequest req(const std::string& method, const std::string& target, const std::string& body = "",
                const std::string& token = "") {
  HttpRequest r{method, target, {}, body};
  if (!token.empty()) r.headers["authorization"] = "Bearer " + token;
  return r;
}

class RouterTest : public ::testing::Test {
 protected:
  MemoryService svc_;
  Router open_{svc_, Authorizer::open(), "openapi: 3.0.3\n"};
};

TEST_F(RouterTest, SubmitGetAndIdempotency) {
  auto r = req("POST", "/v1/tasks", R"({"kind": "retrieve", "epc": "3034257BF7194E4000000001"})");
  r.headers["idempotency-key"] = "k1";
  auto created = open_.handle(r);
  EXPECT_EQ(created.status, 201) << created.body;
  EXPECT_EQ(created.headers["Location"], "/v1/tasks/t-1");
  EXPECT_EQ(open_.handle(r).status, 200);  // replay
  r.body = R"({"kind": "retrieve", "epc": "3034257BF7194E4000000002"})";
  EXPECT_EQ(open_.handle(r).status, 409);
  auto got = open_.handle(req("GET", "/v1/tasks/t-1"));
  EXPECT_EQ(got.status, 200);
  EXPECT_EQ(json::parse(got.body)["spec"]["epc"], "3034257BF7194E4000000001");
  EXPECT_EQ(open_.handle(req("GET", "/v1/tasks/t-9")).status, 404);
  EXPECT_EQ(json::parse(open_.handle(req("GET", "/v1/tasks")).body)["tasks"].size(), 1u);
}

TEST_F(RouterTest, ErrorsAreProblemDocuments) {
  auto bad = open_.handle(req("POST", "/v1/tasks", R"({"kind": "retrieve"})"));
  EXPECT_EQ(bad.status, 422);
  EXPECT_EQ(bad.content_type, "application/problem+json");
  EXPECT_EQ(json::parse(bad.body)["detail"], "epc: a retrieve task needs the tag's EPC");
  EXPECT_EQ(open_.handle(req("POST", "/v1/tasks", "not json")).status, 400);
  auto wrong = open_.handle(req("DELETE", "/v1/tasks"));
  EXPECT_EQ(wrong.status, 405);
  EXPECT_EQ(wrong.headers["Allow"], "GET, POST");
  EXPECT_EQ(open_.handle(req("GET", "/v2/nothing")).status, 404);
  EXPECT_EQ(open_.handle(req("GET", "/v1/tasks?state=bogus")).status, 400);
  EXPECT_EQ(open_.handle(req("GET", "/v1/tasks?limit=0")).status, 400);
  open_.handle(req("POST", "/v1/tasks", R"({"kind": "inventory"})"));
  auto finished = open_.handle(req("POST", "/v1/tasks/t-1/cancel"));
  EXPECT_EQ(finished.status, 409);
}

TEST_F(RouterTest, EstopReasonAndHealth) {
  EXPECT_EQ(open_.handle(req("POST", "/v1/cell/estop", R"({"reason": "hand in cell"})")).status, 200);
  EXPECT_EQ(svc_.last_estop, "hand in cell");
  EXPECT_EQ(open_.handle(req("GET", "/healthz")).status, 200);
  EXPECT_EQ(open_.handle(req("GET", "/readyz")).status, 200);
  auto m = open_.handle(req("GET", "/metrics"));
  EXPECT_EQ(m.content_type, "text/plain; version=0.0.4");
  EXPECT_EQ(open_.handle(req("GET", "/v1/openapi.yaml")).body, "openapi: 3.0.3\n");
}

TEST_F(RouterTest, RolesGateTheRoutes) {
  auto auth = Authorizer::fromYaml(R"(
tokens:
  - {name: dash, token: "viewer-token-1", role: viewer}
  - {name: wms, token: "operator-token-1", role: operator}
  - {name: ops, token: "admin-token-1", role: admin}
)", "auth.yaml");
  ASSERT_TRUE(auth);
  Router router(svc_, *auth, "");
  const std::string body = R"({"kind": "inventory"})";
  auto anon = router.handle(req("GET", "/v1/tasks"));
  EXPECT_EQ(anon.status, 401);
  EXPECT_EQ(anon.headers["WWW-Authenticate"], "Bearer realm=\"rfgraspd\"");
  EXPECT_EQ(router.handle(req("GET", "/v1/tasks", "", "viewer-token-1")).status, 200);
  auto forbidden = router.handle(req("POST", "/v1/tasks", body, "viewer-token-1"));
  EXPECT_EQ(forbidden.status, 403);
  EXPECT_EQ(json::parse(forbidden.body)["detail"], "'dash' has role viewer; this needs role operator");
  EXPECT_EQ(router.handle(req("POST", "/v1/tasks", body, "operator-token-1")).status, 201);
  EXPECT_EQ(router.handle(req("POST", "/v1/plugins/planner/reload", "", "operator-token-1")).status, 403);
  EXPECT_EQ(router.handle(req("POST", "/v1/plugins/planner/reload", "", "admin-token-1")).status, 200);
  EXPECT_EQ(router.handle(req("GET", "/healthz")).status, 200);  // probes need no token
}

TEST(SplitTargetTest, DecodesQuery) {
  auto [path, q] = splitTarget("/v1/tasks?state=queued&limit=5&x=a%20b");
  EXPECT_EQ(path, "/v1/tasks");
  EXPECT_EQ(q["state"], "queued");
  EXPECT_EQ(q["limit"], "5");
  EXPECT_EQ(q["x"], "a b");
}

}  // namespace
}  // namespace rfgrasp::api
