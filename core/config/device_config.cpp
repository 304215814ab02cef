#include "core/config/device_config.hpp"

#include <fmt/format.h>

namespace rfgrasp::config {

namespace {

NumberCheck port() { return inRange(1, 65535); }

bool loopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1";
}

UrArmConfig readUrArm(MapReader& a) {
  UrArmConfig c;
  c.host = a.string("host", "");
  if (c.host.empty()) a.report("host", "the controller's address is required (e.g. 192.168.1.10)");
  c.rtde_port = a.integer("rtde_port", c.rtde_port, port());
  c.script_port = a.integer("script_port", c.script_port, port());
  c.dashboard_port = a.integer("dashboard_port", c.dashboard_port, port());
  c.connect_timeout_s = a.number("connect_timeout_s", c.connect_timeout_s, inRange(0.1, 120));
  c.state_timeout_s = a.number("state_timeout_s", c.state_timeout_s, inRange(0.01, 5));
  c.servo_lookahead_s = a.number("servo_lookahead_s", c.servo_lookahead_s, inRange(0.03, 0.2));
  c.servo_gain = a.number("servo_gain", c.servo_gain, inRange(100, 2000));
  c.stop_deceleration_rad_s2 =
      a.number("stop_deceleration_rad_s2", c.stop_deceleration_rad_s2, inRange(0.5, 40));
  c.watchdog_cycles = a.integer("watchdog_cycles", c.watchdog_cycles, inRange(5, 5000));
  c.dashboard_timeout_s = a.number("dashboard_timeout_s", c.dashboard_timeout_s, inRange(0.1, 60));
  c.reset_timeout_s = a.number("reset_timeout_s", c.reset_timeout_s, inRange(1, 600));
  c.power_on_at_start = a.boolean("power_on_at_start", c.power_on_at_start);
  return c;
}

RobotiqGripperConfig readRobotiq(MapReader& g) {
  RobotiqGripperConfig c;
  c.unit_id = g.integer("unit_id", c.unit_id, inRange(1, 247));
  c.response_timeout_s = g.number("response_timeout_s", c.response_timeout_s, inRange(0.01, 10));
  c.activation_timeout_s =
      g.number("activation_timeout_s", c.activation_timeout_s, inRange(0.1, 60));
  c.motion_timeout_s = g.number("motion_timeout_s", c.motion_timeout_s, inRange(0.1, 60));
  if (g.has("rtu")) {
    MapReader r = g.child("rtu");
    RobotiqGripperConfig::Rtu rtu;
    rtu.device = r.string("device", "");
    if (rtu.device.empty()) r.report("device", "the serial device is required (e.g. a USB tty)");
    rtu.baud = r.integer("baud", rtu.baud, inRange(1200, 1000000));
    r.finish();
    c.rtu = rtu;
  }
  if (g.has("tcp")) {
    MapReader t = g.child("tcp");
    RobotiqGripperConfig::Tcp tcp;
    tcp.host = t.string("host", "");
    if (tcp.host.empty()) t.report("host", "the Modbus TCP gateway's address is required");
    tcp.port = t.integer("port", tcp.port, port());
    t.finish();
    c.tcp = tcp;
  }
  if (c.rtu.has_value() == c.tcp.has_value()) {
    g.report("rtu", "expected exactly one of rtu: {device, baud} and tcp: {host, port}");
  }
  return c;
}

}  // namespace

