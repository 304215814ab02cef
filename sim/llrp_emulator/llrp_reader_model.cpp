#include "sim/llrp_emulator/llrp_reader_model.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace rfgrasp::sim::llrp {

namespace {

// EventNotificationState event types.
constexpr std::uint16_t kEventRoSpec = 2;
constexpr std::uint16_t kEventBufferFill = 3;
constexpr std::uint16_t kEventReaderException = 4;
constexpr std::uint16_t kEventAntenna = 8;
constexpr int kMaxRoSpecs = 8;  // as the capabilities say
constexpr int kMaxCatchUpSlices = 20;

Status notFound(std::uint32_t id) {
  return fieldError(0, status::kAInvalid, fmt::format("no ROSpec {}", id));
}

const char* stateName(LlrpRoSpecState s) {
  switch (s) {
    case LlrpRoSpecState::kDisabled:
      return "disabled";
    case LlrpRoSpecState::kInactive:
      return "inactive";
    case LlrpRoSpecState::kActive:
      return "active";
  }
  return "?";
}

Status wrongState(const RoSpec& spec, const char* action) {
  return fieldError(
      0, status::kAInvalid,
      fmt::format("ROSpec {} is {}; cannot {} it", spec.id, stateName(spec.state), action));
}

// The response type of a request that has one, or 0.
std::uint16_t responseType(std::uint16_t request) {
  switch (request) {
    case msg::kGetReaderCapabilities:
      return msg::kGetReaderCapabilitiesResponse;
    case msg::kGetReaderConfig:
      return msg::kGetReaderConfigResponse;
    case msg::kSetReaderConfig:
      return msg::kSetReaderConfigResponse;
    case msg::kCloseConnection:
      return msg::kCloseConnectionResponse;
    default:
      if (request >= msg::kAddRoSpec && request <= msg::kDisableRoSpec) {
        return static_cast<std::uint16_t>(request + msg::kRoSpecResponseOffset);
      }
      return 0;
  }
}

}  // namespace

ReaderModel::ReaderModel(hw::RfReader& reader, const LlrpEmulatorOptions& options)
    : reader_(reader), options_(options) {
  for (const auto& a : reader_.antennas()) ports_.push_back(a.port);
  antenna_connected_.assign(ports_.size(), true);
}

ReaderModel::Config ReaderModel::factoryConfig() {
  Config c;
  // Antenna, buffer and exception events are on until the client turns them off; ROSpec
  // events are off until it turns them on.
  c.events = {{kEventRoSpec, false},
              {kEventBufferFill, true},
              {kEventReaderException, true},
              {kEventAntenna, true}};
  return c;
}

bool ReaderModel::eventEnabled(std::uint16_t event_type) const {
  const auto it = config_.events.find(event_type);
  return it != config_.events.end() && it->second;
}

void ReaderModel::onConnect(double now_s, std::vector<Outgoing>& out) {
  connected_ = true;
  out.push_back({connectionAttemptEvent(nextId(), 0), false});
  next_keepalive_s_ = config_.keepalive_ms > 0 ? now_s + config_.keepalive_ms / 1000.0
                                               : std::numeric_limits<double>::infinity();
}

void ReaderModel::onDisconnect() {
  connected_ = false;
  next_keepalive_s_ = std::numeric_limits<double>::infinity();
}

bool ReaderModel::handle(const Header& h, std::span<const std::uint8_t> body, double now_s,
                         std::vector<Outgoing>& out) {
  bool keep_open = true;
  const std::size_t first = out.size();
  Bytes reply = respond(h, body, now_s, out, keep_open);
  // The response goes before the reports and events the request caused.
  if (!reply.empty()) {
    out.insert(out.begin() + static_cast<std::ptrdiff_t>(first), {std::move(reply), false});
  }
  return keep_open;
}

