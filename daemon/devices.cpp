#include "daemon/devices.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace rfgrasp::daemon {

drivers::ur::UrArmOptions urArmOptions(const config::UrArmConfig& c, const JointLimits& limits) {
  drivers::ur::UrArmOptions o;
  o.host = c.host;
  o.rtde_port = c.rtde_port;
  o.script_port = c.script_port;
  o.dashboard_port = c.dashboard_port;
  o.connect_timeout_s = c.connect_timeout_s;
  o.state_timeout_s = c.state_timeout_s;
  o.dashboard_timeout_s = c.dashboard_timeout_s;
  o.reset_timeout_s = c.reset_timeout_s;
  o.power_on_at_start = c.power_on_at_start;
  o.program.lookahead_s = c.servo_lookahead_s;
  o.program.gain = c.servo_gain;
  o.program.stop_deceleration_rad_s2 = c.stop_deceleration_rad_s2;
  o.program.watchdog_cycles = c.watchdog_cycles;
  o.limits = limits;
  return o;
}

drivers::robotiq::Robotiq2F85Options robotiqOptions(const config::RobotiqGripperConfig& c) {
  drivers::robotiq::Robotiq2F85Options o;
  if (c.rtu) {
    drivers::robotiq::RtuTransport rtu;
    rtu.device = c.rtu->device;
    rtu.baud = c.rtu->baud;
    o.transport = rtu;
  } else if (c.tcp) {
    o.transport = drivers::robotiq::TcpTransport{c.tcp->host, c.tcp->port};
  }
  o.unit_id = c.unit_id;
  o.response_timeout_s = c.response_timeout_s;
  o.activation_timeout_s = c.activation_timeout_s;
  o.motion_timeout_s = c.motion_timeout_s;
  return o;
}

Expected<Devices> connectDevices(const config::CellConfig& cfg, const robot::RobotModel& robot,
                                 sim::SimCell* emulated) {
  const config::DeviceConfig& dc = cfg.devices;
  if (!dc.arm || !dc.gripper) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("{}: a real cell needs arm: and gripper: sections", cfg.source_path));
  }
  Devices d;
  auto arm_options = urArmOptions(*dc.arm, robot.limits());
  auto gripper_options = robotiqOptions(*dc.gripper);
  if (dc.emulator) {
    if (emulated == nullptr) {
      return fail(ErrorCode::kInternal, "emulated devices need the simulated cell");
    }
    const double scale = dc.emulator->time_scale;
    sim::UrEmulatorOptions ue;
    ue.rtde_port = ue.primary_port = ue.secondary_port = ue.dashboard_port = 0;
    ue.controller.time_scale = scale;
    auto ur = sim::UrEmulator::start(*emulated, ue);
    if (!ur) return std::unexpected(ur.error().withContext("UR controller emulator"));
    d.arm_emulator = std::move(*ur);
    arm_options.rtde_port = d.arm_emulator->rtdePort();
    arm_options.script_port = d.arm_emulator->secondaryPort();
    arm_options.dashboard_port = d.arm_emulator->dashboardPort();

    sim::RobotiqEmulatorOptions ge;
    const bool rtu = dc.emulator->gripper_link == "rtu";
    ge.tcp = !rtu;
    ge.rtu = rtu;
    // The gripper's own timing (activation takes about a second) at the emulator's pace.
    ge.model.activation_time_s = 1.0 / scale;
    auto gripper = sim::RobotiqEmulator::start(emulated->gripper(), ge);
    if (!gripper) return std::unexpected(gripper.error().withContext("Robotiq 2F-85 emulator"));
    d.gripper_emulator = std::move(*gripper);
    if (rtu) {
      gripper_options.transport = drivers::robotiq::RtuTransport{d.gripper_emulator->rtuDevice()};
    } else {
      gripper_options.transport =
          drivers::robotiq::TcpTransport{"127.0.0.1", d.gripper_emulator->tcpPort()};
    }
    spdlog::info(
        "emulated devices at {}x: UR controller on 127.0.0.1 (RTDE {}, secondary {}, "
        "dashboard {}), Robotiq 2F-85 on {}",
        scale, arm_options.rtde_port, arm_options.script_port, arm_options.dashboard_port,
        rtu ? d.gripper_emulator->rtuDevice()
            : fmt::format("127.0.0.1:{}", d.gripper_emulator->tcpPort()));
  }
  auto arm = drivers::ur::UrArm::connect(arm_options);
  if (!arm) return std::unexpected(arm.error().withContext("arm (ur_rtde)"));
  d.arm = std::move(*arm);
  if (const auto f = d.arm->fault(); f.active()) {
    spdlog::warn("arm: starts in fault ({}); reset the cell once its cause is cleared", f.message);
  }
  auto gripper = drivers::robotiq::Robotiq2F85::connect(gripper_options);
  if (!gripper) return std::unexpected(gripper.error().withContext("gripper (robotiq_2f85)"));
  d.gripper = std::move(*gripper);
  spdlog::info("arm: UR controller {} at {}; gripper: Robotiq 2F-85 activated",
               d.arm->status().controller_version, arm_options.host);
  return d;
}

}  // namespace rfgrasp::daemon
