#include "drivers/ur/dashboard_client.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>

namespace rfgrasp::drivers::ur {

namespace {
// An answer longer than this is not the dashboard server's.
constexpr std::size_t kMaxLine = 4096;
}  // namespace

Expected<std::unique_ptr<DashboardClient>> DashboardClient::connect(const std::string& host,
                                                                    int port, double timeout_s) {
  auto stream = TcpStream::connect(host, port, timeout_s);
  if (!stream) return std::unexpected(stream.error().withContext("dashboard server"));
  std::unique_ptr<DashboardClient> c(new DashboardClient(std::move(*stream)));
  auto greeting = c->readLine(timeout_s);
  if (!greeting) return std::unexpected(greeting.error().withContext("dashboard server greeting"));
  if (!greeting->starts_with("Connected: Universal Robots Dashboard Server")) {
    return fail(ErrorCode::kParse,
                fmt::format("{} is not a UR dashboard server: it greeted with '{}'",
                            c->stream_.peer(), *greeting));
  }
  return c;
}

Expected<std::string> DashboardClient::readLine(double timeout_s) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  std::array<std::uint8_t, 512> chunk{};
  while (true) {
    if (const auto nl = buffer_.find('\n'); nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    if (buffer_.size() > kMaxLine) {
      return fail(ErrorCode::kParse,
                  fmt::format("{} sent a line over {} bytes", stream_.peer(), kMaxLine));
    }
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    auto n = stream_.readSome(chunk, std::max(0.0, left));
    if (!n) return std::unexpected(n.error());
    buffer_.append(reinterpret_cast<const char*>(chunk.data()), *n);
  }
}

Expected<std::string> DashboardClient::command(const std::string& command, double timeout_s) {
  if (auto ok = stream_.writeAll(command + "\n", timeout_s); !ok) {
    return std::unexpected(ok.error().withContext(fmt::format("dashboard '{}'", command)));
  }
  auto line = readLine(timeout_s);
  if (!line)
    return std::unexpected(line.error().withContext(fmt::format("dashboard '{}'", command)));
  return line;
}

}  // namespace rfgrasp::drivers::ur