Bytes ReaderModel::respond(const Header& h, std::span<const std::uint8_t> body, double now_s,
                           std::vector<Outgoing>& out, bool& keep_open) {
  Cursor c(body);
  const std::uint16_t response = responseType(h.type);
  switch (h.type) {
    case msg::kGetReaderCapabilities: {
      const std::uint8_t requested = c.u8();
      if (!c.ok() || requested > 4) {
        return statusResponse(
            response, h.id,
            fieldError(0, status::kAOutOfRange, "RequestedData must be 0..4 (one byte)"));
      }
      return capabilitiesResponse(h.id, requested, ports_, options_);
    }
    case msg::kGetReaderConfig:
      return readerConfigResponse(h.id, ports_, antenna_connected_);
    case msg::kSetReaderConfig:
      return statusResponse(response, h.id, setReaderConfig(body));
    case msg::kAddRoSpec:
      return statusResponse(response, h.id, addRoSpec(body));
    case msg::kDeleteRoSpec:
    case msg::kStartRoSpec:
    case msg::kStopRoSpec:
    case msg::kEnableRoSpec:
    case msg::kDisableRoSpec: {
      const std::uint32_t id = c.u32();
      if (!c.ok()) {
        return statusResponse(response, h.id,
                              Status{status::kParameterError, "the message has no ROSpecID"});
      }
      return statusResponse(response, h.id, roSpecCommand(h.type, id, now_s, out));
    }
    case msg::kGetReport:
      flushReports(out, true);
      return {};
    case msg::kKeepaliveAck:
    case msg::kEnableEventsAndReports:
      return {};
    case msg::kCloseConnection:
      keep_open = false;
      return statusResponse(response, h.id, Status{});
    case msg::kCustomMessage: {
      const std::uint32_t vendor = c.u32();
      const std::uint8_t subtype = c.u8();
      if (c.ok() && vendor == kImpinjVendorId && subtype == msg::kImpinjEnableExtensions) {
        impinj_extensions_ = true;
        return impinjExtensionsResponse(h.id, Status{});
      }
      return errorMessage(
          h.id, Status{status::kUnsupportedMessage,
                       fmt::format("custom message {}/{} is not supported", vendor, subtype)});
    }
    default:
      return errorMessage(h.id, Status{status::kUnsupportedMessage,
                                       fmt::format("message type {} is not supported", h.type)});
  }
}

Status ReaderModel::setReaderConfig(std::span<const std::uint8_t> body) {
  Cursor c(body);
  const bool reset = (c.u8() & 0x80) != 0;
  if (!c.ok()) return Status{status::kParameterError, "SET_READER_CONFIG has no body"};
  auto params = paramsOf(c.rest());
  if (!params) return params.error();
  // Everything is checked before anything is applied.
  Config next = reset ? factoryConfig() : config_;
  const ParseContext ctx = context();
  for (const Param& p : *params) {
    Cursor v(p.value);
    switch (p.type) {
      case param::kAntennaConfiguration: {
        const std::uint16_t id = v.u16();
        if (!v.ok()) return parameterError(p.type, status::kPFieldError, "no AntennaID");
        if (auto bad = checkAntennaId(id, p.type, ctx)) return *bad;
        auto inner = paramsOf(v.rest());
        if (!inner) return inner.error();
        for (const Param& q : *inner) {
          if (q.type != kCustomType) continue;
          if (auto bad = checkIgnoredCustom(q, ctx)) return *bad;
        }
        break;
      }
      case param::kRoReportSpec: {
        auto report = parseReportSpec(p.value, ctx);
        if (!report) return report.error();
        next.report = *report;
        break;
      }
      case param::kKeepaliveSpec: {
        const std::uint8_t type = v.u8();
        const std::uint32_t period_ms = v.u32();
        if (!v.ok() || type > 1) {
          return parameterError(p.type, status::kPFieldError,
                                "KeepaliveSpec trigger must be 0 (null) or 1 (periodic)",
                                status::kAOutOfRange);
        }
        next.keepalive_ms = type == 1 ? period_ms : 0;
        break;
      }
      case param::kReaderEventNotificationSpec: {
        auto states = paramsOf(p.value);
        if (!states) return states.error();
        for (const Param& s : *states) {
          if (s.type != param::kEventNotificationState) continue;
          Cursor e(s.value);
          const std::uint16_t event = e.u16();
          const bool on = (e.u8() & 0x80) != 0;
          if (!e.ok()) return parameterError(s.type, status::kPFieldError, "cut short");
          next.events[event] = on;
        }
        break;
      }
      case kCustomType:
        if (auto bad = checkIgnoredCustom(p, ctx)) return *bad;
        break;
      default:
        break;  // accepted and not modelled (e.g. AccessReportSpec, EventsAndReports)
    }
  }
  const bool keepalive_changed = next.keepalive_ms != config_.keepalive_ms;
  config_ = std::move(next);
  if (keepalive_changed) {
    // A negative time asks tick() to count the new period from its next call.
    next_keepalive_s_ =
        connected_ && config_.keepalive_ms > 0 ? -1.0 : std::numeric_limits<double>::infinity();
  }
  return Status{};
}

