#include "sim/ur_emulator/rtde_server.hpp"

#include <fmt/format.h>

namespace rfgrasp::sim {
namespace {

constexpr std::size_t kHeader = 3;
constexpr std::size_t kMaxPendingBytes = 256 * 1024;  // then data packages are skipped
constexpr std::size_t kMaxNamesBytes = 2048;          // the guide's limit on a setup's names
constexpr double kMaxFrequency_hz = 500.0;

std::vector<std::string_view> splitNames(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? s.size() : comma;
    out.push_back(s.substr(start, end - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string textPayload(std::string_view text, std::string_view source, UrMessageLevel level) {
  ByteWriter w;
  const std::string_view t = text.substr(0, 255), src = source.substr(0, 255);
  w.u8(static_cast<std::uint8_t>(t.size()));
  w.bytes(t);
  w.u8(static_cast<std::uint8_t>(src.size()));
  w.bytes(src);
  w.u8(static_cast<std::uint8_t>(level));
  return w.take();
}

}  // namespace

std::string rtdePackage(std::uint8_t type, std::string_view payload) {
  ByteWriter w;
  w.u16(static_cast<std::uint16_t>(kHeader + payload.size()));
  w.u8(type);
  w.bytes(payload);
  return w.take();
}

Expected<std::unique_ptr<RtdeServer>> RtdeServer::create(Controller& controller,
                                                         const std::string& host, int port) {
  auto sockets = SocketServer::create("RTDE", host, {port});
  if (!sockets) return std::unexpected(sockets.error());
  std::unique_ptr<RtdeServer> server(new RtdeServer(controller, std::move(*sockets)));
  RtdeServer* self = server.get();
  controller.addStateListener([self](const UrControllerState& s) { self->publish(s); });
  controller.addMessageListener([self](const UrTextMessage& m) {
    if (m.to_rtde) self->broadcast(m);
  });
  return server;
}

RtdeServer::RtdeServer(Controller& controller, std::unique_ptr<SocketServer> sockets)
    : controller_(controller), sockets_(std::move(sockets)) {}

RtdeServer::~RtdeServer() { stop(); }

void RtdeServer::start() {
  SocketServer::Handlers h;
  h.on_connect = [this](int conn, std::size_t) {
    std::lock_guard lock(mutex_);
    sessions_[conn];
  };
  h.on_data = [this](int conn, std::string& buffer) { onData(conn, buffer); };
  h.on_disconnect = [this](int conn) { onDisconnect(conn); };
  sockets_->start(std::move(h));
}

void RtdeServer::stop() { sockets_->stop(); }
int RtdeServer::port() const { return sockets_->port(0); }

int RtdeServer::clientCount() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(sessions_.size());
}

void RtdeServer::setSilent(bool silent) {
  std::lock_guard lock(mutex_);
  silent_ = silent;
}

void RtdeServer::setReplyDelay(double delay_s) {
  std::lock_guard lock(mutex_);
  reply_delay_s_ = std::max(0.0, delay_s);
}

void RtdeServer::dropConnections() { sockets_->closeAll(); }

void RtdeServer::onDisconnect(int conn) {
  std::lock_guard lock(mutex_);
  sessions_.erase(conn);
  for (auto it = input_owner_.begin(); it != input_owner_.end();) {
    it = it->second == conn ? input_owner_.erase(it) : std::next(it);
  }
}

void RtdeServer::reply(int conn, std::uint8_t type, const std::string& payload) {
  if (silent_) return;
  if (reply_delay_s_ > 0.0) {
    sockets_->sendAt(conn, rtdePackage(type, payload), controller_.time_s() + reply_delay_s_);
  } else {
    sockets_->send(conn, rtdePackage(type, payload));
  }
}

void RtdeServer::message(int conn, std::string_view text, UrMessageLevel level,
                         std::string_view source) {
  if (silent_) return;
  sockets_->send(conn, rtdePackage(kTextMessage, textPayload(text, source, level)));
}

void RtdeServer::onData(int conn, std::string& buffer) {
  std::lock_guard lock(mutex_);
  while (buffer.size() >= kHeader) {
    ByteReader header(buffer);
    const std::uint16_t size = header.u16();
    const std::uint8_t type = header.u8();
    if (size < kHeader) {
      // The stream cannot be framed any more: say so and hang up, as the controller does.
      message(conn,
              fmt::format("RTDE package size {} is smaller than its 3-byte header; closing the "
                          "connection",
                          size),
              UrMessageLevel::kError);
      sockets_->closeAfterFlush(conn);
      buffer.clear();
      return;
    }
    if (buffer.size() < size) return;  // the rest is still on its way
    const std::string packet = buffer.substr(kHeader, size - kHeader);
    buffer.erase(0, size);
    handle(conn, type, packet);
  }
}

void RtdeServer::handle(int conn, std::uint8_t type, std::string_view payload) {
  auto it = sessions_.find(conn);
  if (it == sessions_.end()) return;
  Session& s = it->second;
  ByteReader in(payload);
  switch (type) {
    case kRequestProtocolVersion: {
      const std::uint16_t version = in.u16();
      const bool ok = in.ok() && in.remaining() == 0 && version == 2;
      if (!in.ok() || in.remaining() != 0) {
        message(conn, "RTDE_REQUEST_PROTOCOL_VERSION needs exactly a uint16 version",
                UrMessageLevel::kError);
      }
      if (ok) s.negotiated = true;
      return reply(conn, kRequestProtocolVersion, std::string(1, ok ? '\1' : '\0'));
    }
    case kGetUrControlVersion: {
      const UrVersion& v = controller_.options().version;
      ByteWriter w;
      w.u32(v.major);
      w.u32(v.minor);
      w.u32(v.bugfix);
      w.u32(v.build);
      return reply(conn, kGetUrControlVersion, w.str());
    }
    case kTextMessage:
      return;  // a client's message goes to the controller's log, which is not emulated
    case kSetupOutputs:
      return setupOutputs(conn, s, payload);
    case kSetupInputs:
      return setupInputs(conn, s, payload);
    case kStart: {
      const bool ok = payload.empty() && s.negotiated && (s.output || !s.inputs.empty());
      if (!ok) {
        message(conn,
                payload.empty() ? "RTDE start refused: negotiate protocol 2 and set up a recipe "
                                  "first"
                                : "RTDE_CONTROL_PACKAGE_START takes no payload",
                UrMessageLevel::kError);
      } else {
        s.started = true;
        s.next_publish_s = -1.0;  // the next cycle, then at the recipe's frequency
      }
      return reply(conn, kStart, std::string(1, ok ? '\1' : '\0'));
    }
    case kPause:
      s.started = false;
      return reply(conn, kPause, std::string(1, '\1'));
    case kDataPackage:
      return dataPackage(conn, s, payload);
    default:
      message(conn, fmt::format("RTDE package type {} is unknown; it is ignored", type),
              UrMessageLevel::kError);
  }
}

void RtdeServer::setupOutputs(int conn, Session& s, std::string_view payload) {
  ByteReader in(payload);
  const double frequency_hz = in.f64();
  const std::string_view names = in.rest();
  std::string problem;
  if (!in.ok()) problem = "RTDE output setup needs a frequency (double) and variable names";
  if (problem.empty() && !s.negotiated) problem = "negotiate RTDE protocol version 2 first";
  if (problem.empty() && s.started) problem = "pause the synchronization before a new setup";
  if (problem.empty() && !(frequency_hz > 0.0 && frequency_hz <= kMaxFrequency_hz)) {
    problem = fmt::format("RTDE output frequency {} Hz is outside (0, 500] Hz", frequency_hz);
  }
  if (problem.empty() && (names.empty() || names.size() > kMaxNamesBytes)) {
    problem = "RTDE output setup needs 1 to 2048 bytes of comma-separated variable names";
  }
  OutputRecipe recipe;
  recipe.frequency_hz = frequency_hz;
  std::string types;
  bool all_found = true;
  for (std::string_view name : splitNames(names)) {
    if (!types.empty()) types += ',';
    auto field = rtdeOutputField(name);
    if (!field) {
      types += "NOT_FOUND";
      all_found = false;
      continue;
    }
    types += rtdeTypeName(field->type);
    recipe.payload_size += rtdeTypeSize(field->type);
    recipe.fields.push_back(std::move(*field));
  }
  std::uint8_t id = 0;
  if (problem.empty() && all_found) {
    id = s.next_output_id++;
    recipe.id = id;
    s.output = std::move(recipe);
  }
  if (!problem.empty()) message(conn, problem, UrMessageLevel::kError);
  ByteWriter w;
  w.u8(id);
  w.bytes(types);
  reply(conn, kSetupOutputs, w.str());
}

void RtdeServer::setupInputs(int conn, Session& s, std::string_view payload) {
  std::string problem;
  if (!s.negotiated) problem = "negotiate RTDE protocol version 2 first";
  if (problem.empty() && s.started) problem = "pause the synchronization before a new setup";
  if (problem.empty() && (payload.empty() || payload.size() > kMaxNamesBytes)) {
    problem = "RTDE input setup needs 1 to 2048 bytes of comma-separated variable names";
  }
  InputRecipe recipe;
  std::string types;
  bool usable = true;
  for (std::string_view name : splitNames(payload)) {
    if (!types.empty()) types += ',';
    auto field = rtdeInputField(name);
    if (!field) {
      types += "NOT_FOUND";
      usable = false;
      continue;
    }
    auto owner = input_owner_.find(field->name);
    if (owner != input_owner_.end() && owner->second != conn) {
      types += "IN_USE";
      usable = false;
      continue;
    }
    types += rtdeTypeName(field->type);
    recipe.payload_size += rtdeTypeSize(field->type);
    recipe.fields.push_back(std::move(*field));
  }
  std::uint8_t id = 0;
  if (problem.empty() && usable && s.next_input_id != 0) {
    id = s.next_input_id++;
    for (const RtdeField& f : recipe.fields) input_owner_[f.name] = conn;
    s.inputs[id] = std::move(recipe);
  }
  if (!problem.empty()) message(conn, problem, UrMessageLevel::kError);
  ByteWriter w;
  w.u8(id);
  w.bytes(types);
  reply(conn, kSetupInputs, w.str());
}

void RtdeServer::dataPackage(int conn, Session& s, std::string_view payload) {
  if (payload.empty()) {
    return message(conn, "RTDE data package without a recipe id; it is ignored",
                   UrMessageLevel::kError);
  }
  const auto id = static_cast<std::uint8_t>(payload[0]);
  auto it = s.inputs.find(id);
  if (it == s.inputs.end()) {
    return message(conn,
                   fmt::format("RTDE data package for input recipe {}, which was never set "
                               "up; it is ignored",
                               id),
                   UrMessageLevel::kError);
  }
  const InputRecipe& recipe = it->second;
  if (payload.size() - 1 != recipe.payload_size) {
    return message(conn,
                   fmt::format("RTDE data package for input recipe {} has {} bytes of "
                               "data, the recipe needs {}; it is ignored",
                               id, payload.size() - 1, recipe.payload_size),
                   UrMessageLevel::kError);
  }
  if (!s.started) {
    if (!s.warned_paused_input) {
      message(conn, "RTDE inputs are ignored until the synchronization is started",
              UrMessageLevel::kWarning);
      s.warned_paused_input = true;
    }
    return;
  }
  controller_.writeInputs([&](UrRegisters& regs) {
    ByteReader in(payload.substr(1));
    for (const RtdeField& f : recipe.fields) decodeRtdeInput(f, in, regs);
  });
}

void RtdeServer::publish(const UrControllerState& state) {
  std::lock_guard lock(mutex_);
  if (silent_) return;
  const double t = state.timestamp_s;
  sockets_->releaseDue(t);
  for (auto& [conn, s] : sessions_) {
    if (!s.started || !s.output || t + 1e-9 < s.next_publish_s) continue;
    const double period = 1.0 / s.output->frequency_hz;
    s.next_publish_s = s.next_publish_s < 0.0 ? t + period : s.next_publish_s + period;
    if (s.next_publish_s <= t) s.next_publish_s = t + period;
    ByteWriter w;
    w.u8(s.output->id);
    for (const RtdeField& f : s.output->fields) encodeRtdeField(f, state, w);
    (void)sockets_->sendIfRoom(conn, rtdePackage(kDataPackage, w.str()), kMaxPendingBytes);
  }
}

void RtdeServer::broadcast(const UrTextMessage& m) {
  std::lock_guard lock(mutex_);
  for (const auto& [conn, s] : sessions_) message(conn, m.text, m.level, m.source);
}

void RtdeServer::floodTextMessages(int count, UrMessageLevel level) {
  std::lock_guard lock(mutex_);
  for (const auto& [conn, s] : sessions_) {
    for (int i = 0; i < count; ++i) {
      message(conn, fmt::format("flood message {} of {}", i + 1, count), level, "Controller");
    }
  }
}

void RtdeServer::sendMalformed(MalformedRtde kind) {
  std::lock_guard lock(mutex_);
  for (const auto& [conn, s] : sessions_) {
    std::string bytes;
    switch (kind) {
      case MalformedRtde::kTruncatedData: {
        const std::size_t full = s.output ? s.output->payload_size : 8;
        std::string payload(1, static_cast<char>(s.output ? s.output->id : 1));
        payload.append(full / 2, '\0');
        bytes = rtdePackage(kDataPackage, payload);
        break;
      }
      case MalformedRtde::kBadSize:
        bytes = std::string("\x00\x02", 2) + static_cast<char>(kDataPackage);
        break;
      case MalformedRtde::kUnknownType:
        bytes = rtdePackage(0x58, std::string(4, '\0'));
        break;
      case MalformedRtde::kUnknownRecipe:
        bytes = rtdePackage(kDataPackage, std::string(1, '\xfa') + std::string(8, '\0'));
        break;
    }
    sockets_->send(conn, std::move(bytes));
  }
}

}  // namespace rfgrasp::sim
