// The UR driver against the UR controller emulator (sim/ur_emulator), over loopback TCP: every
// byte goes through the real protocols, and the emulator shares no code with the driver.
#include "drivers/ur/ur_arm.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

#include "core/hw/trajectory.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/drivers/testing/one_box_scene.hpp"
#include "sim/ur_emulator/ur_emulator.hpp"

namespace rfgrasp::drivers::ur {
namespace {

using geometry::kPi;
using Status = hw::ExecutionResult::Status;

bool waitFor(const std::function<bool()>& done, double timeout_s = 10.0) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

class UrArmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                         "/configs/robots/ur5e_cell.urdf");
    ASSERT_TRUE(m);
    robot_.emplace(std::move(*m));
    scene_ = sim::testing::oneBoxScene("ur-arm-test");
    auto cell = sim::SimCell::create(scene_, *robot_, {});
    ASSERT_TRUE(cell) << cell.error().message;
    cell_ = std::move(*cell);
    sim::UrEmulatorOptions eo;
    eo.rtde_port = eo.primary_port = eo.secondary_port = eo.dashboard_port = 0;
    eo.controller.time_scale = 10.0;
    adjust(eo);
    auto emu = sim::UrEmulator::start(*cell_, eo);
    ASSERT_TRUE(emu) << emu.error().message;
    emu_ = std::move(*emu);
    options_.host = "127.0.0.1";
    options_.rtde_port = emu_->rtdePort();
    options_.script_port = emu_->secondaryPort();
    options_.dashboard_port = emu_->dashboardPort();
    options_.limits = robot_->limits();
    options_.reset_timeout_s = 10.0;
    // 0.5 s of wall time at 10x (50 cycles are 0.1 s on a real controller): a loaded test host
    // must not trip the program's watchdog.
    options_.program.watchdog_cycles = 2500;
  }
  void TearDown() override {
    arm_.reset();
    emu_.reset();
  }
  virtual void adjust(sim::UrEmulatorOptions&) {}

  void connect() {
    auto arm = UrArm::connect(options_);
    ASSERT_TRUE(arm) << arm.error().message;
    arm_ = std::move(*arm);
    ASSERT_FALSE(arm_->fault().active()) << arm_->fault().message;
  }
  hw::JointTrajectory move(int joint, double by_rad, double velocity_fraction = 0.3) {
    const JointVector q0 = arm_->jointState()->q;
    JointVector q1 = q0;
    q1[joint] += by_rad;
    return hw::timeParameterize(q0, q1, robot_->limits(), velocity_fraction);
  }
  std::future<Expected<hw::ExecutionResult>> executeAsync(hw::JointTrajectory t,
                                                          const std::atomic<bool>* cancel) {
    return std::async(std::launch::async, [this, t, cancel] { return arm_->execute(t, cancel); });
  }

  std::optional<robot::RobotModel> robot_;
  sim::Scene scene_;
  std::unique_ptr<sim::SimCell> cell_;
  std::unique_ptr<sim::UrEmulator> emu_;
  UrArmOptions options_;
  std::unique_ptr<UrArm> arm_;
};

TEST_F(UrArmTest, ConnectsRunsTheProgramAndStreamsAtTheControllerRate) {
  connect();
  const UrStatus a = arm_->status();
  EXPECT_TRUE(a.controller_version.starts_with("5.")) << a.controller_version;
  ASSERT_EQ(emu_->receivedScripts().size(), 1u);
  EXPECT_TRUE(emu_->receivedScripts()[0].starts_with("def rfgrasp_control():"));
  ASSERT_TRUE(waitFor([&] { return arm_->status().controller_time_s > a.controller_time_s + 1; }));
  const UrStatus b = arm_->status();
  // One package per 2 ms cycle of controller time.
  const double rate_hz =
      static_cast<double>(b.packages - a.packages) / (b.controller_time_s - a.controller_time_s);
  EXPECT_NEAR(rate_hz, 500.0, 10.0);
  const auto js = arm_->jointState();
  ASSERT_TRUE(js);
  EXPECT_LT((js->q - scene_.initial_q).cwiseAbs().maxCoeff(), 1e-9);
  // The TCP pose in the base frame, as the controller reports it, matches the model's.
  const geometry::Pose T_B_E = robot_->basePose().inverse() * robot_->tcpPose(js->q);
  EXPECT_NEAR(b.tcp_pose[2], T_B_E.translation().z(), 1e-6);
}

