#include "drivers/llrp/llrp_reader.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

namespace rfgrasp::drivers::llrp {

namespace {

Expected<void> validate(const LlrpReaderOptions& o) {
  auto bad = [](std::string what) { return fail(ErrorCode::kInvalidArgument, std::move(what)); };
  if (o.host.empty()) return bad("LLRP reader: set the reader's host name or address");
  if (o.port <= 0 || o.port > 65535)
    return bad(fmt::format("LLRP reader: port {} out of range", o.port));
  if (o.antennas.empty()) return bad("LLRP reader: configure at least one antenna port");
  std::set<int> ports;
  for (const auto& a : o.antennas) {
    if (a.port < 1 || a.port > 65535 || !ports.insert(a.port).second) {
      return bad(
          fmt::format("LLRP reader: antenna port {} is out of range or listed twice", a.port));
    }
  }
  if (!(o.connect_timeout_s > 0) || !(o.response_timeout_s > 0)) {
    return bad("LLRP reader: connect and response timeouts must be positive");
  }
  if (!(o.keepalive_period_s >= 0) || o.keepalive_period_s > 3600) {
    return bad("LLRP reader: keepalive_period_s must be in 0..3600 (0 disables keepalives)");
  }
  if (!(o.reconnect_initial_s > 0) || o.reconnect_max_s < o.reconnect_initial_s) {
    return bad("LLRP reader: need 0 < reconnect_initial_s <= reconnect_max_s");
  }
  if (!std::isfinite(o.transmit_power_dbm)) return bad("LLRP reader: transmit power not finite");
  if (o.channel_plan && (o.channel_plan->count <= 0 || !(o.channel_plan->first_hz > 0))) {
    return bad("LLRP reader: channel_plan needs first_hz > 0 and count > 0");
  }
  if (!o.clock) return bad("LLRP reader: no clock");
  return {};
}

}  // namespace

LlrpReader::LlrpReader(LlrpReaderOptions options)
    : options_(std::move(options)), backoff_s_(options_.reconnect_initial_s) {}

Expected<std::unique_ptr<LlrpReader>> LlrpReader::connect(const LlrpReaderOptions& options) {
  if (auto ok = validate(options); !ok) return std::unexpected(ok.error());
  std::unique_ptr<LlrpReader> reader(new LlrpReader(options));
  std::lock_guard lock(reader->cycle_mutex_);
  if (auto ok = reader->setup(); !ok) return std::unexpected(ok.error());
  return reader;
}

LlrpReader::~LlrpReader() {
  std::lock_guard lock(cycle_mutex_);
  if (!connection_.isOpen()) return;
  const auto id = nextId();
  if (connection_.send(encodeCloseConnection(id), 0.2)) {
    // Wait briefly for the response so the reader frees its connection slot at once.
    (void)pump(options_.clock() + 0.5,
               [](const Message& m) { return m.type == msg::kCloseConnectionResponse; });
  }
  connection_.close();
}

std::vector<hw::AntennaInfo> LlrpReader::antennas() const { return options_.antennas; }

std::vector<int> LlrpReader::disconnectedAntennas() const {
  std::lock_guard lock(state_mutex_);
  return {disconnected_.begin(), disconnected_.end()};
}

DropCounts LlrpReader::dropCounts() const {
  std::lock_guard lock(state_mutex_);
  return drops_;
}

bool LlrpReader::connected() const {
  std::lock_guard lock(state_mutex_);
  return connected_;
}

std::vector<double> LlrpReader::channelFrequencies_hz() const {
  std::lock_guard lock(state_mutex_);
  return channel_hz_;
}

std::uint16_t LlrpReader::powerIndex() const {
  std::lock_guard lock(state_mutex_);
  return power_index_;
}

std::string LlrpReader::name() const {
  return fmt::format("LLRP reader {}:{}", options_.host, options_.port);
}

void LlrpReader::dropConnection(const Error& why) {
  connection_.close();
  collecting_ = false;
  last_failure_ = why.message;
  retry_at_s_ = 0.0;  // the next cycle reconnects at once; back-off applies to failed attempts
  std::lock_guard lock(state_mutex_);
  connected_ = false;
}

Expected<std::vector<hw::TagRead>> LlrpReader::readCycle(double duration_s) {
  if (!(duration_s >= 0) || duration_s > 3600) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("{}: read cycle of {} s (must be 0..3600)", name(), duration_s));
  }
  std::lock_guard lock(cycle_mutex_);
  if (!connection_.isOpen()) {
    const double now = options_.clock();
    if (now < retry_at_s_) {
      return fail(ErrorCode::kUnavailable,
                  fmt::format("{} is disconnected; next reconnect in {:.1f} s (last failure: {})",
                              name(), retry_at_s_ - now, last_failure_));
    }
    spdlog::info("{}: reconnecting", name());
    if (auto ok = setup(); !ok) {
      last_failure_ = ok.error().message;
      retry_at_s_ = options_.clock() + backoff_s_;
      backoff_s_ = std::min(2 * backoff_s_, options_.reconnect_max_s);
      return fail(ErrorCode::kUnavailable,
                  fmt::format("{}: reconnect failed: {}", name(), ok.error().message));
    }
    backoff_s_ = options_.reconnect_initial_s;
  }
  auto run = [&]() -> Expected<void> {
    // What queued up since the last cycle (keepalives, events) first, then the cycle.
    if (auto drained = pump(options_.clock(), [](const Message&) { return false; }); !drained) {
      return std::unexpected(drained.error());
    }
    cycle_reads_.clear();
    collecting_ = true;
    auto started = transact(msg::kStartRospec,
                            encodeRospecCommand(msg::kStartRospec, nextId(), options_.rospec_id));
    if (!started) return std::unexpected(started.error());
    auto collected = pump(options_.clock() + duration_s, [](const Message&) { return false; });
    if (!collected) return std::unexpected(collected.error());
    auto stopped = transact(msg::kStopRospec,
                            encodeRospecCommand(msg::kStopRospec, nextId(), options_.rospec_id));
    if (!stopped) return std::unexpected(stopped.error());
    // Reports the reader flushed with the stop and that have already arrived.
    auto flushed = pump(options_.clock(), [](const Message&) { return false; });
    if (!flushed) return std::unexpected(flushed.error());
    collecting_ = false;
    return {};
  };
  if (auto ok = run(); !ok) {
    const Error error = ok.error().withContext(name());
    spdlog::warn("{}; dropping the connection, the next cycle reconnects", error.message);
    dropConnection(error);
    return std::unexpected(error);
  }
  return std::move(cycle_reads_);
}

