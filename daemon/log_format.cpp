#include "daemon/log_format.hpp"

#include <fmt/format.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>

namespace rfgrasp::daemon {

namespace {

// One JSON object per record. spdlog's patterns cannot escape the message, so a formatter of
// its own writes it through nlohmann's encoder.
class JsonFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    const auto t = std::chrono::system_clock::to_time_t(msg.time);
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(msg.time.time_since_epoch()).count() %
        1000;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char ts[32];
    std::strftime(ts, sizeof ts, "%Y-%m-%dT%H:%M:%S", &tm);
    const spdlog::string_view_t level = spdlog::level::to_string_view(msg.level);
    const nlohmann::json record{{"ts", fmt::format("{}.{:03d}Z", ts, ms)},
                                {"level", std::string(level.data(), level.size())},
                                {"msg", std::string(msg.payload.data(), msg.payload.size())}};
    const std::string line =
        record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    dest.append(line.data(), line.data() + line.size());
  }
  [[nodiscard]] std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<JsonFormatter>();
  }
};

}  // namespace

Expected<void> configureLogging(const std::string& format, const std::string& level) {
  const auto lvl = spdlog::level::from_str(level);
  // from_str answers `off` for anything it does not know: only "off" may mean it.
  if (lvl == spdlog::level::off && level != "off") {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("--log-level: '{}' is not one of trace, debug, info, warn, error, "
                            "critical, off",
                            level));
  }
  if (format == "json") {
    spdlog::set_formatter(std::make_unique<JsonFormatter>());
  } else if (format == "text") {
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  } else {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("--log-format: '{}' is not text or json", format));
  }
  spdlog::set_level(lvl);
  return {};
}

}  // namespace rfgrasp::daemon