TEST_F(UrArmTest, ATrajectoryIsExecutedWithinToleranceOfTheCommandedOne) {
  connect();
  const auto traj = move(0, 0.3);
  // Sample the emulated arm while the driver streams: it stays near the commanded path.
  std::atomic<bool> done{false};
  double worst = 0.0;
  std::thread watch([&] {
    while (!done) {
      const auto s = emu_->jointState();
      const auto st = arm_->status();
      (void)st;
      const double t0 = traj.points.front().q[0], t1 = traj.points.back().q[0];
      // Off the straight segment between start and goal (joint 0 moves alone).
      for (int j = 1; j < kArmDof; ++j) {
        worst = std::max(worst, std::abs(s.q[j] - traj.points.front().q[j]));
      }
      worst = std::max(worst, std::max(0.0, std::min(t0, t1) - s.q[0]));
      worst = std::max(worst, std::max(0.0, s.q[0] - std::max(t0, t1)));
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  auto r = arm_->execute(traj, nullptr);
  done = true;
  watch.join();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->status, Status::kCompleted) << r->fault.message;
  EXPECT_LT((r->final_state.q - traj.points.back().q).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((emu_->jointState().q - traj.points.back().q).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(worst, 1e-3);
}

TEST_F(UrArmTest, BadTrajectoriesAreRefusedAndNothingMoves) {
  connect();
  const JointVector q0 = arm_->jointState()->q;
  hw::JointTrajectory elsewhere = move(0, 0.2);
  for (auto& p : elsewhere.points) p.q[1] += 0.1;
  auto r = arm_->execute(elsewhere, nullptr);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message,
            "trajectory does not start at the arm's current joint state (within 0.001 rad)");
  hw::JointTrajectory one;
  one.points.push_back({q0, 0.0});
  EXPECT_FALSE(arm_->execute(one, nullptr));
  EXPECT_LT((emu_->jointState().q - q0).cwiseAbs().maxCoeff(), 1e-9);
}

TEST_F(UrArmTest, CancelStopsTheArmWithAControlledDeceleration) {
  connect();
  std::atomic<bool> cancel{false};
  const auto traj = move(0, 1.0);
  auto f = executeAsync(traj, &cancel);
  const double start = traj.points.front().q[0];
  ASSERT_TRUE(waitFor([&] { return emu_->jointState().q[0] > start + 0.2; }));
  cancel = true;
  auto r = f.get();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->status, Status::kCanceled);
  EXPECT_LT(emu_->jointState().qd.cwiseAbs().maxCoeff(), 1e-3);
  const double q = emu_->jointState().q[0];
  EXPECT_GT(q, start + 0.2);
  EXPECT_LT(q, traj.points.back().q[0] - 0.05);
  EXPECT_FALSE(arm_->fault().active());
  // The arm takes the next motion from where it stopped.
  auto again = arm_->execute(move(0, -0.1), nullptr);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->status, Status::kCompleted);
}

TEST_F(UrArmTest, StopFromAnotherThreadEndsTheMotion) {
  connect();
  auto f = executeAsync(move(0, 1.0), nullptr);
  ASSERT_TRUE(waitFor([&] { return std::abs(emu_->jointState().qd[0]) > 0.3; }));
  arm_->stop();
  auto r = f.get();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, Status::kCanceled);
}

TEST_F(UrArmTest, AProtectiveStopFaultsTheMotionAndAResetUnlocksIt) {
  connect();
  auto f = executeAsync(move(0, 1.0), nullptr);
  ASSERT_TRUE(waitFor([&] { return std::abs(emu_->jointState().qd[0]) > 0.3; }));
  emu_->triggerProtectiveStop("collision detected by the test");
  auto r = f.get();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, Status::kFaulted);
  EXPECT_EQ(r->fault.kind, hw::FaultKind::kProtectiveStop);
  EXPECT_NE(r->fault.message.find("protective stop (safety mode PROTECTIVE_STOP)"),
            std::string::npos)
      << r->fault.message;
  EXPECT_EQ(arm_->fault().kind, hw::FaultKind::kProtectiveStop);
  auto refused = arm_->execute(move(0, 0.1), nullptr);
  ASSERT_FALSE(refused);
  EXPECT_TRUE(refused.error().message.starts_with("arm is in fault (protective stop"));
  // The reset waits out the controller's 5 s rule, unlocks, and restarts the program.
  auto ok = arm_->resetFault();
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_FALSE(arm_->fault().active());
  EXPECT_EQ(emu_->receivedScripts().size(), 2u);
  auto again = arm_->execute(move(0, -0.2), nullptr);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->status, Status::kCompleted);
}

TEST_F(UrArmTest, AnEmergencyStopIsAFaultUntilReleasedThenAResetPowersUp) {
  connect();
  emu_->pressEmergencyStop();
  ASSERT_TRUE(waitFor([&] { return arm_->fault().active(); }));
  EXPECT_EQ(arm_->fault().kind, hw::FaultKind::kEmergencyStop);
  auto refused = arm_->resetFault();
  ASSERT_FALSE(refused);
  EXPECT_TRUE(refused.error().message.starts_with(
      "UR reset: the emergency stop is still engaged ('Safetystatus: ROBOT_EMERGENCY_STOP')"))
      << refused.error().message;
  emu_->releaseEmergencyStop();
  ASSERT_TRUE(waitFor([&] { return emu_->status().safety_mode == sim::UrSafetyMode::kNormal; }));
  auto ok = arm_->resetFault();
  ASSERT_TRUE(ok) << ok.error().message;
  auto again = arm_->execute(move(0, 0.2), nullptr);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->status, Status::kCompleted);
}

