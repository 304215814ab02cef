// The small parsers of the request line and headers: the query string, Last-Event-ID, Host and
// Origin (through the guard), none of which may throw or accept what they should not.
#include <cstddef>
#include <cstdint>
#include <string>

#include "api/request_guard.hpp"
#include "api/router.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rfgrasp::api;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto [path, params] = splitTarget(text);
  if (path.size() > text.size()) __builtin_trap();
  if (auto id = parseEventId(text); id && *id < 0) __builtin_trap();
  RequestGuard guard(GuardOptions{true, "127.0.0.1", {}, 1024});
  HttpRequest r{"POST", "/v1/tasks", {{"host", text}, {"origin", text}}, "{}"};
  r.headers["content-type"] = text;
  const auto refused = guard.check(r, true);
  // A Host that is not text or not this daemon's is refused, whatever else it holds.
  if (!refused && !isPrintableAscii(text)) __builtin_trap();
  return 0;
}
