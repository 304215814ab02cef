// End to end: what the HTTP layer refuses before a request reaches the cell: callers without a
// valid token or with too weak a role (auth file), and bodies over the size limit.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/e2e/daemon_fixture.hpp"
#include "tests/e2e/raw_http.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;

constexpr const char* kViewerToken = "e2e-viewer-token-0001";
constexpr const char* kOperatorToken = "e2e-operator-token-0001";
constexpr const char* kAdminToken = "e2e-admin-token-0001";

class AuthE2eTest : public DaemonE2eTest {
 protected:
  void prepare() override {
    std::ofstream f(dir_ / "auth.yaml");
    f << "tokens:\n"
      << "  - {name: dashboard, token: \"" << kViewerToken << "\", role: viewer}\n"
      << "  - {name: wms, token: \"" << kOperatorToken << "\", role: operator}\n"
      << "  - {name: integrator, token: \"" << kAdminToken << "\", role: admin}\n";
  }
  CellOptions cellOptions() const override {
    CellOptions o;
    o.auth_file = (dir_ / "auth.yaml").string();
    return o;
  }
  /// Expects a problem+json answer with `status` whose detail contains `detail_part`.
  static void expectProblem(const Expected<client::Response>& r, int status,
                            const std::string& detail_part) {
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->headers.at("content-type"), "application/problem+json");
    const json p = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(p.is_object()) << r->body;
    EXPECT_EQ(p.value("status", 0), status) << r->body;
    EXPECT_NE(p.value("detail", "").find(detail_part), std::string::npos) << r->body;
  }
};

