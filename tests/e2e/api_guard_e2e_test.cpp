// End to end: what the HTTP layer refuses before a request reaches the cell: callers without a
// valid token or with too weak a role (auth file), and bodies over the size limit.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/e2e/daemon_fixture.hpp"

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
  auto stream = client::readEvents(daemon_->endpoint(), 0, [](const client::Event&) { return false; });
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
