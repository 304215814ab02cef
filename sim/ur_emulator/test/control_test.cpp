// The driver's control program on the emulated controller: servoing the simulated arm along
// setpoints streamed over RTDE, its heartbeat watchdog, protective and emergency stops.

#include "sim/ur_emulator/test/test_support.hpp"

namespace rfgrasp::sim::test {
namespace {

/// The RTDE side of the UR driver as the tests play it: heartbeat, mode and setpoint written
/// every time an output package arrives.
class StreamingDriver {
 public:
  struct Sample {
    double t_s = 0.0;
    JointVector q = JointVector::Zero();
    std::int32_t echo = 0;
    std::uint32_t runtime_state = 0;
    std::int32_t safety_mode = 0;
  };

  explicit StreamingDriver(int rtde_port) : rtde_(rtde_port) {
    EXPECT_TRUE(rtde_.negotiate());
    auto out = rtde_.setupOutputs(
        500.0, "timestamp,actual_q,output_int_register_24,runtime_state,safety_mode");
    EXPECT_TRUE(out && out->payload[0] != '\0');
    std::string names = "input_int_register_24,input_int_register_25";
    for (int i = 24; i < 30; ++i) names += ",input_double_register_" + std::to_string(i);
    auto in = rtde_.setupInputs(names);
    EXPECT_TRUE(in && in->payload[0] == '\1');
    EXPECT_TRUE(rtde_.start());
  }

  /// Writes the inputs: the heartbeat advances unless `freeze_beat`.
  bool write(int mode, const JointVector& q, bool freeze_beat = false) {
    if (!freeze_beat) ++beat_;
    std::string p(1, '\1');
    p += be32(static_cast<std::uint32_t>(beat_)) + be32(static_cast<std::uint32_t>(mode));
    for (int j = 0; j < kArmDof; ++j) p += beF64(q[j]);
    return rtde_.send('U', p);
  }

  std::optional<Sample> next() {
    auto p = rtde_.receiveType('U');
    if (!p || p->payload.size() != 1 + 8 + 48 + 4 + 4 + 4) return std::nullopt;
    Sample s;
    s.t_s = readBeF64(p->payload, 1);
    for (int j = 0; j < kArmDof; ++j) s.q[j] = readBeF64(p->payload, 9 + 8 * j);
    s.echo = static_cast<std::int32_t>(readBe32(p->payload, 57));
    s.runtime_state = readBe32(p->payload, 61);
    s.safety_mode = static_cast<std::int32_t>(readBe32(p->payload, 65));
    return s;
  }

  /// Streams `setpoint(t)` (t: controller seconds since the first sample) until `until(s)`
  /// holds or `max_s` pass; the last sample.
  std::optional<Sample> stream(const std::function<JointVector(double)>& setpoint,
                               const std::function<bool(const Sample&)>& until, double max_s,
                               int mode = 1) {
    std::optional<Sample> s = next();
    if (!s) return s;
    const double t0 = s->t_s;
    while (s && s->t_s - t0 < max_s && !until(*s)) {
      write(mode, setpoint(s->t_s - t0));
      s = next();
    }
    return s;
  }

  /// Reads past the packages queued while the test did not read (up to controller time t_s).
  bool catchUp(double t_s) {
    for (auto s = next(); s; s = next()) {
      if (s->t_s >= t_s) return true;
    }
    return false;
  }

  int beat() const { return beat_; }
  RtdeClient& rtde() { return rtde_; }

