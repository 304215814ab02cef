// End to end: the dashboard's files over the wire. A 304 carries no body and no length of its
// own, so a kept-alive connection goes on with the next request; HEAD gives the GET's length.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <fstream>
#include <iterator>

#include "tests/e2e/daemon_fixture.hpp"

namespace rfgrasp::e2e {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;

TEST_F(DaemonE2eTest, DashboardFilesRevalidateOnAKeptAliveConnection) {
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  stream.connect({boost::asio::ip::make_address("127.0.0.1"),
                  static_cast<unsigned short>(daemon_->endpoint().port)});
  stream.expires_after(std::chrono::seconds(10));
  beast::flat_buffer buffer;
  auto exchange = [&](http::verb verb, const std::string& target, const std::string& etag) {
    http::request<http::empty_body> req(verb, target, 11);
    req.set(http::field::host, "127.0.0.1");
    if (!etag.empty()) req.set(http::field::if_none_match, etag);
    req.keep_alive(true);
    http::write(stream, req);
    http::response_parser<http::string_body> parser;
    parser.skip(verb == http::verb::head);
    http::read(stream, buffer, parser);
    return parser.release();
  };

  std::ifstream file(std::string(RFGRASP_SOURCE_DIR) + "/dashboard/app.js", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  auto first = exchange(http::verb::get, "/dashboard/app.js", "");
  ASSERT_EQ(first.result_int(), 200u) << first.body();
  EXPECT_EQ(first.body(), bytes);
  EXPECT_EQ(first[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_TRUE(first.keep_alive());
  const std::string etag(first[http::field::etag]);
  ASSERT_FALSE(etag.empty());

  auto unchanged = exchange(http::verb::get, "/dashboard/app.js", etag);
  EXPECT_EQ(unchanged.result_int(), 304u);
  EXPECT_TRUE(unchanged.body().empty());
  EXPECT_EQ(unchanged[http::field::etag], etag);
  EXPECT_EQ(unchanged.count(http::field::content_length), 0u);
  EXPECT_EQ(unchanged.count(http::field::content_type), 0u);

  auto head = exchange(http::verb::head, "/", "");
  EXPECT_EQ(head.result_int(), 200u);
  EXPECT_EQ(head[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_NE(head["Content-Security-Policy"].find("default-src 'self'"), std::string::npos);

  // The same connection still serves: nothing of the 304 was left to be read as an answer.
  auto page = exchange(http::verb::get, "/", "");
  EXPECT_EQ(page.result_int(), 200u);
  EXPECT_NE(page.body().find("<script type=\"module\" src=\"/dashboard/app.js\">"),
            std::string::npos);
  auto missing = exchange(http::verb::get, "/dashboard/nothing.js", "");
  EXPECT_EQ(missing.result_int(), 404u);
  EXPECT_EQ(missing[http::field::content_type], "application/problem+json");
}

}  // namespace
}  // namespace rfgrasp::e2e
