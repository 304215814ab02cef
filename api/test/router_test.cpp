#include "api/router.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/test/memory_service.hpp"

namespace rfgrasp::api {
namespace {

using nlohmann::json;
using testing::MemoryService;

HttpRequest req(const std::string& method, const std::string& target, const std::string& body = "",
                const std::string& token = "") {
  HttpRequest r{method, target, {{"host", "127.0.0.1:8080"}}, body};
  if (!body.empty()) r.headers["content-type"] = "application/json";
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
  EXPECT_EQ(open_.handle(req("POST", "/v1/cell/estop", R"({"reason": "hand in cell"})")).status,
            200);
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
)",
                                   "auth.yaml");
  ASSERT_TRUE(auth);
  Router router(svc_, *auth, "");
  const std::string body = R"({"kind": "inventory"})";
  auto anon = router.handle(req("GET", "/v1/tasks"));
  EXPECT_EQ(anon.status, 401);
  EXPECT_EQ(anon.headers["WWW-Authenticate"], "Bearer realm=\"rfgraspd\"");
  EXPECT_EQ(router.handle(req("GET", "/v1/tasks", "", "viewer-token-1")).status, 200);
  auto forbidden = router.handle(req("POST", "/v1/tasks", body, "viewer-token-1"));
  EXPECT_EQ(forbidden.status, 403);
  EXPECT_EQ(json::parse(forbidden.body)["detail"],
            "'dash' has role viewer; this needs role operator");
  EXPECT_EQ(router.handle(req("POST", "/v1/tasks", body, "operator-token-1")).status, 201);
  EXPECT_EQ(router.handle(req("POST", "/v1/plugins/planner/reload", "", "operator-token-1")).status,
            403);
  EXPECT_EQ(router.handle(req("POST", "/v1/plugins/planner/reload", "", "admin-token-1")).status,
            200);
  EXPECT_EQ(router.handle(req("GET", "/healthz")).status, 200);  // probes need no token
}

TEST_F(RouterTest, BytesThatAreNotTextAreRefusedNeverThrownOn) {
  for (const std::string& target :
       {std::string("/\xff"), std::string("/v1/tasks/\x80\xff"), std::string("/v1/tasks?state=%FF"),
        std::string("/v1/tasks?state=\xc3"), std::string("/v1/tasks?limit=%FF"),
        std::string("/v1/plugins/\xff/reload"), std::string("/v1/tasks/t-1\x00/cancel", 21)}) {
    for (const char* method : {"GET", "POST", "\xff"}) {
      auto r = open_.handle(req(method, target));
      EXPECT_GE(r.status, 400) << target;
      EXPECT_LT(r.status, 500) << target;
      EXPECT_TRUE(json::accept(r.body)) << r.body;
    }
  }
  auto keyed = req("POST", "/v1/tasks", R"({"kind": "inventory"})");
  keyed.headers["idempotency-key"] = "order-\xff";
  EXPECT_EQ(open_.handle(keyed).status, 400);
  keyed.headers["idempotency-key"] = "";
  EXPECT_EQ(open_.handle(keyed).status, 400);
  EXPECT_TRUE(svc_.tasks_.empty());  // nothing refused was stored
}