Status ReaderModel::addRoSpec(std::span<const std::uint8_t> body) {
  auto params = paramsOf(body);
  if (!params) return params.error();
  const auto it = std::ranges::find(*params, param::kRoSpec, &Param::type);
  if (it == params->end()) return Status{status::kMissingParameter, "ADD_ROSPEC has no ROSpec"};
  auto spec = parseRoSpec(it->value, context());
  if (!spec) return spec.error();
  if (rospecs_.contains(spec->id)) {
    return fieldError(0, status::kAInvalid, fmt::format("ROSpec {} exists already", spec->id));
  }
  if (static_cast<int>(rospecs_.size()) >= kMaxRoSpecs) {
    return Status{status::kFieldError, fmt::format("at most {} ROSpecs", kMaxRoSpecs)};
  }
  rospecs_.emplace(spec->id, std::move(*spec));
  return Status{};
}

Status ReaderModel::roSpecCommand(std::uint16_t type, std::uint32_t id, double now_s,
                                  std::vector<Outgoing>& out) {
  if (type == msg::kDeleteRoSpec && id == 0) {
    if (active_) endRoSpec(out);
    rospecs_.clear();
    return Status{};
  }
  const auto it = rospecs_.find(id);
  if (it == rospecs_.end()) return notFound(id);
  RoSpec& spec = it->second;
  const bool is_active = active_ == id;
  switch (type) {
    case msg::kDeleteRoSpec:
      if (is_active) endRoSpec(out);
      rospecs_.erase(it);
      return Status{};
    case msg::kEnableRoSpec:
      if (spec.state != LlrpRoSpecState::kDisabled) return Status{};
      spec.state = LlrpRoSpecState::kInactive;
      if (spec.start_immediate) {
        if (active_) return wrongState(rospecs_.at(*active_), "preempt (another is active)");
        startRoSpec(spec, now_s, out);
      }
      return Status{};
    case msg::kDisableRoSpec:
      if (is_active) endRoSpec(out);
      spec.state = LlrpRoSpecState::kDisabled;
      return Status{};
    case msg::kStartRoSpec:
      if (spec.state != LlrpRoSpecState::kInactive) return wrongState(spec, "start");
      if (active_) {
        return fieldError(0, status::kAInvalid,
                          fmt::format("ROSpec {} is active; stop it first", *active_));
      }
      startRoSpec(spec, now_s, out);
      return Status{};
    case msg::kStopRoSpec:
      if (!is_active) return wrongState(spec, "stop");
      endRoSpec(out);
      return Status{};
    default:
      return Status{status::kUnsupportedMessage, "not an ROSpec command"};
  }
}

const ReportSpec& ReaderModel::activeReportSpec() const {
  const RoSpec& spec = rospecs_.at(*active_);
  return spec.report ? *spec.report : config_.report;
}

void ReaderModel::startRoSpec(RoSpec& spec, double now_s, std::vector<Outgoing>& out) {
  spec.state = LlrpRoSpecState::kActive;
  active_ = spec.id;
  next_slice_s_ = now_s + options_.read_slice_s;
  double limit_s = 0.0;
  for (const double d : {spec.duration_s, spec.ai_duration_s}) {
    if (d > 0.0) limit_s = limit_s > 0.0 ? std::min(limit_s, d) : d;
  }
  stop_at_s_ = limit_s > 0.0 ? now_s + limit_s : std::numeric_limits<double>::infinity();
  pending_.clear();
  reader_failing_ = false;
  if (eventEnabled(kEventRoSpec)) out.push_back({roSpecEvent(nextId(), 0, spec.id), false});
}