std::optional<LlrpReaderConfig> readRfReader(MapReader& rf, bool real_hardware) {
  if (!rf.has("reader")) {
    if (real_hardware) {
      rf.report("reader",
                "cell.hardware is real: the RFID reader is required, e.g. reader: "
                "{driver: llrp, host: 192.168.1.20}");
    }
    return std::nullopt;
  }
  MapReader r = rf.child("reader");
  const bool llrp = r.choice("driver", "", {"llrp"}) == "llrp";
  LlrpReaderConfig c;
  c.host = r.string("host", "");
  if (c.host.empty()) r.report("host", "the reader's address is required (e.g. 192.168.1.20)");
  c.port = r.integer("port", c.port, port());
  c.transmit_power_dbm = r.number("transmit_power_dbm", c.transmit_power_dbm, inRange(0, 36));
  c.keepalive_period_s = r.number("keepalive_period_s", c.keepalive_period_s, inRange(0, 60));
  c.connect_timeout_s = r.number("connect_timeout_s", c.connect_timeout_s, inRange(0.1, 60));
  r.finish();
  return llrp ? std::optional(c) : std::nullopt;
}

std::optional<RosCameraConfig> readCameraDriver(MapReader& camera, bool real_hardware) {
  if (!camera.has("driver")) {
    if (real_hardware) {
      camera.report("driver",
                    "cell.hardware is real: the camera's driver is required, e.g. "
                    "driver: realsense_ros with ros: {domain_id: 0}");
    }
    if (camera.has("ros")) camera.report("ros", "set driver: realsense_ros to use it");
    return std::nullopt;
  }
  const std::string driver = camera.choice("driver", "realsense_ros", {"realsense_ros"});
  RosCameraConfig c;
  MapReader r = camera.child("ros");
  c.domain_id = r.integer("domain_id", c.domain_id, inRange(0, 232));
  c.localhost_only = r.boolean("localhost_only", c.localhost_only);
  c.color_topic = r.string("color_topic", c.color_topic);
  c.depth_topic = r.string("depth_topic", c.depth_topic);
  c.info_topic = r.string("info_topic", c.info_topic);
  for (const auto& [key, topic] : {std::pair{"color_topic", c.color_topic},
                                   {"depth_topic", c.depth_topic},
                                   {"info_topic", c.info_topic}}) {
    if (!topic.starts_with("/")) r.report(key, "expected an absolute ROS 2 topic name");
  }
  c.pair_tolerance_s = r.number("pair_tolerance_s", c.pair_tolerance_s, inRange(0, 1));
  r.finish();
  return driver == "realsense_ros" ? std::optional(c) : std::nullopt;
}

DeviceConfig readDeviceConfig(MapReader& root, bool real_hardware) {
  DeviceConfig d;
  const bool has_arm = root.has("arm"), has_gripper = root.has("gripper");
  if (real_hardware && !has_arm) {
    root.report("arm",
                "cell.hardware is real: an arm is required, e.g. arm: {driver: ur_rtde, "
                "host: 192.168.1.10}");
  }
  if (real_hardware && !has_gripper) {
    root.report("gripper",
                "cell.hardware is real: a gripper is required, e.g. gripper: {driver: "
                "robotiq_2f85, rtu: {device: /dev/ttyUSB0}}");
  }
  if (has_arm) {
    MapReader a = root.child("arm");
    if (a.choice("driver", "", {"ur_rtde"}) == "ur_rtde") d.arm = readUrArm(a);
    a.finish();
  }
  if (has_gripper) {
    MapReader g = root.child("gripper");
    if (g.choice("driver", "", {"robotiq_2f85"}) == "robotiq_2f85") d.gripper = readRobotiq(g);
    g.finish();
  }
  if (root.has("emulator")) {
    MapReader e = root.child("emulator");
    EmulatorConfig c;
    c.time_scale = e.number("time_scale", c.time_scale, inRange(0.1, 50));
    c.gripper_link = e.choice("gripper_link", c.gripper_link, {"tcp", "rtu"});
    e.finish();
    if (!real_hardware) {
      root.report("emulator", "the emulators stand in for real devices: set cell.hardware: real");
    }
    if (d.arm && !loopback(d.arm->host)) {
      root.report("emulator", fmt::format("the emulators serve this host only, but arm.host is "
                                          "'{}': use 127.0.0.1",
                                          d.arm->host));
    }
    d.emulator = c;
  }
  return d;
}

}  // namespace rfgrasp::config
