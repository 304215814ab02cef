// The connect and setup sequence of LlrpReader (see README.md for what is sent and why).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>

#include "drivers/llrp/llrp_reader.hpp"

namespace rfgrasp::drivers::llrp {

Expected<Message> LlrpReader::transact(std::uint16_t type, const Bytes& request) {
  const std::uint16_t response = responseTypeFor(type);
  const bool custom = type == msg::kCustomMessage;
  const std::string request_name =
      custom ? "IMPINJ_ENABLE_EXTENSIONS" : std::string(messageName(type));
  if (auto sent = connection_.send(request, options_.response_timeout_s); !sent) {
    return std::unexpected(sent.error().withContext(request_name));
  }
  auto answer = pump(options_.clock() + options_.response_timeout_s, [&](const Message& m) {
    if (m.type != response) return false;
    if (!custom) return true;
    auto header = customHeader(m);
    return header && header->first == kImpinjVendorId &&
           header->second == impinj::kEnableExtensionsResponse;
  });
  if (!answer) return std::unexpected(answer.error().withContext(request_name));
  if (!*answer) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("{}: no {} within {} s", request_name,
                            custom ? "IMPINJ_ENABLE_EXTENSIONS_RESPONSE" : messageName(response),
                            options_.response_timeout_s));
  }
  if (auto ok = checkResponse(**answer); !ok) return std::unexpected(ok.error());
  return std::move(**answer);
}

Expected<void> LlrpReader::setup() {
  {
    std::lock_guard lock(state_mutex_);
    connected_ = false;
  }
  auto opened = LlrpConnection::open(options_.host, options_.port, options_.connect_timeout_s);
  if (!opened) return std::unexpected(opened.error());
  connection_ = std::move(*opened);
  collecting_ = false;
  stamp_reference_.reset();
  last_rx_s_ = options_.clock();
  auto run = [&]() -> Expected<void> {
    // The reader announces whether it accepts this connection.
    auto event = pump(options_.clock() + options_.response_timeout_s, [](const Message& m) {
      if (m.type != msg::kReaderEventNotification) return false;
      auto decoded = decodeReaderEvent(m);
      return !decoded || decoded->connection_attempt.has_value();
    });
    if (!event) return std::unexpected(event.error());
    if (!*event) {
      return fail(ErrorCode::kUnavailable,
                  fmt::format("no ConnectionAttemptEvent within {} s (is this an LLRP reader?)",
                              options_.response_timeout_s));
    }
    auto decoded = decodeReaderEvent(**event);
    if (!decoded) return std::unexpected(decoded.error());
    if (*decoded->connection_attempt != connection_status::kSuccess) {
      return fail(ErrorCode::kUnavailable,
                  fmt::format("the reader refused the connection: {} (ConnectionAttemptEvent "
                              "status {})",
                              connectionStatusText(*decoded->connection_attempt),
                              *decoded->connection_attempt));
    }
    if (auto ok = transact(msg::kCustomMessage, encodeImpinjEnableExtensions(nextId())); !ok) {
      return fail(ok.error().code, ok.error().message +
                                       " (phase reports need an Impinj reader with Octane LLRP "
                                       "extensions)");
    }
    auto caps_message =
        transact(msg::kGetReaderCapabilities, encodeGetReaderCapabilities(nextId()));
    if (!caps_message) return std::unexpected(caps_message.error());
    auto caps = decodeCapabilities(*caps_message);
    if (!caps) return std::unexpected(caps.error());
    return configure(*caps);
  };
  if (auto ok = run(); !ok) {
    connection_.close();
    return fail(ok.error().code, fmt::format("{}: {}", name(), ok.error().message));
  }
  {
    std::lock_guard lock(state_mutex_);
    connected_ = true;
    disconnected_.clear();
  }
  spdlog::info("{}: connected, {} antennas, {} channels, power index {}", name(),
               options_.antennas.size(), channel_hz_.size(), power_index_);
  return {};
}

Expected<void> LlrpReader::configure(const ReaderCapabilities& caps) {
  std::vector<std::uint16_t> ports;
  for (const auto& antenna : options_.antennas) {
    if (antenna.port > caps.max_antennas) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("antenna port {} is configured but the reader has {} antenna "
                              "ports; fix the cell config",
                              antenna.port, caps.max_antennas));
    }
    ports.push_back(static_cast<std::uint16_t>(antenna.port));
  }
  if (caps.power_levels.empty()) {
    return fail(ErrorCode::kFailedPrecondition,
                "the reader reports no TransmitPowerLevelTable; cannot set the power");
  }
  const PowerLevel* nearest = &caps.power_levels.front();
  for (const PowerLevel& level : caps.power_levels) {
    if (std::abs(level.power_dbm - options_.transmit_power_dbm) <
        std::abs(nearest->power_dbm - options_.transmit_power_dbm)) {
      nearest = &level;
    }
  }
  std::vector<double> channels = caps.channel_hz;
  if (channels.empty() && options_.channel_plan) {
    for (int i = 0; i < options_.channel_plan->count; ++i) {
      channels.push_back(options_.channel_plan->first_hz + i * options_.channel_plan->spacing_hz);
    }
  }
  if (channels.empty()) {
    return fail(ErrorCode::kFailedPrecondition,
                "the reader reports no frequency table; configure a channel plan (first_hz, "
                "spacing_hz, count) for its region");
  }
  {
    std::lock_guard lock(state_mutex_);
    power_index_ = nearest->index;
    channel_hz_ = std::move(channels);
  }
  if (std::abs(nearest->power_dbm - options_.transmit_power_dbm) > 0.5) {
    spdlog::warn("{}: transmit power {} dBm not in the reader's table; using {} dBm", name(),
                 options_.transmit_power_dbm, nearest->power_dbm);
  }
  ReaderConfigRequest config;
  config.antenna_ids = ports;
  config.hop_table_id = caps.hop_table_id;
  config.power_index = nearest->index;
  config.keepalive_ms = static_cast<std::uint32_t>(std::lround(options_.keepalive_period_s * 1e3));
  config.report_every_n_tags = options_.report_every_n_tags;
  if (auto ok = transact(msg::kSetReaderConfig, encodeSetReaderConfig(nextId(), config)); !ok) {
    return std::unexpected(ok.error());
  }
  if (auto ok = transact(msg::kDeleteRospec, encodeRospecCommand(msg::kDeleteRospec, nextId(), 0));
      !ok) {
    return std::unexpected(ok.error());
  }
  RoSpecRequest rospec;
  rospec.rospec_id = options_.rospec_id;
  rospec.antenna_ids = ports;
  rospec.report_every_n_tags = options_.report_every_n_tags;
  if (auto ok = transact(msg::kAddRospec, encodeAddRospec(nextId(), rospec)); !ok) {
    return std::unexpected(ok.error());
  }
  if (auto ok = transact(msg::kEnableRospec,
                         encodeRospecCommand(msg::kEnableRospec, nextId(), options_.rospec_id));
      !ok) {
    return std::unexpected(ok.error());
  }
  return {};
}

}  // namespace rfgrasp::drivers::llrp
