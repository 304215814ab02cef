// The API's JSON codecs: a task request body, and a stored task report read back. Whatever the
// bytes, parsing returns a value or an error (never throws), and what it accepts serializes to
// JSON that parses back to the same request.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "api/codecs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rfgrasp::api;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto spec = parseTaskRequest(text);
  if (spec) {
    const std::string again = dumpJson(toJson(*spec));
    auto back = parseTaskRequest(again);
    if (!back || dumpJson(toJson(*back)) != again) __builtin_trap();
  }
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_discarded()) {
    auto report = taskReportFromJson(j);
    if (report && !nlohmann::json::accept(dumpJson(toJson(*report)))) __builtin_trap();
  }
  return 0;
}
