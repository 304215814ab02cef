#include "sim/ur_emulator/ur_emulator.hpp"

#include <fmt/format.h>

#include "sim/ur_emulator/dashboard_server.hpp"
#include "sim/ur_emulator/primary_server.hpp"

namespace rfgrasp::sim {

Expected<std::unique_ptr<UrEmulator>> UrEmulator::start(SimCell& cell,
                                                        const UrEmulatorOptions& options) {
  const ControllerOptions& c = options.controller;
  if (!(c.time_scale > 0.0)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("time_scale {} must be positive (1 is real time)", c.time_scale));
  }
  if (c.power_on_time_s < 0.0 || c.brake_release_time_s < 0.0 ||
      !(c.stop_deceleration_rad_s2 > 0.0)) {
    return fail(ErrorCode::kInvalidArgument,
                "power_on_time_s and brake_release_time_s must be >= 0 and "
                "stop_deceleration_rad_s2 > 0");
  }
  std::unique_ptr<UrEmulator> e(new UrEmulator());
  e->cell_ = &cell;
  e->controller_ = std::make_unique<Controller>(cell, c);
  auto rtde = RtdeServer::create(*e->controller_, options.host, options.rtde_port);
  if (!rtde) return std::unexpected(rtde.error());
  e->rtde_ = std::move(*rtde);
  auto dashboard = DashboardServer::create(*e->controller_, options.host, options.dashboard_port);
  if (!dashboard) return std::unexpected(dashboard.error());
  e->dashboard_ = std::move(*dashboard);
  auto primary = PrimaryServer::create(*e->controller_, options.host, options.primary_port,
                                       options.secondary_port);
  if (!primary) return std::unexpected(primary.error());
  e->primary_ = std::move(*primary);
  e->rtde_->start();
  e->dashboard_->start();
  e->primary_->start();
  e->controller_->start();
  return e;
}

UrEmulator::~UrEmulator() {
  // The controller first: its listeners call into the servers.
  if (controller_) controller_->shutdown();
  if (primary_) primary_->stop();
  if (dashboard_) dashboard_->stop();
  if (rtde_) rtde_->stop();
}

int UrEmulator::rtdePort() const { return rtde_->port(); }
int UrEmulator::primaryPort() const { return primary_->primaryPort(); }
int UrEmulator::secondaryPort() const { return primary_->secondaryPort(); }
int UrEmulator::dashboardPort() const { return dashboard_->port(); }

void UrEmulator::triggerProtectiveStop(std::string reason) {
  controller_->request(Controller::Request::kProtectiveStop, std::move(reason));
}
void UrEmulator::pressEmergencyStop() {
  controller_->request(Controller::Request::kEmergencyStopPress);
}
void UrEmulator::releaseEmergencyStop() {
  controller_->request(Controller::Request::kEmergencyStopRelease);
}
void UrEmulator::setRemoteControl(bool remote_control) {
  controller_->setRemoteControl(remote_control);
}

void UrEmulator::dropConnections() {
  rtde_->dropConnections();
  dashboard_->dropConnections();
  primary_->dropConnections();
}

void UrEmulator::setSilent(bool silent) {
  rtde_->setSilent(silent);
  dashboard_->setSilent(silent);
  primary_->setSilent(silent);
}

void UrEmulator::setReplyDelay(double delay_s) {
  rtde_->setReplyDelay(delay_s);
  dashboard_->setReplyDelay(delay_s);
}

void UrEmulator::sendMalformedRtde(MalformedRtde kind) { rtde_->sendMalformed(kind); }
void UrEmulator::floodTextMessages(int count, UrMessageLevel level) {
  rtde_->floodTextMessages(count, level);
}

hw::JointState UrEmulator::jointState() const {
  auto js = cell_->arm().jointState();
  return js ? *js : hw::JointState{};
}
ControllerStatus UrEmulator::status() const { return controller_->status(); }
UrControllerState UrEmulator::controllerState() const { return controller_->state(); }
double UrEmulator::controllerTime_s() const { return controller_->time_s(); }
std::vector<std::string> UrEmulator::receivedScripts() const {
  return controller_->receivedScripts();
}
std::vector<UrTextMessage> UrEmulator::messages() const { return controller_->messages(); }
int UrEmulator::rtdeClientCount() const { return rtde_->clientCount(); }
void UrEmulator::submitScript(std::string text) { controller_->submitScript(std::move(text)); }
std::string UrEmulator::dashboardCommand(std::string_view command) {
  return dashboard_->answer(command);
}

}  // namespace rfgrasp::sim