TEST_F(RouterTest, NumbersOutOfRangeAre422NamingTheFieldAndTheRange) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"kind": "inventory", "priority": 2147483648})",
       "priority: expected an integer in [-1000, 1000] (higher runs first)"},
      {R"({"kind": "inventory", "priority": -9223372036854775809})",
       "priority: expected an integer in [-1000, 1000] (higher runs first)"},
      {R"({"kind": "inventory", "priority": 18446744073709551615})",
       "priority: expected an integer in [-1000, 1000] (higher runs first)"},
      {R"({"kind": "inventory", "priority": 1.5})",
       "priority: expected an integer in [-1000, 1000] (higher runs first)"},
      {R"({"kind": "inventory", "max_grasp_attempts": 4294967297})",
       "max_grasp_attempts: expected an integer in [1, 100]"},
      {R"({"kind": "inventory", "max_grasp_attempts": 0})",
       "max_grasp_attempts: expected an integer in [1, 100]"},
      {R"({"kind": "inventory", "max_exploration_m": 1e300})",
       "max_exploration_m: expected (0, 100] m, got 1e+300"},
  };
  for (const auto& [body, message] : cases) {
    auto r = open_.handle(req("POST", "/v1/tasks", body));
    EXPECT_EQ(r.status, 422) << body;
    EXPECT_EQ(json::parse(r.body)["detail"], message) << body;
  }
  EXPECT_EQ(
      open_.handle(req("POST", "/v1/tasks", R"({"kind": "inventory", "priority": -1000})")).status,
      201);
  auto epc = open_.handle(req(
      "POST", "/v1/tasks", R"({"kind": "retrieve", "epc": ")" + std::string(100000, 'A') + "\"}"));
  EXPECT_EQ(epc.status, 422);  // a long value is refused without being matched or echoed whole
  EXPECT_LT(epc.body.size(), 400u);
}

TEST_F(RouterTest, EstopStopsTheCellWhateverItsBody) {
  for (const char* body : {"not json", "[1, 2]", "\xff\xfe", "{\"reason\": 5}", ""}) {
    svc_.last_estop.clear();
    auto r = open_.handle(req("POST", "/v1/cell/estop", body));
    EXPECT_EQ(r.status, 200) << body;
    EXPECT_EQ(svc_.last_estop, "e-stop requested over the API") << body;
  }
  auto typed = req("POST", "/v1/cell/estop", "stop!");
  typed.headers["content-type"] = "text/plain";
  EXPECT_EQ(open_.handle(typed).status, 200);
}

// A service whose every call throws, as a bug in a handler would.
class ThrowingService final : public Service {
 public:
  [[noreturn]] static void boom() { throw std::runtime_error("bug"); }
  Expected<SubmitResult> submit(const engine::TaskSpec&, const std::optional<std::string>&,
                                const std::string&) override {
    boom();
  }
  Expected<TaskRecord> task(const std::string&) override { boom(); }
  Expected<std::vector<TaskRecord>> tasks(std::optional<engine::TaskState>, int) override {
    boom();
  }
  Expected<TaskRecord> cancel(const std::string&) override { boom(); }
  Expected<SubmitResult> requeue(const std::string&) override { boom(); }
  Expected<std::vector<engine::InventoryEntry>> tags() override { boom(); }
  Expected<CellStatus> cell() override { boom(); }
  Expected<Capabilities> capabilities() override { boom(); }
  Expected<CellStatus> emergencyStop(const std::string&) override { boom(); }
  Expected<CellStatus> reset() override { boom(); }
  Expected<std::vector<PluginStatus>> plugins() override { boom(); }
  Expected<std::vector<SwapView>> swaps() override { boom(); }
  Expected<PluginStatus> reloadPlugin(const std::string&, const std::string&) override { boom(); }
  Expected<std::int64_t> lastEventId() override { boom(); }
  Expected<std::vector<EventRecord>> eventsAfter(std::int64_t, int) override { boom(); }
  Expected<std::int64_t> firstEventId() override { boom(); }
  std::unique_ptr<Subscription> subscribe(std::function<void(const EventRecord&)>) override {
    boom();
  }
  bool live() override { boom(); }
  Expected<void> ready() override { boom(); }
  std::string metrics() override { boom(); }
};

TEST(RouterFailureTest, AHandlerThatThrowsIsAnswered500) {
  ThrowingService svc;
  Router router(svc, Authorizer::open(), "");
  for (const char* target : {"/healthz", "/v1/tasks", "/v1/cell", "/v1/tags"}) {
    HttpRequest r{"GET", target, {{"host", "localhost"}}, ""};
    auto resp = router.handle(r);
    EXPECT_EQ(resp.status, 500) << target;
    EXPECT_EQ(resp.content_type, "application/problem+json");
  }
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