Expected<std::optional<Message>> LlrpReader::pump(double deadline_s,
                                                  const std::function<bool(const Message&)>& done) {
  const double keepalive_s = options_.keepalive_period_s;
  while (true) {
    const double now = options_.clock();
    double wait_s = std::max(0.0, deadline_s - now);
    if (keepalive_s > 0) {
      wait_s = std::min(wait_s, std::max(0.0, last_rx_s_ + 3 * keepalive_s - now) + 1e-3);
    }
    auto received = connection_.receive(wait_s);
    if (!received) return std::unexpected(received.error());
    if (!*received) {
      // Judged only once nothing is waiting: between cycles nobody reads, and the keepalives
      // the reader sent meanwhile are in the socket, not missing.
      const double idle_s = options_.clock() - last_rx_s_;
      if (keepalive_s > 0 && idle_s > 3 * keepalive_s) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("no message from the reader for {:.1f} s (3 keepalive periods "
                                "of {} s): the connection is considered dead",
                                idle_s, keepalive_s));
      }
      if (options_.clock() >= deadline_s) return std::optional<Message>{};
      continue;
    }
    const Message& m = **received;
    last_rx_s_ = options_.clock();
    switch (m.type) {
      case msg::kKeepalive: {
        auto sent = connection_.send(encodeKeepaliveAck(m.id), options_.response_timeout_s);
        if (!sent) return std::unexpected(sent.error());
        break;
      }
      case msg::kReaderEventNotification:
        if (done(m)) return std::move(*received);
        if (auto ok = handleEvent(m); !ok) return std::unexpected(ok.error());
        break;
      case msg::kRoAccessReport:
        if (auto ok = handleReport(m); !ok) return std::unexpected(ok.error());
        break;
      case msg::kErrorMessage: {
        auto status = decodeStatus(m);
        if (!status) return std::unexpected(status.error());
        return fail(ErrorCode::kFailedPrecondition,
                    fmt::format("the reader sent ERROR_MESSAGE with status {} ({}): {}",
                                statusName(status->code), status->code, status->description));
      }
      default:
        if (done(m)) return std::move(*received);
        spdlog::debug("{}: ignoring unexpected {} (type {})", name(), messageName(m.type), m.type);
    }
  }
}

Expected<void> LlrpReader::handleEvent(const Message& message) {
  auto event = decodeReaderEvent(message);
  if (!event) return std::unexpected(event.error());
  if (event->antenna) {
    const int port = event->antenna->id;
    std::lock_guard lock(state_mutex_);
    if (event->antenna->connected) {
      if (disconnected_.erase(port) > 0) spdlog::info("{}: antenna {} reconnected", name(), port);
    } else if (disconnected_.insert(port).second) {
      spdlog::warn("{}: antenna {} disconnected; reading on the others", name(), port);
    }
  }
  if (event->buffer_fill_percent) {
    spdlog::warn("{}: report buffer {}% full", name(), *event->buffer_fill_percent);
  }
  if (event->buffer_overflow) {
    spdlog::error("{}: report buffer overflowed, reads were lost", name());
  }
  if (event->connection_closed) {
    return fail(ErrorCode::kUnavailable, "the reader closed the connection (ConnectionCloseEvent)");
  }
  return {};
}

Expected<void> LlrpReader::handleReport(const Message& message) {
  auto reports = decodeRoAccessReport(message);
  if (!reports) return std::unexpected(reports.error());
  if (!collecting_) {
    spdlog::debug("{}: {} tag reports outside a cycle dropped", name(), reports->size());
    return {};
  }
  const double now = options_.clock();
  DropCounts drops;
  for (const TagReport& report : *reports) {
    if (!stamp_reference_ && report.first_seen_utc_us) {
      stamp_reference_ = StampReference{*report.first_seen_utc_us, now};
    }
    auto read =
        toTagRead(report, channel_hz_, stamp_reference_.value_or(StampReference{}), now, drops);
    if (read) cycle_reads_.push_back(*read);
  }
  if (drops.total() > 0) {
    spdlog::warn(
        "{}: {} tag reports dropped (not EPC-96: {}, no phase: {}, no antenna: {}, "
        "unknown channel: {})",
        name(), drops.total(), drops.non_epc96, drops.no_phase, drops.no_antenna,
        drops.unknown_channel);
    std::lock_guard lock(state_mutex_);
    drops_.non_epc96 += drops.non_epc96;
    drops_.no_phase += drops.no_phase;
    drops_.no_antenna += drops.no_antenna;
    drops_.unknown_channel += drops.unknown_channel;
  }
  return {};
}

}  // namespace rfgrasp::drivers::llrp
