#include "daemon/devices.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>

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

drivers::llrp::LlrpReaderOptions llrpOptions(const config::LlrpReaderConfig& c,
                                             const config::RfConfig& rf) {
  drivers::llrp::LlrpReaderOptions o;
  o.host = c.host;
  o.port = c.port;
  o.connect_timeout_s = c.connect_timeout_s;
  o.transmit_power_dbm = c.transmit_power_dbm;
  o.keepalive_period_s = c.keepalive_period_s;
  for (const auto& a : rf.antennas) o.antennas.push_back({a.port, a.T_W_A});
  o.channel_plan =
      drivers::llrp::ChannelPlan{rf.first_channel_hz, rf.channel_spacing_hz, rf.channel_count};
  return o;
}

drivers::ros_camera::RosCameraOptions rosCameraOptions(const config::RosCameraConfig& c,
                                                       const config::CameraConfig& camera) {
  drivers::ros_camera::RosCameraOptions o;
  o.domain_id = c.domain_id;
  o.localhost_only = c.localhost_only;
  o.color_topic = c.color_topic;
  o.depth_topic = c.depth_topic;
  o.info_topic = c.info_topic;
  o.pair_tolerance_s = c.pair_tolerance_s;
  o.frame_timeout_s = camera.frame_timeout_s;
  o.intrinsics = camera.intrinsics;
  return o;
}

Expected<Devices> connectDevices(const config::CellConfig& cfg, const robot::RobotModel& robot,
                                 sim::SimCell* emulated) {
  const config::DeviceConfig& dc = cfg.devices;
  if (!dc.arm || !dc.gripper || !dc.camera || !dc.reader) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("{}: a real cell needs arm:, gripper:, camera.driver and rf.reader",
                            cfg.source_path));
  }
  Devices d;
  auto arm_options = urArmOptions(*dc.arm, robot.limits());
  auto gripper_options = robotiqOptions(*dc.gripper);
  auto camera_options = rosCameraOptions(*dc.camera, cfg.camera);
  auto reader_options = llrpOptions(*dc.reader, cfg.rf);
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
    // The watchdog counts controller cycles: as many more as the controller runs faster, so
    // that it allows the driver the same wall-clock time as on a real controller.
    arm_options.program.watchdog_cycles =
        static_cast<int>(std::ceil(dc.arm->watchdog_cycles * std::max(1.0, scale)));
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
    sim::RosCameraEmulatorOptions ce;
    const std::string ns = fmt::format("/emulated_{}", ::getpid());
    ce.color_topic = camera_options.color_topic = ns + "/camera/color/image_raw";
    ce.depth_topic = camera_options.depth_topic = ns + "/camera/aligned_depth_to_color/image_raw";
    ce.info_topic = camera_options.info_topic = ns + "/camera/color/camera_info";
    ce.domain_id = camera_options.domain_id;
    ce.localhost_only = camera_options.localhost_only = true;
    // While the simulated world's clock stands, nothing in view moved: the last render serves.
    ce.scene_time_s = [emulated] {
      auto js = emulated->arm().jointState();
      return js ? js->stamp_s : -1.0;
    };
    auto camera = sim::RosCameraEmulator::start(emulated->camera(), ce);
    if (!camera) return std::unexpected(camera.error().withContext("camera node emulator"));
    d.camera_emulator = std::move(*camera);
    sim::LlrpEmulatorOptions le;
    le.port = 0;
    le.channel_plan = {cfg.rf.first_channel_hz, cfg.rf.channel_spacing_hz, cfg.rf.channel_count};
    le.time_scale = scale;
    auto reader = sim::LlrpEmulator::start(emulated->rfReader(), le);
    if (!reader) return std::unexpected(reader.error().withContext("LLRP reader emulator"));
    d.reader_emulator = std::move(*reader);
    reader_options.host = "127.0.0.1";
    reader_options.port = d.reader_emulator->port();
    spdlog::info(
        "emulated devices at {}x: UR controller on 127.0.0.1 (RTDE {}, secondary {}, "
        "dashboard {}), Robotiq 2F-85 on {}",
        scale, arm_options.rtde_port, arm_options.script_port, arm_options.dashboard_port,
        rtu ? d.gripper_emulator->rtuDevice()
            : fmt::format("127.0.0.1:{}", d.gripper_emulator->tcpPort()));
    spdlog::info("emulated camera node on DDS domain {}: {}; LLRP reader on 127.0.0.1:{}",
                 ce.domain_id, ce.color_topic, reader_options.port);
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
  auto camera = drivers::ros_camera::RosCamera::connect(camera_options);
  if (!camera) return std::unexpected(camera.error().withContext("camera (realsense_ros)"));
  d.camera = std::move(*camera);
  if (auto ok = d.camera->waitForFrames(5.0); !ok) {
    spdlog::warn("{}; captures fail until frames arrive", ok.error().message);
  }
  auto reader = drivers::llrp::LlrpReader::connect(reader_options);
  if (!reader) return std::unexpected(reader.error().withContext("RFID reader (llrp)"));
  d.reader = std::move(*reader);
  spdlog::info("arm: UR controller {} at {}; gripper: Robotiq 2F-85 activated",
               d.arm->status().controller_version, arm_options.host);
  return d;
}

Expected<void> armReady(const hw::Arm& arm) {
  if (const hw::Fault f = arm.fault(); f.active()) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("arm: {}: {} (clear its cause, then POST /v1/cell/reset)",
                            hw::toString(f.kind), f.message));
  }
  return {};
}

Expected<void> devicesReady(Devices& d, double camera_stale_s) {
  if (d.arm) {
    if (auto ok = armReady(*d.arm); !ok) return ok;
  }
  if (d.gripper) {
    auto g = d.gripper->state();
    if (!g) return fail(ErrorCode::kUnavailable, "gripper: " + g.error().message);
    if (g->fault.active()) {
      return fail(ErrorCode::kUnavailable,
                  fmt::format("gripper: {}: {}", hw::toString(g->fault.kind), g->fault.message));
    }
  }
  if (d.reader) {
    if (!d.reader->connected()) {
      return fail(ErrorCode::kUnavailable,
                  "RF reader: not connected (the next read cycle reconnects; check the reader's "
                  "power and network)");
    }
    if (auto lost = d.reader->disconnectedAntennas(); !lost.empty()) {
      return fail(ErrorCode::kUnavailable,
                  fmt::format("RF reader: antenna port {} reported disconnected; check its cable",
                              fmt::join(lost, ", ")));
    }
  }
  if (d.camera) {
    const double age_s = d.camera->secondsSinceLastFrame();
    if (!(age_s <= camera_stale_s)) {
      return fail(
          ErrorCode::kUnavailable,
          std::isinf(age_s)
              ? std::string("camera: no frame has arrived; is the camera node running "
                            "and on the configured ROS domain and topics?")
              : fmt::format("camera: no frame for {:.1f} s; is the camera node running?", age_s));
    }
  }
  return {};
}

}  // namespace rfgrasp::daemon
