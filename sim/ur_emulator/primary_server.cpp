#include "sim/ur_emulator/primary_server.hpp"

#include <cmath>

#include "sim/ur_emulator/byte_codec.hpp"
#include "sim/ur_emulator/urscript_lexer.hpp"

namespace rfgrasp::sim {
namespace {

constexpr std::size_t kMaxProgram = 1 << 20;
constexpr std::int8_t kSourceController = -2;

bool blank(std::string_view line) {
  for (char c : line) {
    if (c == '#') return true;
    if (c != ' ' && c != '\t' && c != '\r') return false;
  }
  return true;
}

}  // namespace

Expected<std::unique_ptr<PrimaryServer>> PrimaryServer::create(Controller& controller,
                                                               const std::string& host,
                                                               int primary_port,
                                                               int secondary_port) {
  auto sockets =
      SocketServer::create("primary/secondary interface", host, {primary_port, secondary_port});
  if (!sockets) return std::unexpected(sockets.error());
  std::unique_ptr<PrimaryServer> server(new PrimaryServer(controller, std::move(*sockets)));
  PrimaryServer* self = server.get();
  controller.addMessageListener([self](const UrTextMessage& m) { self->onMessage(m); });
  return server;
}

PrimaryServer::PrimaryServer(Controller& controller, std::unique_ptr<SocketServer> sockets)
    : controller_(controller), sockets_(std::move(sockets)) {}

PrimaryServer::~PrimaryServer() { stop(); }

void PrimaryServer::start() {
  SocketServer::Handlers h;
  h.on_connect = [this](int conn, std::size_t) {
    std::lock_guard lock(mutex_);
    collectors_[conn];
    if (!silent_) sockets_->send(conn, versionMessage());
  };
  h.on_data = [this](int conn, std::string& buffer) { onData(conn, buffer); };
  h.on_disconnect = [this](int conn) {
    std::lock_guard lock(mutex_);
    collectors_.erase(conn);
  };
  sockets_->start(std::move(h));
}

void PrimaryServer::stop() { sockets_->stop(); }
int PrimaryServer::primaryPort() const { return sockets_->port(0); }
int PrimaryServer::secondaryPort() const { return sockets_->port(1); }

void PrimaryServer::setSilent(bool silent) {
  std::lock_guard lock(mutex_);
  silent_ = silent;
}

void PrimaryServer::dropConnections() { sockets_->closeAll(); }

void PrimaryServer::onData(int conn, std::string& buffer) {
  std::lock_guard lock(mutex_);
  Collector& c = collectors_[conn];
  std::size_t nl;
  while ((nl = buffer.find('\n')) != std::string::npos) {
    const std::string line = buffer.substr(0, nl);
    buffer.erase(0, nl + 1);
    if (c.depth == 0 && c.program.empty() && blank(line)) continue;
    const int change = urscript::blockDepthChange(line);
    c.program += line;
    c.program += '\n';
    c.depth += change;
    // A program ends at its outer `end`; a line outside any block is a program by itself.
    if (c.depth <= 0) {
      controller_.submitScript(std::move(c.program));
      c = Collector{};
    } else if (c.program.size() > kMaxProgram) {
      controller_.submitScript(std::move(c.program));  // the compiler reports the missing end
      c = Collector{};
    }
  }
}

std::string PrimaryServer::robotMessage(std::uint8_t type, const std::string& body) const {
  ByteWriter w;
  w.i32(0);  // size, patched below
  w.u8(kRobotMessage);
  w.u64(static_cast<std::uint64_t>(std::llround(controller_.time_s() * 1e6)));  // µs
  w.i8(kSourceController);
  w.u8(type);
  w.bytes(body);
  w.patchI32(0, static_cast<std::int32_t>(w.size()));
  return w.take();
}

std::string PrimaryServer::versionMessage() const {
  const UrVersion& v = controller_.options().version;
  const std::string project = "URControl";
  ByteWriter w;
  w.i8(static_cast<std::int8_t>(project.size()));
  w.bytes(project);
  w.u8(static_cast<std::uint8_t>(v.major));
  w.u8(static_cast<std::uint8_t>(v.minor));
  w.i32(static_cast<std::int32_t>(v.bugfix));
  w.i32(static_cast<std::int32_t>(v.build));
  w.bytes("emulated");
  return robotMessage(kVersionType, w.str());
}

void PrimaryServer::onMessage(const UrTextMessage& m) {
  std::string package;
  if (m.script_line >= 0) {
    ByteWriter w;
    w.i32(m.script_line);
    w.i32(0);  // column: not tracked
    w.bytes(m.text);
    package = robotMessage(kRuntimeExceptionType, w.str());
  } else {
    package = robotMessage(kTextType, m.text);
  }
  std::lock_guard lock(mutex_);
  if (silent_) return;
  for (int conn : sockets_->connections()) sockets_->send(conn, package);
}

}  // namespace rfgrasp::sim
