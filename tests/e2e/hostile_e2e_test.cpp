// End to end: requests no well-behaved client sends, against a real rfgraspd. Each case checks
// the status (or that the connection was closed, for bytes that are not HTTP), that the daemon
// still answers /healthz afterwards, and, at the end, that nothing refused changed anything.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "tests/e2e/daemon_fixture.hpp"
#include "tests/e2e/raw_http.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;

struct Case {
  std::string name;
  std::string bytes;
  std::set<int> allowed;  ///< statuses accepted; 0: closed without an answer
  bool head = false;
};

const std::vector<std::string> kGetRoutes = {"/healthz",         "/readyz",   "/metrics",
                                             "/v1/openapi.yaml", "/v1/tasks", "/v1/tasks/t-1",
                                             "/v1/tags",         "/v1/cell",  "/v1/plugins"};
const std::vector<std::string> kPostRoutes = {"/v1/tasks", "/v1/tasks/t-1/cancel",
                                              "/v1/tasks/t-1/requeue", "/v1/cell/reset",
                                              "/v1/plugins/planner/reload"};

std::set<int> any4xx() {
  std::set<int> s;
  for (int i = 400; i < 500; ++i) s.insert(i);
  return s;
}

std::vector<Case> hostileCases() {
  std::vector<Case> cases;
  const std::set<int> refusedOrClosed = [] {
    auto s = any4xx();
    s.insert(0);
    return s;
  }();
  // Bytes that are not text in the request line.
  for (const std::string& b :
       std::vector<std::string>{"\x80", "\xc3", "\xff", std::string(1, '\0'), "\x01", "\x7f"}) {
    cases.push_back(
        {"path byte", "GET /" + b + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", refusedOrClosed});
    cases.push_back({"task id byte",
                     "GET /v1/tasks/t-" + b + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",
                     refusedOrClosed});
  }
  // Not HTTP at all.
  for (const std::string& junk : std::vector<std::string>{
           "\xff / HTTP/1.1\r\n\r\n", "G\xffT /v1/cell HTTP/1.1\r\n\r\n", "\r\n\r\n", "GET\r\n\r\n",
           "GET /v1/cell HTTP/9.9\r\nHost: x\r\n\r\n",
           "GET /v1/cell HTTP/1.1\r\nHost 127.0.0.1\r\n\r\n", std::string(64, '\0'),
           "GET /v1/cell HTTP/1.1\r\nContent-Length: -5\r\nHost: 127.0.0.1\r\n\r\n",
           "POST /v1/tasks HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: "
           "chunked\r\n\r\nzz\r\n"}) {
    cases.push_back({"not http", junk, refusedOrClosed});
  }
  // Every route with bytes that are not text in the query and in a header.
  for (const auto& route : kGetRoutes) {
    cases.push_back({"query %FF " + route,
                     rawRequest("GET", route + "?state=%FF&limit=%FF"),
                     {200, 400, 404, 503}});
    cases.push_back(
        {"query raw byte " + route, rawRequest("GET", route + "?state=\xff"), refusedOrClosed});
    cases.push_back({"header byte " + route, rawRequest("GET", route, "", {{"X-Any", "a\x80z"}}),
                     refusedOrClosed});
    for (const char* method : {"PUT", "DELETE", "PATCH"}) {
      cases.push_back({std::string(method) + " " + route, rawRequest(method, route), {405}});
    }
    cases.push_back({"HEAD " + route, rawRequest("HEAD", route), {200, 404, 503}, true});
  }
  for (const auto& route : kPostRoutes) {
    cases.push_back({"key byte " + route,
                     rawRequest("POST", route, "", {{"Idempotency-Key", "order-\xff"}}),
                     refusedOrClosed});
    cases.push_back({"text/plain " + route,
                     rawRequest("POST", route, "{}", {{"Content-Type", "text/plain"}}),
                     {415}});
    cases.push_back(
        {"form " + route,
         rawRequest("POST", route, "a=b", {{"Content-Type", "application/x-www-form-urlencoded"}}),
         {415}});
    cases.push_back({"foreign origin " + route,
                     rawRequest("POST", route, "", {{"Origin", "http://attacker.example"}}),
                     {403}});
    cases.push_back({"rebinding host " + route,
                     rawRequest("POST", route, "", {{"Host", "attacker.example:8080"}}),
                     {421}});
    cases.push_back({"no host " + route, rawRequest("POST", route, "", {{"Host", ""}}), {400}});
    cases.push_back({"GET " + route, rawRequest("GET", route), {200, 404, 405}});
  }
  // Task bodies: wrong types, out-of-range numbers, not JSON, deep, huge.
  const std::vector<std::pair<std::string, int>> bodies = {
      {"", 400},
      {"not json", 400},
      {"[]", 422},
      {"\"retrieve\"", 422},
      {"null", 422},
      {"{\"kind\": 1}", 422},
      {"{\"kind\": null}", 422},
      {"{\"kind\": \"fly\"}", 422},
      {"{\"kind\": \"retrieve\"}", 422},
      {"{\"kind\": \"retrieve\", \"epc\": 5}", 422},
      {"{\"kind\": \"retrieve\", \"epc\": \"XYZ\"}", 422},
      {"{\"kind\": \"retrieve\", \"epc\": \"" + std::string(100000, 'A') + "\"}", 422},
      {"{\"kind\": \"sort\"}", 422},
      {"{\"kind\": \"inventory\", \"priority\": \"high\"}", 422},
      {"{\"kind\": \"inventory\", \"priority\": 1.5}", 422},
      {"{\"kind\": \"inventory\", \"priority\": 2147483648}", 422},
      {"{\"kind\": \"inventory\", \"priority\": -9223372036854775809}", 422},
      {"{\"kind\": \"inventory\", \"priority\": 1e400}", 400},
      {"{\"kind\": \"inventory\", \"max_grasp_attempts\": 4294967297}", 422},
      {"{\"kind\": \"inventory\", \"max_grasp_attempts\": 0}", 422},
      {"{\"kind\": \"inventory\", \"max_exploration_m\": -1}", 422},
      {"{\"kind\": \"inventory\", \"max_exploration_m\": \"5\"}", 422},
      {"{\"kind\": \"retrieve\", \"epc\": \"3034257BF400B7800000002A\", \"place_position\": [1, "
       "2]}",
       422},
      {"{\"kind\": \"inventory\", \"bogus\": 1}", 422},
      {"{\"kind\": \"inventory\", \"bin\": \"" + std::string(1000, 'b') + "\"}", 422},
      {"{\"kind\": \"inv\xff\"}", 400},
      {"{\"kind\": \"\\ud800\"}", 400},
      {std::string(10000, '[') + std::string(10000, ']'), 422},
      {"{\"kind\": \"inventory\"", 400},
      {"{\"kind\": \"inventory\"}{}", 400},
  };
  for (const auto& [body, status] : bodies) {
    cases.push_back(
        {"task body " + body.substr(0, 40), rawRequest("POST", "/v1/tasks", body), {status}});
  }
  // Plugin files from anywhere but the plugin folder.
  for (const std::string& path : std::vector<std::string>{
           "/etc/passwd", "../../../../lib/x86_64-linux-gnu/libc.so.6", "/proc/self/exe", "..", ".",
           "sub/libplanner_rf_gbsp.so", "/nonexistent/libx.so",
           std::string(RFGRASP_PLUGIN_DIR) + "/../plugins/../../etc/hostname"}) {
    cases.push_back({"plugin path " + path,
                     rawRequest("POST", "/v1/plugins/planner/reload", json{{"path", path}}.dump()),
                     {400}});
  }
  // Headers over their limits, and event ids that are not ids.
  cases.push_back({"20 KiB of headers",
                   rawRequest("GET", "/v1/cell", "", {{"X-Pad", std::string(20000, 'x')}}),
                   {431, 0}});
  cases.push_back(
      {"8 KiB token",
       rawRequest("GET", "/v1/cell", "", {{"Authorization", "Bearer " + std::string(8192, 't')}}),
       {431}});
  for (const char* id : {"abc", "-1", "99999999999999999999", "1.5", "\xff"}) {
    cases.push_back({std::string("Last-Event-ID ") + id,
                     rawRequest("GET", "/v1/events", "", {{"Last-Event-ID", id}}),
                     {400}});
  }
  return cases;
}

TEST_F(DaemonE2eTest, EveryHostileRequestIsRefusedAndTheDaemonServesOn) {
  const auto cases = hostileCases();
  ASSERT_GE(cases.size(), 150u);
  int answered = 0;
  for (const auto& c : cases) {
    RawReply r = rawExchange(daemon_->endpoint().port, c.bytes, 12.0, c.head);
    const int got = r.answered ? r.status : 0;
    EXPECT_TRUE(c.allowed.count(got)) << c.name << ": answered " << got << " " << r.body;
    if (r.answered) {
      ++answered;
      if (got >= 400 && !c.head) {
        EXPECT_EQ(r.headers["content-type"], "application/problem+json") << c.name;
        EXPECT_TRUE(json::accept(r.body)) << c.name << ": " << r.body;
      }
      if (c.head) {
        EXPECT_TRUE(r.body.empty()) << c.name;
      }
    }
    auto health = daemon_->get("/healthz");
    ASSERT_TRUE(health) << "after " << c.name << ": " << health.error().message;
    ASSERT_EQ(health->status, 200) << "after " << c.name;
  }
  std::cout << "hostile cases: " << cases.size() << " sent, " << answered << " answered, "
            << cases.size() - static_cast<std::size_t>(answered) << " closed, 0 crashes\n";
  // Nothing refused had an effect: no task, no swap, the cell idle.
  auto tasks = daemon_->get("/v1/tasks");
  ASSERT_TRUE(tasks);
  EXPECT_TRUE(json::parse(tasks->body)["tasks"].empty()) << tasks->body;
  const json plugins = json::parse(daemon_->get("/v1/plugins")->body);
  for (const auto& s : plugins["swaps"]) EXPECT_TRUE(s["ok"].get<bool>()) << s.dump();
  EXPECT_EQ(json::parse(daemon_->get("/v1/cell")->body)["mode"], "idle");
  // HEAD gives the GET's length without the body.
  RawReply head = rawExchange(daemon_->endpoint().port, rawRequest("HEAD", "/v1/cell"), 5.0, true);
  ASSERT_TRUE(head.answered);
  EXPECT_EQ(head.status, 200);
  EXPECT_GT(std::stoul(head.headers["content-length"]), 10u);
  EXPECT_TRUE(head.body.empty());
}

TEST_F(DaemonE2eTest, EstopStopsTheCellWhateverItsBodyAndTheLatchOutlivesKill9) {
  const RawReply r = rawExchange(
      daemon_->endpoint().port,
      rawRequest("POST", "/v1/cell/estop", "STOP\xff", {{"Content-Type", "text/plain"}}));
  ASSERT_TRUE(r.answered);
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["mode"], "estop");
  const std::string held = daemon_->submit({{"kind", "inventory"}});
  ASSERT_FALSE(held.empty());
  // A crash and a restart (as a watchdog would): the cell comes back stopped, the task held.
  EXPECT_EQ(daemon_->stop(SIGKILL), 128 + SIGKILL);
  ASSERT_TRUE(daemon_->start()) << daemon_->log();
  const json cell = json::parse(daemon_->get("/v1/cell")->body);
  EXPECT_EQ(cell["mode"], "estop") << cell.dump();
  EXPECT_EQ(cell["fault"], "emergency stop: e-stop requested over the API") << cell.dump();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(json::parse(daemon_->get("/v1/tasks/" + held)->body)["state"], "queued");
  auto reset = daemon_->post("/v1/cell/reset");
  ASSERT_TRUE(reset);
  EXPECT_EQ(reset->status, 200) << reset->body;
  const json t = daemon_->waitTask(held, 240, finished);
  EXPECT_EQ(t.value("state", ""), "succeeded") << t.dump(2);
}

TEST_F(DaemonE2eTest, Kill9AtTwentyMomentsLosesNoTaskAndKeepsTheLatch) {
  // 20 rounds: tasks run, the daemon is killed at a different moment each round, and comes
  // back on the same journal. The phases the kills met are printed.
  std::vector<std::string> ids;
  std::map<std::string, int> killed_in;
  int latched_rounds = 0;
  for (int round = 0; round < 20; ++round) {
    if (round % 4 == 0) {
      ids.push_back(daemon_->submit({{"kind", "retrieve"}, {"epc", kTargetEpc}}));
      ids.push_back(daemon_->submit({{"kind", "inventory"}}));
    }
    const bool estop = round % 5 == 4;
    if (estop) {
      ASSERT_EQ(daemon_->post("/v1/cell/estop")->status, 200);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(150 + 137 * (round % 7)));
    const json running = json::parse(daemon_->get("/v1/tasks?state=running")->body)["tasks"];
    ++killed_in[running.empty() ? "idle" : running[0]["phase"].get<std::string>()];
    ASSERT_EQ(daemon_->stop(SIGKILL), 128 + SIGKILL);
    ASSERT_TRUE(daemon_->start()) << "round " << round << "\n" << daemon_->log();
    // Every task is there, none left running: a task cut off is interrupted, and requeued.
    const json tasks = json::parse(daemon_->get("/v1/tasks?limit=1000")->body)["tasks"];
    std::set<std::string> present;
    for (const auto& t : tasks) {
      present.insert(t["id"].get<std::string>());
      EXPECT_NE(t["state"], "running") << "round " << round << ": " << t.dump();
      if (t["state"] == "interrupted") {
        auto again = daemon_->post("/v1/tasks/" + t["id"].get<std::string>() + "/requeue");
        ASSERT_TRUE(again);
        EXPECT_TRUE(again->status == 201 || again->status == 200) << again->body;
      }
    }
    for (const auto& id : ids) EXPECT_TRUE(present.count(id)) << "round " << round << ": " << id;
    const json cell = json::parse(daemon_->get("/v1/cell")->body);
    if (estop) {
      ++latched_rounds;
      EXPECT_EQ(cell["mode"], "estop") << "round " << round << ": " << cell.dump();
      ASSERT_EQ(daemon_->post("/v1/cell/reset")->status, 200);
    } else {
      EXPECT_NE(cell["mode"], "estop") << "round " << round << ": " << cell.dump();
    }
  }
  EXPECT_EQ(latched_rounds, 4);
  std::cout << "kill -9 met:";
  for (const auto& [phase, n] : killed_in) std::cout << " " << phase << " " << n;
  std::cout << "\n";
}

TEST_F(DaemonE2eTest, ASecondDaemonOnTheSameDataDirExitsNamingTheFirst) {
  Daemon second(dir_, freePort(), cellOptions());
  EXPECT_FALSE(second.start());
  EXPECT_EQ(second.exitStatus(), 2);
  EXPECT_NE(second.log().find("is in use by another rfgraspd (pid " +
                              std::to_string(daemon_->pid()) + ")"),
            std::string::npos)
      << second.log();
  auto health = daemon_->get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

class OpenOnAllInterfacesE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o;
    o.listen_host = "0.0.0.0";
    return o;
  }
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / "rfgrasp-e2e-open-all";
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    daemon_ = std::make_unique<Daemon>(dir_, freePort(), cellOptions());
  }
};

TEST_F(OpenOnAllInterfacesE2eTest, WithoutAuthOnlyLoopbackIsServed) {
  EXPECT_FALSE(daemon_->start());
  EXPECT_EQ(daemon_->exitStatus(), 2);
  EXPECT_NE(daemon_->log().find("without --auth the API serves loopback only, but api.listen is"),
            std::string::npos)
      << daemon_->log();
}

}  // namespace
}  // namespace rfgrasp::e2e
