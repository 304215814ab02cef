#include "core/config/device_config.hpp"

#include <gtest/gtest.h>

#include "core/config/cell_config.hpp"

namespace rfgrasp::config {
namespace {

const std::string kBase = std::string(RFGRASP_SOURCE_DIR) + "/configs/cells";

Expected<CellConfig> parse(const std::string& yaml) {
  return parseCellConfig(yaml, "test.yaml", kBase);
}

std::string errorOf(const std::string& yaml) {
  auto r = parse(yaml);
  return r ? std::string("(no error)") : r.error().message;
}

const char* kRealCell = R"(cell: {hardware: real}
arm: {driver: ur_rtde, host: 192.168.1.10, state_timeout_s: 0.05}
gripper: {driver: robotiq_2f85, rtu: {device: /dev/ttyUSB0}}
camera: {driver: realsense_ros, ros: {domain_id: 3}}
rf: {reader: {driver: llrp, host: 192.168.1.20}}
)";

TEST(DeviceConfigTest, RealCellReadsItsArmAndGripper) {
  auto cfg = parse(kRealCell);
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->hardware, HardwareKind::kReal);
  ASSERT_TRUE(cfg->devices.arm);
  EXPECT_EQ(cfg->devices.arm->host, "192.168.1.10");
  EXPECT_EQ(cfg->devices.arm->rtde_port, 30004);
  EXPECT_EQ(cfg->devices.arm->dashboard_port, 29999);
  EXPECT_DOUBLE_EQ(cfg->devices.arm->state_timeout_s, 0.05);
  ASSERT_TRUE(cfg->devices.gripper);
  ASSERT_TRUE(cfg->devices.gripper->rtu);
  EXPECT_FALSE(cfg->devices.gripper->tcp);
  EXPECT_EQ(cfg->devices.gripper->rtu->device, "/dev/ttyUSB0");
  EXPECT_EQ(cfg->devices.gripper->rtu->baud, 115200);
  EXPECT_EQ(cfg->devices.gripper->unit_id, 9);
  EXPECT_FALSE(cfg->devices.emulator);
  ASSERT_TRUE(cfg->devices.camera);
  EXPECT_EQ(cfg->devices.camera->domain_id, 3);
  EXPECT_EQ(cfg->devices.camera->depth_topic, "/camera/camera/aligned_depth_to_color/image_raw");
  ASSERT_TRUE(cfg->devices.reader);
  EXPECT_EQ(cfg->devices.reader->host, "192.168.1.20");
  EXPECT_EQ(cfg->devices.reader->port, 5084);
}

TEST(DeviceConfigTest, SimulatedCellNeedsNoDevices) {
  auto cfg = parse("cell: {hardware: sim}");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_FALSE(cfg->devices.arm);
  EXPECT_FALSE(cfg->devices.gripper);
}