void ReaderModel::endRoSpec(std::vector<Outgoing>& out) {
  if (activeReportSpec().trigger != ReportTrigger::kNone) flushReports(out);
  const std::uint32_t id = *active_;
  rospecs_.at(id).state = LlrpRoSpecState::kInactive;
  active_.reset();
  stop_at_s_ = std::numeric_limits<double>::infinity();
  if (eventEnabled(kEventRoSpec)) out.push_back({roSpecEvent(nextId(), 1, id), false});
}

void ReaderModel::flushReports(std::vector<Outgoing>& out, bool even_if_empty) {
  if (pending_.empty() && !even_if_empty) return;
  const ReportSelector selector = active_ ? activeReportSpec().selector : config_.report.selector;
  out.push_back({roAccessReport(nextId(), pending_, selector, options_.channel_plan), true});
  pending_.clear();
}

void ReaderModel::runSlice(std::vector<Outgoing>& out) {
  auto reads = reader_.readCycle(options_.read_slice_s * options_.time_scale);
  if (!reads) {
    if (!reader_failing_ && eventEnabled(kEventReaderException)) {
      out.push_back({readerExceptionEvent(nextId(), reads.error().message), false});
    }
    reader_failing_ = true;
    return;
  }
  reader_failing_ = false;
  const RoSpec& spec = rospecs_.at(*active_);
  const ReportSpec& report = activeReportSpec();
  for (const hw::TagRead& r : *reads) {
    const auto port = std::ranges::find(ports_, r.antenna);
    if (port == ports_.end() ||
        !antenna_connected_[static_cast<std::size_t>(port - ports_.begin())]) {
      continue;
    }
    if (!spec.antennas.empty() &&
        std::ranges::find(spec.antennas, r.antenna) == spec.antennas.end()) {
      continue;
    }
    pending_.push_back({r, spec.id, spec.inventory_parameter_spec_id});
    if (report.trigger != ReportTrigger::kNone && report.n > 0 && pending_.size() >= report.n) {
      flushReports(out);
    }
  }
}

void ReaderModel::tick(double now_s, std::vector<Outgoing>& out) {
  for (int i = 0; active_ && i < kMaxCatchUpSlices; ++i) {
    if (next_slice_s_ > now_s || next_slice_s_ > stop_at_s_ + 1e-9) break;
    runSlice(out);
    next_slice_s_ += options_.read_slice_s;
  }
  // A caller that falls far behind skips slices rather than bursting them.
  if (active_ && next_slice_s_ <= now_s) next_slice_s_ = now_s + options_.read_slice_s;
  if (active_ && now_s >= stop_at_s_) endRoSpec(out);
  if (connected_ && config_.keepalive_ms > 0) {
    const double period_s = config_.keepalive_ms / 1000.0;
    if (next_keepalive_s_ < 0.0) next_keepalive_s_ = now_s + period_s;
    if (now_s >= next_keepalive_s_) {
      out.push_back({keepalive(nextId()), false});
      next_keepalive_s_ = std::max(next_keepalive_s_ + period_s, now_s);
    }
  }
}

double ReaderModel::nextDue_s() const {
  double due = next_keepalive_s_ < 0.0 ? 0.0 : next_keepalive_s_;
  if (active_) due = std::min({due, next_slice_s_, stop_at_s_});
  return due;
}

Expected<void> ReaderModel::setAntennaConnected(int port, bool connected,
                                                std::vector<Outgoing>& out) {
  const auto it = std::ranges::find(ports_, port);
  if (it == ports_.end()) {
    return fail(ErrorCode::kNotFound, fmt::format("the reader has no antenna port {}", port));
  }
  const auto i = static_cast<std::size_t>(it - ports_.begin());
  if (antenna_connected_[i] == connected) return {};
  antenna_connected_[i] = connected;
  if (eventEnabled(kEventAntenna)) {
    out.push_back({antennaEvent(nextId(), connected, static_cast<std::uint16_t>(port)), false});
  }
  return {};
}

std::vector<LlrpRoSpecStatus> ReaderModel::roSpecs() const {
  std::vector<LlrpRoSpecStatus> all;
  for (const auto& [id, spec] : rospecs_) all.push_back({id, spec.state});
  return all;
}

}  // namespace rfgrasp::sim::llrp
