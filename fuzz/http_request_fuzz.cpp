// The HTTP request path in-process, no socket: bytes -> the server's parser (api::parseRequest,
// with the server's limits) -> the guard and the router -> the handlers, over an in-memory
// service that never fails by itself. A request that makes a handler answer 500 or write a
// problem that is not JSON is a bug, and so traps.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "api/codecs.hpp"
#include "api/http_server.hpp"
#include "api/router.hpp"
#include "api/test/memory_service.hpp"

namespace {

bool wellFormed(const rfgrasp::api::HttpResponse& r) {
  if (r.status < 100 || r.status > 599 || r.status == 500) return false;
  if (r.content_type == "application/problem+json" || r.content_type == "application/json") {
    return nlohmann::json::accept(r.body);
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rfgrasp::api;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  ServerOptions options;
  options.limits.max_body_bytes = 1 << 16;
  const ParsedRequest parsed = parseRequest(bytes, options);
  if (parsed.refusal && !wellFormed(*parsed.refusal)) __builtin_trap();
  if (!parsed.request) return 0;
  testing::MemoryService svc;
  Router router(svc, Authorizer::open(), "openapi: 3.0.3\n",
                GuardOptions{true, "127.0.0.1", {"cell.example"}, 1024});
  // Twice: the second sees what the first stored (a task, an idempotency key).
  for (int i = 0; i < 2; ++i) {
    if (!wellFormed(router.handle(*parsed.request))) __builtin_trap();
  }
  // Nothing stored that cannot be served back as JSON.
  for (const auto& t : svc.tasks_) {
    if (!nlohmann::json::accept(rfgrasp::api::dumpJson(rfgrasp::api::toJson(t)))) __builtin_trap();
  }
  return 0;
}