TEST(DeviceConfigTest, ErrorsNameTheKeyAndWhatToWrite) {
  EXPECT_EQ(errorOf("cell: {hardware: real}\narm: {driver: ur_rtde, host: a}\n"
                    "gripper: {driver: robotiq_2f85, tcp: {host: g}}\n"
                    "camera: {driver: realsense_ros}"),
            "test.yaml: rf.reader: cell.hardware is real: the RFID reader is required, e.g. "
            "reader: {driver: llrp, host: 192.168.1.20}");
  EXPECT_EQ(errorOf("rf: {reader: {driver: llrp}}"),
            "test.yaml: rf.reader.host: the reader's address is required (e.g. 192.168.1.20)");
  EXPECT_EQ(errorOf("cell: {hardware: real}\narm: {driver: ur_rtde, host: a}\n"
                    "gripper: {driver: robotiq_2f85, tcp: {host: g}}\n"
                    "rf: {reader: {driver: llrp, host: r}}"),
            "test.yaml: camera.driver: cell.hardware is real: the camera's driver is required, "
            "e.g. driver: realsense_ros with ros: {domain_id: 0}");
  EXPECT_EQ(errorOf("camera: {driver: realsense_ros, ros: {color_topic: color}}"),
            "test.yaml: camera.ros.color_topic: expected an absolute ROS 2 topic name");
  EXPECT_EQ(errorOf("cell: {hardware: real}\ngripper: {driver: robotiq_2f85, tcp: {host: g}}"),
            "test.yaml: arm: cell.hardware is real: an arm is required, e.g. arm: {driver: "
            "ur_rtde, host: 192.168.1.10}");
  EXPECT_EQ(errorOf("cell: {hardware: real}\narm: {driver: ur_rtde, host: a}"),
            "test.yaml: gripper: cell.hardware is real: a gripper is required, e.g. gripper: "
            "{driver: robotiq_2f85, rtu: {device: /dev/ttyUSB0}}");
  EXPECT_EQ(errorOf("arm: {driver: kuka, host: a}"),
            "test.yaml: arm.driver: expected one of ur_rtde, got 'kuka'");
  EXPECT_EQ(errorOf("arm: {driver: ur_rtde}"),
            "test.yaml: arm.host: the controller's address is required (e.g. 192.168.1.10)");
  EXPECT_EQ(errorOf("arm: {driver: ur_rtde, host: a, rtde_port: 70000}"),
            "test.yaml: arm.rtde_port: expected a number in [1, 65535], got '70000'");
  EXPECT_TRUE(errorOf("arm: {driver: ur_rtde, host: a, speed: 3}")
                  .starts_with("test.yaml: arm.speed: unknown key (known keys here: "));
  EXPECT_EQ(errorOf("gripper: {driver: robotiq_2f85}"),
            "test.yaml: gripper.rtu: expected exactly one of rtu: {device, baud} and tcp: "
            "{host, port}");
  EXPECT_EQ(errorOf("gripper: {driver: robotiq_2f85, rtu: {device: a}, tcp: {host: b}}"),
            "test.yaml: gripper.rtu: expected exactly one of rtu: {device, baud} and tcp: "
            "{host, port}");
  EXPECT_EQ(errorOf("gripper: {driver: robotiq_2f85, rtu: {baud: 9600}}"),
            "test.yaml: gripper.rtu.device: the serial device is required (e.g. a USB tty)");
  EXPECT_EQ(errorOf("emulator: {time_scale: 4}"),
            "test.yaml: emulator: the emulators stand in for real devices: set cell.hardware: "
            "real");
  EXPECT_EQ(errorOf(std::string(kRealCell) + "emulator: {time_scale: 4}"),
            "test.yaml: emulator: the emulators serve this host only, but arm.host is "
            "'192.168.1.10': use 127.0.0.1");
}

TEST(DeviceConfigTest, EmulatedCellOnLoopback) {
  auto cfg = parse(R"(cell: {hardware: real}
camera: {driver: realsense_ros}
rf: {reader: {driver: llrp, host: 127.0.0.1}}
arm: {driver: ur_rtde, host: 127.0.0.1}
gripper: {driver: robotiq_2f85, tcp: {host: 127.0.0.1, port: 1502}}
emulator: {time_scale: 4, gripper_link: rtu}
)");
  ASSERT_TRUE(cfg) << cfg.error().message;
  ASSERT_TRUE(cfg->devices.emulator);
  EXPECT_DOUBLE_EQ(cfg->devices.emulator->time_scale, 4.0);
  EXPECT_EQ(cfg->devices.emulator->gripper_link, "rtu");
  EXPECT_EQ(cfg->devices.gripper->tcp->port, 1502);
}

TEST(DeviceConfigTest, TheEmulatedExampleLoads) {
  auto cfg = loadCellConfig(kBase + "/emulated-real.yaml");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->hardware, HardwareKind::kReal);
  ASSERT_TRUE(cfg->devices.arm && cfg->devices.gripper && cfg->devices.emulator);
  EXPECT_EQ(cfg->devices.gripper->tcp->port, 502);
}

TEST(DeviceConfigTest, TheRealCellExampleLoadsWithEveryDevice) {
  auto cfg = loadCellConfig(kBase + "/real-example.yaml");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->hardware, HardwareKind::kReal);
  ASSERT_TRUE(cfg->devices.arm && cfg->devices.gripper && cfg->devices.camera &&
              cfg->devices.reader);
  EXPECT_FALSE(cfg->devices.emulator);
  EXPECT_EQ(cfg->devices.reader->host, "192.168.1.20");
  ASSERT_EQ(cfg->rf.antennas.size(), 4u);
  // Each antenna's boresight points at the table's centre, as the default layout's does.
  for (const auto& a : cfg->rf.antennas) {
    const geometry::Vec3 to_centre =
        (geometry::Vec3(0.65, 0.0, 0.05) - a.T_W_A.translation()).normalized();
    EXPECT_GT(a.T_W_A.linear().col(2).dot(to_centre), 0.999) << "port " << a.port;
  }
  ASSERT_TRUE(cfg->camera.T_F_C.has_value());
}

}  // namespace
}  // namespace rfgrasp::config