 private:
  RtdeClient rtde_;
  int beat_ = 0;
};

class UrEmulatorControlTest : public EmulatorTest {
 protected:
  /// Starts the driver program with the arm held where it is.
  void startDriverProgram(StreamingDriver& driver) {
    ASSERT_TRUE(driver.write(0, testStartQ()));
    // As a client does: a controller still settling (brakes going off) refuses a program for a
    // moment, so it is sent again until it plays.
    bool playing = false;
    for (int attempt = 0; attempt < 10 && !playing; ++attempt) {
      sendScript(driverProgram());
      playing =
          waitFor([&] { return emu().status().runtime_state == UrRuntimeState::kPlaying; }, 1.0);
    }
    ASSERT_TRUE(playing) << emu().status().last_error.value_or("");
    EXPECT_EQ(emu().status().program_name, "rfgrasp_control");
  }
  bool hasMessage(const std::string& text) {
    for (const auto& m : emu().messages()) {
      if (m.text.find(text) != std::string::npos) return true;
    }
    return false;
  }
};

TEST_F(UrEmulatorControlTest, TheDriverProgramServosAlongStreamedSetpoints) {
  StreamingDriver driver(emu().rtdePort());
  startDriverProgram(driver);
  const JointVector q0 = testStartQ();
  JointVector delta;
  delta << 0.3, -0.15, 0.1, 0.0, 0.2, -0.25;
  auto ramp = [&](double t) { return JointVector(q0 + delta * std::min(1.0, t / 1.5)); };
  double worst_lag = 0.0;
  auto last = driver.stream(
      ramp,
      [&](const StreamingDriver::Sample& s) {
        worst_lag = std::max(worst_lag, (s.q - ramp(s.t_s)).cwiseAbs().maxCoeff());
        return false;
      },
      2.5);
  ASSERT_TRUE(last);
  EXPECT_NEAR((last->q - (q0 + delta)).cwiseAbs().maxCoeff(), 0.0, 2e-3);
  EXPECT_LT(worst_lag, 0.2);  // the servo follows, with the lag of its smoothing
  EXPECT_GT(last->echo, 0);   // the program echoes the heartbeat
  EXPECT_LE(last->echo, driver.beat());
  EXPECT_EQ(last->runtime_state, 2u);  // PLAYING
  EXPECT_NEAR((emu().jointState().q - (q0 + delta)).cwiseAbs().maxCoeff(), 0.0, 2e-3);
  EXPECT_TRUE(hasMessage("rfgrasp control program started"));
}

TEST_F(UrEmulatorControlTest, TheWatchdogStopsTheArmWhenTheHeartbeatStops) {
  StreamingDriver driver(emu().rtdePort());
  startDriverProgram(driver);
  const JointVector q0 = testStartQ();
  // Move joint 1 at 0.5 rad/s, then stop beating mid-motion.
  auto moving = [&](double t) {
    JointVector q = q0;
    q[0] += 0.5 * t;
    return q;
  };
  ASSERT_TRUE(driver.stream(
      moving, [](const auto&) { return false; }, 0.6));
  const double frozen_at = emu().controllerTime_s();
  auto s = driver.next();
  while (s && s->echo != -1) {
    driver.write(1, moving(1.0), /*freeze_beat=*/true);
    s = driver.next();
  }
  ASSERT_TRUE(s);
  EXPECT_EQ(s->echo, -1);
  EXPECT_LT(s->t_s - frozen_at, 0.5);  // 51 cycles without a beat, plus the streaming lag
  ASSERT_TRUE(waitFor([&] { return emu().status().runtime_state == UrRuntimeState::kStopped; }));
  EXPECT_LT(emu().jointState().qd.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_TRUE(hasMessage("heartbeat stopped"));
  EXPECT_FALSE(emu().status().last_error.has_value());  // halt is a clean end
}

TEST_F(UrEmulatorControlTest, DroppedConnectionsLeaveTheProgramToItsWatchdog) {
  auto driver = std::make_unique<StreamingDriver>(emu().rtdePort());
  startDriverProgram(*driver);
  const JointVector q0 = testStartQ();
  ASSERT_TRUE(driver->stream([&](double) { return q0; }, [](const auto&) { return false; }, 0.2));
  emu().dropConnections();
  EXPECT_TRUE(driver->rtde().raw().waitClosed(5.0));
  ASSERT_TRUE(waitFor([&] { return emu().controllerState().registers.output_int[24] == -1; }));
  ASSERT_TRUE(waitFor([&] { return emu().status().runtime_state == UrRuntimeState::kStopped; }));
  // The interfaces still accept new clients.
  RtdeClient again(emu().rtdePort());
  EXPECT_TRUE(again.negotiate());
}

/// Joint positions that put the TCP below the table top beside the box, from the start pose.
JointVector intoTheTable(const robot::RobotModel& robot) {
  geometry::Pose T = robot.tcpPose(testStartQ());
  T.translation().z() = -0.05;
  T.translation().y() += 0.25;  // clear of the box: the table is what the arm hits
  auto q = robot.inverseKinematicsNearest(T, testStartQ());
  EXPECT_TRUE(q) << (q ? "" : q.error().message);
  return q ? *q : testStartQ();
}

TEST_F(UrEmulatorControlTest, AContactIsAProtectiveStopThatUnlocksAfterFiveSeconds) {
  StreamingDriver driver(emu().rtdePort());
  DashboardClient dash(emu().dashboardPort());
  ASSERT_TRUE(dash.readLine());
  startDriverProgram(driver);
  const JointVector q0 = testStartQ(), q_down = intoTheTable(*cell_.robot);
  auto down = [&](double t) { return JointVector(q0 + (q_down - q0) * std::min(1.0, t / 3.0)); };
  auto last = driver.stream(
      down, [](const auto& s) { return s.safety_mode == 3; }, 5.0);
  ASSERT_TRUE(last);
  ASSERT_EQ(last->safety_mode, 3) << "the arm never touched the table";
  const double stopped_at = last->t_s;
  ASSERT_TRUE(waitFor([&] { return emu().status().runtime_state == UrRuntimeState::kStopped; }));
  EXPECT_EQ(dash.command("safetystatus"), "Safetystatus: PROTECTIVE_STOP");
  EXPECT_EQ(dash.command("programState"), "STOPPED rfgrasp_control");
  EXPECT_EQ(emu().controllerState().safety_mode, UrSafetyMode::kProtectiveStop);
  EXPECT_EQ(safetyStatusBits(UrSafetyMode::kProtectiveStop) & safety_bits::kProtectiveStopped,
            safety_bits::kProtectiveStopped);
  ASSERT_TRUE(waitFor([&] {
    (void)driver.rtde().receive(0.01);
    for (const auto& m : driver.rtde().messages()) {
      if (m.find("Protective stop") != std::string::npos) return true;
    }
    return false;
  }));
  EXPECT_EQ(dash.command("unlock protective stop"),
            "Cannot unlock protective stop until 5s after occurrence. Always inspect cause of "
            "protective stop before unlocking");
  ASSERT_TRUE(waitFor([&] { return emu().controllerTime_s() > stopped_at + 5.05; }));
  EXPECT_EQ(dash.command("unlock protective stop"), "Protective stop releasing");
  ASSERT_TRUE(waitFor([&] { return dash.command("safetystatus") == "Safetystatus: NORMAL"; }));
  // The arm may withdraw from the contact: the program runs again and servos back up.
  ASSERT_TRUE(driver.catchUp(emu().controllerTime_s()));
  startDriverProgram(driver);
  const JointVector q_stop = emu().jointState().q;
  auto up = [&](double t) { return JointVector(q_stop + (q0 - q_stop) * std::min(1.0, t / 2.0)); };
  last = driver.stream(
      up, [](const auto&) { return false; }, 2.5);
  ASSERT_TRUE(last);
  EXPECT_EQ(last->safety_mode, 1) << [&] {
    std::string all;
    for (const auto& m : emu().messages()) all += m.text + "\n";
    return all;
  }();
  EXPECT_NEAR((last->q - q0).cwiseAbs().maxCoeff(), 0.0, 2e-3);
}

TEST_F(UrEmulatorControlTest, AnInjectedProtectiveStopStopsArmAndProgram) {
  StreamingDriver driver(emu().rtdePort());
  startDriverProgram(driver);
  const JointVector q0 = testStartQ();
  auto moving = [&](double t) {
    JointVector q = q0;
    q[5] += 0.4 * t;
    return q;
  };
  ASSERT_TRUE(driver.stream(
      moving, [](const auto&) { return false; }, 0.5));
  emu().triggerProtectiveStop("a test pushed the arm");
  ASSERT_TRUE(waitFor([&] { return emu().status().runtime_state == UrRuntimeState::kStopped; }));
  EXPECT_EQ(emu().status().safety_mode, UrSafetyMode::kProtectiveStop);
  EXPECT_LT(emu().jointState().qd.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_TRUE(hasMessage("a test pushed the arm"));
}

TEST_F(UrEmulatorControlTest, AnEmergencyStopNeedsPowerOnAndBrakeReleaseAfterIt) {
  StreamingDriver driver(emu().rtdePort());
  DashboardClient dash(emu().dashboardPort());
  ASSERT_TRUE(dash.readLine());
  startDriverProgram(driver);
  emu().pressEmergencyStop();
  ASSERT_TRUE(waitFor([&] { return emu().status().runtime_state == UrRuntimeState::kStopped; }));
  EXPECT_EQ(dash.command("safetystatus"), "Safetystatus: ROBOT_EMERGENCY_STOP");
  EXPECT_EQ(dash.command("robotmode"), "Robotmode: POWER_OFF");
  const std::uint32_t bits = safetyStatusBits(emu().controllerState().safety_mode);
  EXPECT_TRUE(bits & safety_bits::kRobotEmergencyStopped);
  EXPECT_TRUE(bits & safety_bits::kEmergencyStopped);
  EXPECT_EQ(dash.command("power on"), "Powering on");  // refused by the safety system
  const double t = emu().controllerTime_s();
  ASSERT_TRUE(waitFor([&] { return emu().controllerTime_s() > t + 1.0; }));
  EXPECT_EQ(dash.command("robotmode"), "Robotmode: POWER_OFF");
  sendScript("def p():\n  sync()\nend\n");
  ASSERT_TRUE(waitFor([&] { return emu().status().last_error.has_value(); }));
  EXPECT_NE(emu().status().last_error->find("Script refused"), std::string::npos);
  emu().releaseEmergencyStop();
  ASSERT_TRUE(waitFor([&] { return dash.command("safetystatus") == "Safetystatus: NORMAL"; }));
  EXPECT_EQ(dash.command("robotmode"), "Robotmode: POWER_OFF");
  EXPECT_EQ(dash.command("close safety popup"), "closing safety popup");
  EXPECT_EQ(dash.command("power on"), "Powering on");
  ASSERT_TRUE(waitFor([&] { return dash.command("robotmode") == "Robotmode: IDLE"; }));
  EXPECT_EQ(dash.command("brake release"), "Brake releasing");
  ASSERT_TRUE(waitFor([&] { return dash.command("robotmode") == "Robotmode: RUNNING"; }));
  startDriverProgram(driver);
}

TEST_F(UrEmulatorControlTest, ScriptErrorsAreExceptionsNamingTheLine) {
  RtdeClient rtde(emu().rtdePort());
  ASSERT_TRUE(rtde.negotiate());
  // Each script in turn (a script sent while another runs replaces it).
  auto exception = [&](const std::string& script) -> std::string {
    sendScript(script);
    std::optional<RtdePacket> found;
    EXPECT_TRUE(waitFor([&] {
      auto p = rtde.receive(0.05);
      if (p && p->type == 'M' && p->payload.back() == '\0') found = p;  // level EXCEPTION
      return found.has_value();
    })) << script;
    return found ? found->payload : std::string();
  };
  EXPECT_NE(exception("def bad():\n  x = 1\n  drive_faster(x)\nend\n")
                .find("Compile error on line 3: unknown function 'drive_faster'"),
            std::string::npos);
  EXPECT_EQ(emu().status().program_name, "<unnamed>");  // it never ran
  EXPECT_NE(exception("def worse():\n  sync()\n  x = [1, 2][5]\nend\n")
                .find("Runtime error on line 3: index 5 is out of range"),
            std::string::npos);
  EXPECT_NE(exception("def spin():\n  x = 0\n  while True:\n    x = 1\n  end\nend\n")
                .find("infinite loop detected"),
            std::string::npos);
  EXPECT_EQ(emu().status().runtime_state, UrRuntimeState::kStopped);
  // The controller keeps cycling.
  const double t = emu().controllerTime_s();
  EXPECT_TRUE(waitFor([&] { return emu().controllerTime_s() > t + 0.1; }));
}

TEST_F(UrEmulatorControlTest, ANewScriptReplacesTheRunningProgram) {
  sendScript("def first():\n  while True:\n    sync()\n  end\nend\n");
  ASSERT_TRUE(waitFor([&] { return emu().status().program_name == "first"; }));
  sendScript(
      "def second():\n  write_output_integer_register(1, 2)\n  while True:\n"
      "    sync()\n  end\nend\n");
  ASSERT_TRUE(waitFor([&] { return emu().status().program_name == "second"; }));
  ASSERT_TRUE(waitFor([&] { return emu().controllerState().registers.output_int[1] == 2; }));
  EXPECT_EQ(emu().status().runtime_state, UrRuntimeState::kPlaying);
}

TEST_F(UrEmulatorControlTest, ThePrimaryInterfaceGreetsAndReportsRuntimeExceptions) {
  RawClient c(emu().primaryPort());
  ASSERT_TRUE(c.fill(4, 5.0));
  std::uint32_t size = readBe32(c.buffer(), 0);
  ASSERT_TRUE(c.fill(size, 5.0));
  EXPECT_EQ(static_cast<std::uint8_t>(c.buffer()[4]), 20);  // robot message
  EXPECT_EQ(static_cast<std::uint8_t>(c.buffer()[14]), 3);  // version
  const std::size_t name_len = static_cast<std::uint8_t>(c.buffer()[15]);
  EXPECT_EQ(c.buffer().substr(16, name_len), "URControl");
  EXPECT_EQ(static_cast<std::uint8_t>(c.buffer()[16 + name_len]), 5);  // major
  c.buffer().erase(0, size);
  // The primary port takes scripts too; a runtime error comes back with its line.
  ASSERT_TRUE(c.sendBytes("def oops():\n  sync()\n  x = 1 / 0\nend\n"));
  bool found = false;
  while (!found) {
    ASSERT_TRUE(c.fill(4, 5.0));
    size = readBe32(c.buffer(), 0);
    ASSERT_TRUE(c.fill(size, 5.0));
    if (static_cast<std::uint8_t>(c.buffer()[14]) == 10) {  // runtime exception
      EXPECT_EQ(readBe32(c.buffer(), 15), 3u);
      EXPECT_NE(c.buffer().find("division by zero"), std::string::npos);
      found = true;
    }
    c.buffer().erase(0, size);
  }
}

TEST_F(UrEmulatorControlTest, AJointLimitIsAProtectiveStop) {
  sendScript(
      "def past_the_limit():\n"
      "  q = get_actual_joint_positions()\n"
      "  q[2] = 3.5\n"
      "  while True:\n"
      "    servoj(q, 0, 0, 0.002, 0.1, 300)\n"
      "  end\n"
      "end\n");
  ASSERT_TRUE(waitFor([&] { return emu().status().safety_mode == UrSafetyMode::kProtectiveStop; }));
  EXPECT_TRUE(hasMessage("outside"));
  EXPECT_LE(emu().jointState().q[2], geometry::kPi + 1e-9);
  ASSERT_TRUE(waitFor([&] { return emu().status().runtime_state == UrRuntimeState::kStopped; }));
}

}  // namespace
}  // namespace rfgrasp::sim::test
