// End to end on an emulated real cell: rfgraspd with cell.hardware real, its UR driver talking
// RTDE, URScript and the dashboard protocol, its Robotiq driver Modbus, its camera driver DDS
// and its reader driver LLRP to the protocol emulators of the simulated cell. The same retrieve
// as on the simulated cell, and the faults a real arm has.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/e2e/daemon_fixture.hpp"
#include "tests/e2e/task_checks.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;

class EmulatedCellE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override { return emulatedRealCell("tcp"); }
};

class EmulatedRtuCellE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override { return emulatedRealCell("rtu"); }
};

TEST_F(EmulatedCellE2eTest, RetrievePutsTheTargetIntoTheBinThroughTheRealDrivers) {
  auto cell = daemon_->get("/v1/cell");
  ASSERT_TRUE(cell);
  EXPECT_EQ(json::parse(cell->body)["hardware"], "real") << cell->body;
  expectRetrieveIntoTheBin(*daemon_);
  // The drivers said what they connected to.
  const std::string log = daemon_->log();
  EXPECT_NE(log.find("UR arm: control program running"), std::string::npos) << log;
  EXPECT_NE(log.find("gripper: Robotiq 2F-85 activated"), std::string::npos) << log;
}

TEST_F(EmulatedRtuCellE2eTest, RetrieveWithTheGripperOnAModbusRtuLine) {
  expectRetrieveIntoTheBin(*daemon_);
}

TEST_F(EmulatedCellE2eTest, EmergencyStopHaltsTheArmAndAResetBringsTheProgramBack) {
  const std::string id = daemon_->submit({{"kind", "retrieve"}, {"epc", kTargetEpc}});
  ASSERT_FALSE(id.empty());
  daemon_->waitTask(id, 120, [](const json& t) {
    return finished(t) || t.value("phase", "") == "exploring" || t.value("phase", "") == "grasping";
  });
  auto stop = daemon_->post("/v1/cell/estop");
  ASSERT_TRUE(stop);
  ASSERT_EQ(stop->status, 200) << stop->body;
  const json t = daemon_->waitTask(id, 120, finished);
  EXPECT_NE(t.value("state", ""), "succeeded") << t.dump(2);
  auto reset = daemon_->post("/v1/cell/reset");
  ASSERT_TRUE(reset);
  EXPECT_EQ(reset->status, 200) << reset->body;
  // The arm serves again: the same retrieve runs to its end.
  const auto run = runTask(*daemon_, {{"kind", "retrieve"}, {"epc", kTargetEpc}});
  EXPECT_EQ(run.task.value("state", ""), "succeeded") << run.task.dump(2);
}

class RealCellWithoutEmulatorE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o = emulatedRealCell("tcp");
    o.devices_yaml =
        "arm: {driver: ur_rtde, host: 127.0.0.1, rtde_port: 1, connect_timeout_s: 0.5}\n"
        "gripper: {driver: robotiq_2f85, tcp: {host: 127.0.0.1}}\n"
        "camera: {driver: realsense_ros}\n";
    return o;
  }
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / "rfgrasp-e2e-real-no-emulator";
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    daemon_ = std::make_unique<Daemon>(dir_, freePort(), cellOptions());
  }
};

TEST_F(RealCellWithoutEmulatorE2eTest, AnArmThatDoesNotAnswerIsAStartUpErrorNamingIt) {
  EXPECT_FALSE(daemon_->start());
  EXPECT_NE(daemon_->exitStatus(), 0);
  EXPECT_NE(daemon_->log().find("arm (ur_rtde): RTDE: cannot connect to 127.0.0.1:1"),
            std::string::npos)
      << daemon_->log();
}

}  // namespace
}  // namespace rfgrasp::e2e
