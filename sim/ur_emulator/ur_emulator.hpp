#pragma once
// A protocol emulator of a UR e-Series controller, backed by the simulated cell: the RTDE
// interface, the primary and secondary interfaces (URScript in), the dashboard server, and a
// controller that runs the URScript it receives on the simulated arm. It is the test bench of
// the real UR driver and shares no code with it. See README.md for what is and is not emulated.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/ur_emulator/controller.hpp"
#include "sim/ur_emulator/rtde_server.hpp"
#include "sim/ur_emulator/ur_types.hpp"

namespace rfgrasp::sim {

class DashboardServer;
class PrimaryServer;

struct UrEmulatorOptions {
  /// Where the interfaces listen (an IPv4 address or name).
  std::string host = "127.0.0.1";
  /// The controller's ports; 0 picks a free one (read it back with the port accessors).
  int rtde_port = 30004;
  int primary_port = 30001;
  int secondary_port = 30002;
  int dashboard_port = 29999;
  /// Controller time, modes, remote control, versions (ControllerOptions). Defaults: real
  /// time, the robot already RUNNING (brakes released), in remote control.
  ControllerOptions controller;
};

class UrEmulator {
 public:
  /// Binds every interface and starts the controller. `cell` must outlive the emulator.
  /// Errors: a port in use or a host that does not resolve (the message names which), a
  /// time_scale that is not positive.
  static Expected<std::unique_ptr<UrEmulator>> start(SimCell& cell,
                                                     const UrEmulatorOptions& options);
  ~UrEmulator();
  UrEmulator(const UrEmulator&) = delete;
  UrEmulator& operator=(const UrEmulator&) = delete;

  // The bound ports.
  [[nodiscard]] int rtdePort() const;
  [[nodiscard]] int primaryPort() const;
  [[nodiscard]] int secondaryPort() const;
  [[nodiscard]] int dashboardPort() const;

  // Fault injection.
  /// A protective stop now, as a collision would cause (the arm stops, the program stops).
  void triggerProtectiveStop(std::string reason = "injected by the test");
  void pressEmergencyStop();
  /// Releases the button: safety NORMAL, the arm powered off (power on, brake release next).
  void releaseEmergencyStop();
  void setRemoteControl(bool remote_control);
  /// Closes every client connection of every interface; the program keeps running.
  void dropConnections();
  /// No RTDE packages, dashboard replies or primary messages while set; sockets stay open.
  void setSilent(bool silent);
  /// RTDE request replies and dashboard replies leave `delay_s` controller seconds late.
  void setReplyDelay(double delay_s);
  void sendMalformedRtde(MalformedRtde kind);
  /// `count` RTDE text messages to every RTDE client at once.
  void floodTextMessages(int count, UrMessageLevel level = UrMessageLevel::kWarning);

  // Accessors for tests.
  [[nodiscard]] hw::JointState jointState() const;
  [[nodiscard]] ControllerStatus status() const;
  /// The state the last control cycle published (registers, modes, poses).
  [[nodiscard]] UrControllerState controllerState() const;
  [[nodiscard]] double controllerTime_s() const;
  /// Every script received on the primary and secondary interfaces, oldest first.
  [[nodiscard]] std::vector<std::string> receivedScripts() const;
  /// Every message the controller emitted (errors, safety events, textmsg), oldest first.
  [[nodiscard]] std::vector<UrTextMessage> messages() const;
  [[nodiscard]] int rtdeClientCount() const;
  /// Runs a script as if received on the secondary interface.
  void submitScript(std::string text);
  /// The dashboard's reply to a command, without a socket.
  std::string dashboardCommand(std::string_view command);

 private:
  UrEmulator() = default;
  SimCell* cell_ = nullptr;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<RtdeServer> rtde_;
  std::unique_ptr<DashboardServer> dashboard_;
  std::unique_ptr<PrimaryServer> primary_;
};

}  // namespace rfgrasp::sim