TEST_F(AuthE2eTest, RequestsWithoutAValidTokenOrRoleAreRefused) {
  // No token, and a wrong one: 401 with a challenge.
  auto anon = daemon_->get("/v1/tasks");
  expectProblem(anon, 401, "Authorization: Bearer <token>");
  EXPECT_EQ(anon->headers["www-authenticate"], "Bearer realm=\"rfgraspd\"");
  daemon_->setToken("not-a-token");
  expectProblem(daemon_->post("/v1/tasks", R"({"kind": "inventory"})"), 401, "Bearer");
  // The event stream is guarded too.
  auto stream =
      client::readEvents(daemon_->endpoint(), 0, [](const client::Event&) { return false; });
  ASSERT_FALSE(stream);
  EXPECT_NE(stream.error().message.find("401"), std::string::npos) << stream.error().message;
  // A viewer reads but does not queue; an operator queues but does not reload plugins.
  daemon_->setToken(kViewerToken);
  auto cell = daemon_->get("/v1/cell");
  ASSERT_TRUE(cell);
  EXPECT_EQ(cell->status, 200) << cell->body;
  expectProblem(daemon_->post("/v1/tasks", R"({"kind": "inventory"})"), 403,
                "'dashboard' has role viewer; this needs role operator");
  daemon_->setToken(kOperatorToken);
  expectProblem(daemon_->post("/v1/plugins/planner/reload"), 403,
                "'wms' has role operator; this needs role admin");
  const std::string id = daemon_->submit({{"kind", "inventory"}});
  EXPECT_FALSE(id.empty());
  daemon_->setToken(kAdminToken);
  auto reload = daemon_->post("/v1/plugins/planner/reload");
  ASSERT_TRUE(reload);
  EXPECT_EQ(reload->status, 200) << reload->body;
  // Nothing refused was queued: the operator's task is the only one.
  daemon_->setToken(kViewerToken);
  auto tasks = daemon_->get("/v1/tasks");
  ASSERT_TRUE(tasks);
  ASSERT_EQ(tasks->status, 200) << tasks->body;
  const json list = json::parse(tasks->body)["tasks"];
  ASSERT_EQ(list.size(), 1u) << list.dump(2);
  EXPECT_EQ(list[0]["id"], id);
  // Liveness stays open for the supervisor.
  daemon_->setToken("");
  auto health = daemon_->get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

TEST_F(AuthE2eTest, EveryRouteByEveryRole) {
  // The role a route needs (-1: none), and what it answers once let in.
  struct Route {
    const char* method;
    const char* target;
    const char* body;
    int needs;
    int status;
  };
  const std::vector<Route> routes = {
      {"GET", "/healthz", "", -1, 200},
      {"GET", "/readyz", "", -1, 200},
      {"GET", "/metrics", "", -1, 200},
      {"GET", "/v1/openapi.yaml", "", -1, 200},
      {"GET", "/", "", -1, 200},  // the dashboard's page and files are public
      {"GET", "/dashboard/app.js", "", -1, 200},
      {"GET", "/v1/camera/latest.jpg", "", 0, 404},  // what the page calls is not
      {"GET", "/v1/tasks", "", 0, 200},
      {"GET", "/v1/tasks/t-404", "", 0, 404},
      {"GET", "/v1/tags", "", 0, 404},
      {"GET", "/v1/cell", "", 0, 200},
      {"GET", "/v1/plugins", "", 0, 200},
      {"HEAD", "/v1/cell", "", 0, 200},
      {"GET", "/v1/events", "", 0, 200},
      {"POST", "/v1/tasks", R"({"kind": "bogus"})", 1, 422},
      {"POST", "/v1/tasks/t-404/cancel", "", 1, 404},
      {"POST", "/v1/tasks/t-404/requeue", "", 1, 404},
      {"POST", "/v1/cell/estop", "", 1, 200},
      {"POST", "/v1/cell/reset", "", 1, 200},
      {"POST", "/v1/plugins/no_slot/reload", "", 2, 404},
  };
  const std::vector<std::pair<std::string, int>> callers = {
      {"", -1},
      {"Bearer not-a-token-at-all", -1},
      {std::string("Bearer ") + kViewerToken, 0},
      {std::string("bearer  ") + kOperatorToken, 1},
      {std::string("BEARER ") + kAdminToken, 2}};
  int cases = 0;
  for (const auto& r : routes) {
    for (const auto& [authorization, role] : callers) {
      std::map<std::string, std::string> headers;
      if (!authorization.empty()) headers["Authorization"] = authorization;
      const bool head = std::string(r.method) == "HEAD";
      const bool stream = std::string(r.target) == "/v1/events";
      const RawReply reply =
          rawExchange(daemon_->endpoint().port, rawRequest(r.method, r.target, r.body, headers),
                      stream ? 1.0 : 10.0, head);
      const int expected = r.needs < 0 || role >= r.needs ? r.status : role < 0 ? 401 : 403;
      ASSERT_TRUE(reply.answered) << r.method << " " << r.target << " as " << authorization;
      EXPECT_EQ(reply.status, expected)
          << r.method << " " << r.target << " as '" << authorization << "': " << reply.body;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 100);
  // Nothing refused had an effect: no task was made, no plugin swapped.
  daemon_->setToken(kViewerToken);
  EXPECT_TRUE(json::parse(daemon_->get("/v1/tasks")->body)["tasks"].empty());
  EXPECT_TRUE(json::parse(daemon_->get("/v1/plugins")->body)["swaps"].size() == 2u);
}

TEST_F(DaemonE2eTest, OversizedBodyIsRefusedWith413AndTheDaemonServesOn) {
  // A task request announced at 2 MiB, past the 1 MiB limit. The server answers from the
  // Content-Length and closes without reading the body, so only its start is sent: a client
  // still writing the whole body may see the connection reset before it reads the answer.
  namespace beast = boost::beast;
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  stream.connect({boost::asio::ip::make_address("127.0.0.1"),
                  static_cast<unsigned short>(daemon_->endpoint().port)});
  const std::string head =
      "POST /v1/tasks HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
      "Content-Length: 2097152\r\n\r\n{\"kind\": \"inventory\", \"pad\": \"xxxx";
  boost::asio::write(stream, boost::asio::buffer(head));
  beast::flat_buffer buffer;
  beast::http::response<beast::http::string_body> res;
  beast::error_code ec;
  beast::http::read(stream, buffer, res, ec);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(res.result_int(), 413u) << res.body();
  EXPECT_EQ(res[beast::http::field::content_type], "application/problem+json");
  EXPECT_NE(json::parse(res.body()).value("detail", "").find("limited to 1048576 bytes"),
            std::string::npos)
      << res.body();
  auto tasks = daemon_->get("/v1/tasks");
  ASSERT_TRUE(tasks);
  EXPECT_EQ(json::parse(tasks->body)["tasks"].size(), 0u) << tasks->body;
  auto health = daemon_->get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

}  // namespace
}  // namespace rfgrasp::e2e
