#include "api/request_guard.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace rfgrasp::api {
namespace {

HttpRequest post(std::map<std::string, std::string> headers, std::string body = "{}") {
  return HttpRequest{"POST", "/v1/tasks", std::move(headers), std::move(body)};
}

std::string detail(const std::optional<HttpResponse>& r) {
  return r ? nlohmann::json::parse(r->body).value("detail", "") : "";
}

class RequestGuardTest : public ::testing::Test {
 protected:
  RequestGuard guard_{GuardOptions{true, "127.0.0.1", {"cell-7.plant.example"}, 1024}};
  const std::map<std::string, std::string> ok_ = {{"host", "127.0.0.1:8080"},
                                                  {"content-type", "application/json"}};
};

TEST_F(RequestGuardTest, ThisDaemonsOwnNamesPass) {
  for (const char* host : {"127.0.0.1:8080", "localhost:8080", "LOCALHOST", "[::1]:8080",
                           "127.0.0.5", "cell-7.plant.example:80"}) {
    auto h = ok_;
    h["host"] = host;
    EXPECT_FALSE(guard_.check(post(h), true)) << host;
  }
  auto h = ok_;
  h["origin"] = "http://localhost:8080";
  h["content-type"] = "application/json; charset=utf-8";
  EXPECT_FALSE(guard_.check(post(h), true));
}

TEST_F(RequestGuardTest, ForeignHostsAndOriginsAreRefused) {
  auto h = ok_;
  h.erase("host");
  auto r = guard_.check(post(h), true);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(detail(r), "Host: required (HTTP/1.1), e.g. 'Host: localhost'");
  for (const char* host : {"attacker.example:8080", "127.0.0.1.attacker.example", "", "[::1",
                           "localhost:80x", "128.0.0.1"}) {
    h = ok_;
    h["host"] = host;
    r = guard_.check(post(h), true);
    ASSERT_TRUE(r) << host;
    EXPECT_EQ(r->status, 421) << host;
  }
  for (const char* origin :
       {"http://attacker.example", "null", "file://", "http://localhost/x", "ftp://localhost"}) {
    h = ok_;
    h["origin"] = origin;
    r = guard_.check(post(h), true);
    ASSERT_TRUE(r) << origin;
    EXPECT_EQ(r->status, 403) << origin;
  }
  h = ok_;
  h["sec-fetch-site"] = "cross-site";
  EXPECT_EQ(guard_.check(post(h), true)->status, 403);
}

TEST_F(RequestGuardTest, ABodyMustSayItIsJson) {
  for (const char* type : {"text/plain", "application/x-www-form-urlencoded",
                           "multipart/form-data; boundary=x", "application/jsonx"}) {
    auto h = ok_;
    h["content-type"] = type;
    auto r = guard_.check(post(h), true);
    ASSERT_TRUE(r) << type;
    EXPECT_EQ(r->status, 415) << type;
  }
  auto h = ok_;
  h.erase("content-type");
  EXPECT_EQ(guard_.check(post(h), true)->status, 415);
  EXPECT_FALSE(guard_.check(post(h, ""), true));  // no body, no type: fine
  EXPECT_FALSE(guard_.check(post(h), false));     // a route that takes any body
}

TEST_F(RequestGuardTest, HeaderBytesAndSizesAreCheckedEvenWhenTheGuardIsOff) {
  RequestGuard off(GuardOptions{false, "127.0.0.1", {}, 64});
  auto h = ok_;
  h["idempotency-key"] = "order-\xff";
  auto r = off.check(post(h), true);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(detail(r), "header idempotency-key: expected printable ASCII text");
  h = ok_;
  h["authorization"] = "Bearer " + std::string(100, 'x');
  r = off.check(post(h), true);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 431);
  h = ok_;
  h["host"] = "attacker.example";
  EXPECT_FALSE(off.check(post(h), true));
}

TEST(ListenAddressTest, LoopbackIsToldApart) {
  EXPECT_TRUE(isLoopbackListen("127.0.0.1:8080"));
  EXPECT_TRUE(isLoopbackListen("[::1]:8080"));
  EXPECT_TRUE(isLoopbackListen("localhost:0"));
  EXPECT_FALSE(isLoopbackListen("0.0.0.0:8080"));
  EXPECT_FALSE(isLoopbackListen("[::]:8080"));
  EXPECT_FALSE(isLoopbackListen("10.0.0.7:8080"));
  EXPECT_EQ(listenHost("[::1]:8080"), "::1");
  EXPECT_EQ(clip(std::string(100, 'a'), 4), "aaaa...");
}

}  // namespace
}  // namespace rfgrasp::api
