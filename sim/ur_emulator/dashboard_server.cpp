#include "sim/ur_emulator/dashboard_server.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace rfgrasp::sim {
namespace {

constexpr std::size_t kMaxLine = 4096;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

Expected<std::unique_ptr<DashboardServer>> DashboardServer::create(Controller& controller,
                                                                   const std::string& host,
                                                                   int port) {
  auto sockets = SocketServer::create("dashboard server", host, {port});
  if (!sockets) return std::unexpected(sockets.error());
  std::unique_ptr<DashboardServer> server(new DashboardServer(controller, std::move(*sockets)));
  DashboardServer* self = server.get();
  controller.addStateListener([self](const UrControllerState& s) {
    std::lock_guard lock(self->mutex_);
    if (!self->silent_) self->sockets_->releaseDue(s.timestamp_s);
  });
  return server;
}

DashboardServer::DashboardServer(Controller& controller, std::unique_ptr<SocketServer> sockets)
    : controller_(controller), sockets_(std::move(sockets)) {}

DashboardServer::~DashboardServer() { stop(); }

void DashboardServer::start() {
  SocketServer::Handlers h;
  h.on_connect = [this](int conn, std::size_t) { send(conn, std::string(kGreeting)); };
  h.on_data = [this](int conn, std::string& buffer) { onData(conn, buffer); };
  sockets_->start(std::move(h));
}

void DashboardServer::stop() { sockets_->stop(); }
int DashboardServer::port() const { return sockets_->port(0); }

void DashboardServer::setSilent(bool silent) {
  std::lock_guard lock(mutex_);
  silent_ = silent;
}

void DashboardServer::setReplyDelay(double delay_s) {
  std::lock_guard lock(mutex_);
  reply_delay_s_ = std::max(0.0, delay_s);
}

void DashboardServer::dropConnections() { sockets_->closeAll(); }

void DashboardServer::send(int conn, std::string line) {
  std::lock_guard lock(mutex_);
  if (silent_) return;
  if (reply_delay_s_ > 0.0) {
    sockets_->sendAt(conn, std::move(line) + "\n", controller_.time_s() + reply_delay_s_);
  } else {
    sockets_->send(conn, std::move(line) + "\n");
  }
}

void DashboardServer::onData(int conn, std::string& buffer) {
  std::size_t nl;
  while ((nl = buffer.find('\n')) != std::string::npos) {
    const std::string line = buffer.substr(0, nl);
    buffer.erase(0, nl + 1);
    const std::string reply = answer(line);
    send(conn, reply);
    if (lower(trim(line)) == "quit") {
      sockets_->closeAfterFlush(conn);
      return;
    }
  }
  if (buffer.size() > kMaxLine) {
    // A line this long is no command; answer it as the controller answers nonsense.
    send(conn, fmt::format("could not understand: '{}'", buffer.substr(0, 64)));
    buffer.clear();
  }
}

std::string DashboardServer::answer(std::string_view raw) {
  const std::string_view command = trim(raw);
  const std::string c = lower(command);
  const ControllerStatus st = controller_.status();
  using Request = Controller::Request;
  const bool remote = st.remote_control;

  if (c == "robotmode") return fmt::format("Robotmode: {}", toString(st.robot_mode));
  if (c == "safetymode") return fmt::format("Safetymode: {}", toString(st.safety_mode));
  if (c == "safetystatus") return fmt::format("Safetystatus: {}", toString(st.safety_mode));
  if (c == "programstate") {
    return fmt::format("{} {}", toString(st.runtime_state), st.program_name);
  }
  if (c == "running") {
    return fmt::format("Program running: {}",
                       st.runtime_state == UrRuntimeState::kPlaying ? "true" : "false");
  }
  if (c == "is in remote control") return remote ? "true" : "false";
  if (c == "polyscopeversion") {
    const UrVersion& v = controller_.options().version;
    return fmt::format("URSoftware {}.{}.{}.{} (emulated)", v.major, v.minor, v.bugfix, v.build);
  }
  if (c == "version") {
    const UrVersion& v = controller_.options().version;
    return fmt::format("{}.{}.{}.{}", v.major, v.minor, v.bugfix, v.build);
  }
  if (c == "get loaded program") return "No program loaded";
  if (c == "close safety popup") return "closing safety popup";
  if (c == "close popup") return "closing popup";
  if (c == "quit") return "Disconnected";

  // Action commands: refused in local control.
  const bool action = c == "power on" || c == "power off" || c == "brake release" ||
                      c == "unlock protective stop" || c == "stop" || c == "play" || c == "pause" ||
                      c.starts_with("load ");
  if (action && !remote) return std::string(kNotInRemote);
  if (c == "power on") {
    controller_.request(Request::kPowerOn);
    return "Powering on";
  }
  if (c == "power off") {
    controller_.request(Request::kPowerOff);
    return "Powering off";
  }
  if (c == "brake release") {
    controller_.request(Request::kBrakeRelease);
    return "Brake releasing";
  }
  if (c == "unlock protective stop") {
    if (st.safety_mode == UrSafetyMode::kProtectiveStop &&
        st.time_s - st.protective_stop_time_s < Controller::kUnlockDelay_s - 1e-9) {
      return "Cannot unlock protective stop until 5s after occurrence. Always inspect cause of "
             "protective stop before unlocking";
    }
    controller_.request(Request::kUnlockProtectiveStop);
    return "Protective stop releasing";
  }
  if (c == "stop") {
    if (st.runtime_state != UrRuntimeState::kPlaying) return "Failed to execute: stop";
    controller_.request(Request::kStopProgram);
    return "Stopped";
  }
  if (c == "play" || c == "pause") return fmt::format("Failed to execute: {}", c);
  if (c.starts_with("load ")) {
    return fmt::format("File not found: {}", trim(command.substr(5)));
  }
  return fmt::format("could not understand: '{}'", command);
}

}  // namespace rfgrasp::sim