TEST_F(UrArmTest, ADroppedConnectionMidMotionIsAFaultAndTheWatchdogStopsTheArm) {
  connect();
  auto f = executeAsync(move(0, 1.5), nullptr);
  ASSERT_TRUE(waitFor([&] { return std::abs(emu_->jointState().qd[0]) > 0.3; }));
  emu_->dropConnections();
  auto r = f.get();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, Status::kFaulted);
  EXPECT_EQ(r->fault.kind, hw::FaultKind::kCommunication);
  EXPECT_NE(r->fault.message.find("lost the controller's RTDE stream"), std::string::npos)
      << r->fault.message;
  // No one sends setpoints now: the program's watchdog stops the arm and halts.
  ASSERT_TRUE(waitFor([&] {
    return emu_->status().runtime_state != sim::UrRuntimeState::kPlaying &&
           emu_->jointState().qd.cwiseAbs().maxCoeff() < 1e-6;
  }));
  EXPECT_EQ(emu_->controllerState().registers.output_int[24], kWatchdogTripped);
  auto ok = arm_->resetFault();
  ASSERT_TRUE(ok) << ok.error().message;
  auto again = arm_->execute(move(0, 0.2), nullptr);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->status, Status::kCompleted);
}

TEST_F(UrArmTest, ASilentControllerIsACommunicationFault) {
  connect();
  emu_->setSilent(true);
  ASSERT_TRUE(waitFor([&] { return arm_->fault().active(); }));
  EXPECT_EQ(arm_->fault().kind, hw::FaultKind::kCommunication);
  EXPECT_NE(arm_->fault().message.find("sent nothing for 0.1 s"), std::string::npos)
      << arm_->fault().message;
  EXPECT_FALSE(arm_->jointState());
  emu_->setSilent(false);
  auto ok = arm_->resetFault();
  EXPECT_TRUE(ok) << ok.error().message;
}

TEST_F(UrArmTest, MalformedPackagesAreFaultsNotCrashes) {
  for (auto kind : {sim::MalformedRtde::kTruncatedData, sim::MalformedRtde::kBadSize,
                    sim::MalformedRtde::kUnknownType, sim::MalformedRtde::kUnknownRecipe}) {
    arm_.reset();
    connect();
    emu_->sendMalformedRtde(kind);
    ASSERT_TRUE(waitFor([&] { return arm_->fault().active(); })) << static_cast<int>(kind);
    EXPECT_EQ(arm_->fault().kind, hw::FaultKind::kCommunication);
    EXPECT_NE(arm_->fault().message.find("RTDE"), std::string::npos) << arm_->fault().message;
    auto ok = arm_->resetFault();
    EXPECT_TRUE(ok) << ok.error().message;
  }
}

TEST_F(UrArmTest, AFloodOfTextMessagesIsLoggedAndTheArmServesOn) {
  connect();
  emu_->floodTextMessages(2000);
  auto r = arm_->execute(move(0, 0.2), nullptr);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->status, Status::kCompleted);
  EXPECT_FALSE(arm_->fault().active()) << arm_->fault().message;
}

class LocalControlUrArmTest : public UrArmTest {
  void adjust(sim::UrEmulatorOptions& o) override { o.controller.remote_control = false; }
};

TEST_F(LocalControlUrArmTest, ALocalControlControllerIsAStartUpError) {
  auto arm = UrArm::connect(options_);
  ASSERT_FALSE(arm);
  EXPECT_EQ(arm.error().message,
            "the UR controller at 127.0.0.1 is in local control: switch it to Remote Control on "
            "the teach pendant");
}

class PoweredOffUrArmTest : public UrArmTest {
  void adjust(sim::UrEmulatorOptions& o) override { o.controller.start_powered_off = true; }
};

TEST_F(PoweredOffUrArmTest, StartUpPowersTheArmOnAndReleasesTheBrakes) {
  connect();
  EXPECT_EQ(emu_->status().robot_mode, sim::UrRobotMode::kRunning);
  auto r = arm_->execute(move(1, -0.1), nullptr);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->status, Status::kCompleted);
}

TEST(UrArmConnectTest, NoControllerIsAnErrorNamingTheInterface) {
  UrArmOptions o;
  o.host = "127.0.0.1";
  o.rtde_port = 1;  // nothing listens there
  o.connect_timeout_s = 0.5;
  auto arm = UrArm::connect(o);
  ASSERT_FALSE(arm);
  EXPECT_TRUE(arm.error().message.starts_with("RTDE: cannot connect to 127.0.0.1:1"))
      << arm.error().message;
}

}  // namespace
}  // namespace rfgrasp::drivers::ur
