// End to end: what one client may hold of rfgraspd. Slow requests time out, connections and
// event streams are capped, the accept loop outlives running out of file descriptors, and an
// e-stop is answered while every handler thread is busy loading plugins.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
// clang-format off
#include <utility>  // before Boost.Asio, whose awaitable.hpp uses std::exchange
// clang-format on

#include <boost/asio.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/e2e/daemon_fixture.hpp"
#include "tests/e2e/raw_http.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

class LimitsE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o;
    o.api_extra =
        "limits: {header_timeout_s: 1.0, body_timeout_s: 1.0, idle_timeout_s: 1.0, "
        "max_connections: 8, max_event_subscribers: 2}";
    return o;
  }
  std::unique_ptr<tcp::socket> open(asio::io_context& io) const {
    auto s = std::make_unique<tcp::socket>(io);
    s->connect({asio::ip::make_address("127.0.0.1"),
                static_cast<unsigned short>(daemon_->endpoint().port)});
    return s;
  }
};

TEST_F(LimitsE2eTest, SlowRequestsTimeOutWith408AndIdleConnectionsClose) {
  const int port = daemon_->endpoint().port;
  // Headers that never end.
  RawReply slow = rawExchange(port, "GET /v1/cell HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ", 5.0);
  ASSERT_TRUE(slow.answered);
  EXPECT_EQ(slow.status, 408);
  EXPECT_NE(json::parse(slow.body)["detail"].get<std::string>().find("headers did not arrive"),
            std::string::npos);
  EXPECT_LT(slow.elapsed_s, 3.0);
  // A body shorter than announced.
  RawReply body = rawExchange(port,
                              "POST /v1/tasks HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                              "application/json\r\nContent-Length: 100\r\n\r\n{\"kind\"",
                              5.0);
  ASSERT_TRUE(body.answered);
  EXPECT_EQ(body.status, 408);
  // A connection that sends nothing is closed without an answer.
  RawReply idle = rawExchange(port, "", 5.0);
  EXPECT_FALSE(idle.answered);
  EXPECT_LT(idle.elapsed_s, 3.0);
  auto tasks = daemon_->get("/v1/tasks");
  ASSERT_TRUE(tasks);
  EXPECT_TRUE(json::parse(tasks->body)["tasks"].empty());
}

TEST_F(LimitsE2eTest, ConnectionsAndEventStreamsAreCappedWith503) {
  asio::io_context io;
  std::vector<std::unique_ptr<tcp::socket>> held;
  for (int i = 0; i < 8; ++i) held.push_back(open(io));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  RawReply refused = rawExchange(daemon_->endpoint().port, rawRequest("GET", "/v1/cell"), 5.0);
  ASSERT_TRUE(refused.answered);
  EXPECT_EQ(refused.status, 503);
  EXPECT_EQ(refused.headers["retry-after"], "1");
  EXPECT_NE(refused.body.find("at most 8 connections"), std::string::npos) << refused.body;
  held.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // Two event streams are served; a third is refused while they stay open.
  std::vector<std::unique_ptr<tcp::socket>> streams;
  for (int i = 0; i < 2; ++i) {
    streams.push_back(open(io));
    asio::write(*streams.back(),
                asio::buffer(rawRequest("GET", "/v1/events", "", {{"Connection", "keep-alive"}})));
    char first[12];
    asio::read(*streams.back(), asio::buffer(first));
    EXPECT_EQ(std::string(first, 12), "HTTP/1.1 200");
  }
  RawReply third = rawExchange(daemon_->endpoint().port, rawRequest("GET", "/v1/events"), 5.0);
  ASSERT_TRUE(third.answered);
  EXPECT_EQ(third.status, 503);
  auto health = daemon_->get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(json::parse(health->body)["listener"]["event_streams"], 2) << health->body;
}

TEST_F(DaemonE2eTest, TheAcceptLoopOutlivesRunningOutOfFileDescriptors) {
  const pid_t pid = daemon_->pid();
  const auto fds =
      std::distance(std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd"),
                    std::filesystem::directory_iterator());
  rlimit before{};
  ASSERT_EQ(::prlimit(pid, RLIMIT_NOFILE, nullptr, &before), 0);
  // Room for a few connections more than it holds now.
  rlimit tight = before;
  tight.rlim_cur = static_cast<rlim_t>(fds + 6);
  ASSERT_EQ(::prlimit(pid, RLIMIT_NOFILE, &tight, nullptr), 0);
  asio::io_context io;
  tcp::socket probe(io);  // accepted before the limit is reached: asks /healthz later
  probe.connect(
      {asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(daemon_->endpoint().port)});
  std::vector<std::unique_ptr<tcp::socket>> held;
  for (int i = 0; i < 12; ++i) {
    held.push_back(std::make_unique<tcp::socket>(io));
    held.back()->connect({asio::ip::make_address("127.0.0.1"),
                          static_cast<unsigned short>(daemon_->endpoint().port)});
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  asio::write(probe, asio::buffer(rawRequest("GET", "/healthz")));
  std::string answer;
  boost::system::error_code ec;
  asio::read(probe, asio::dynamic_buffer(answer), ec);  // until the server closes
  EXPECT_NE(answer.find("503"), std::string::npos) << answer;
  EXPECT_NE(answer.find("cannot accept connections"), std::string::npos) << answer;
  // Descriptors come back: the loop accepts again by itself.
  held.clear();
  ASSERT_EQ(::prlimit(pid, RLIMIT_NOFILE, &before, nullptr), 0);
  json health;
  for (int i = 0; i < 50; ++i) {
    auto r = daemon_->get("/healthz");
    if (r && r->status == 200) {
      health = json::parse(r->body);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(health.is_object()) << "the daemon did not accept again";
  EXPECT_TRUE(health["listener"]["accepting"].get<bool>());
  EXPECT_GT(health["listener"]["accept_errors"].get<long>(), 0);
}

TEST_F(DaemonE2eTest, AReplayPagesThroughMoreThanAThousandMissedEventsWithNoGap) {
  ASSERT_EQ(daemon_->post("/v1/cell/estop")->status, 200);  // the queue is held: nothing runs
  for (int i = 0; i < 600; ++i) {
    const std::string id = daemon_->submit({{"kind", "inventory"}});
    ASSERT_FALSE(id.empty());
    ASSERT_EQ(daemon_->post("/v1/tasks/" + id + "/cancel")->status, 200);
  }
  std::vector<long long> ids;
  long long newest = 0;
  auto r = client::readEvents(daemon_->endpoint(), 1, [&](const client::Event& e) {
    if (e.type == "snapshot") {
      newest = json::parse(e.data)["last_event_id"].get<long long>();
      return true;
    }
    ids.push_back(std::stoll(e.id));
    return ids.back() < newest;
  });
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_GT(newest, 1200);
  ASSERT_EQ(ids.size(), static_cast<std::size_t>(newest - 1));
  for (std::size_t i = 0; i < ids.size(); ++i) {
    ASSERT_EQ(ids[i], static_cast<long long>(i) + 2) << "a gap after id " << (i ? ids[i - 1] : 1);
  }
}

// The e-stop's own path: answered while both handler threads are loading plugins.
TEST_F(DaemonE2eTest, AnEstopIsAnsweredWhileTheHandlersAreBusyReloading) {
  std::atomic<bool> stop{false};
  std::atomic<int> reloads{0};
  std::vector<std::thread> loaders;
  for (int i = 0; i < 3; ++i) {
    loaders.emplace_back([&] {
      while (!stop) {
        auto r = daemon_->post("/v1/plugins/grasp_policy/reload");
        if (r && r->status == 200) ++reloads;
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<double> latency_ms;
  for (int i = 0; i < 40; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = daemon_->post("/v1/cell/estop", R"({"reason": "latency probe"})");
    latency_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << r->body;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stop = true;
  for (auto& t : loaders) t.join();
  std::sort(latency_ms.begin(), latency_ms.end());
  const double p50 = latency_ms[latency_ms.size() / 2];
  const double p99 = latency_ms[latency_ms.size() * 99 / 100];
  std::cout << "e-stop latency while reloading (" << reloads << " reloads): p50 " << p50
            << " ms, p99 " << p99 << " ms, max " << latency_ms.back() << " ms\n";
  RecordProperty("estop_p99_ms", std::to_string(p99));
  EXPECT_GT(reloads.load(), 0);
  // Not a timing target (the bench measures that): an e-stop queued behind a reload would take
  // the reload's time, which is far longer.
  EXPECT_LT(p50, 200.0);
}

}  // namespace
}  // namespace rfgrasp::e2e
