// The dashboard server over a raw socket, with the replies of an e-Series controller.

#include "sim/ur_emulator/dashboard_server.hpp"
#include "sim/ur_emulator/test/test_support.hpp"

namespace rfgrasp::sim::test {
namespace {

using UrEmulatorDashboardTest = EmulatorTest;

TEST_F(UrEmulatorDashboardTest, AnswersQueriesAsTheControllerDoes) {
  DashboardClient d(emu().dashboardPort());
  EXPECT_EQ(d.readLine(), "Connected: Universal Robots Dashboard Server");
  EXPECT_EQ(d.command("robotmode"), "Robotmode: RUNNING");
  EXPECT_EQ(d.command("safetystatus"), "Safetystatus: NORMAL");
  EXPECT_EQ(d.command("safetymode"), "Safetymode: NORMAL");
  EXPECT_EQ(d.command("is in remote control"), "true");
  EXPECT_EQ(d.command("programState"), "STOPPED <unnamed>");
  EXPECT_EQ(d.command("running"), "Program running: false");
  EXPECT_EQ(d.command("stop"), "Failed to execute: stop");
  EXPECT_EQ(d.command("close safety popup"), "closing safety popup");
  EXPECT_EQ(d.command("unlock protective stop"), "Protective stop releasing");
  EXPECT_EQ(d.command("make coffee"), "could not understand: 'make coffee'");
  auto version = d.command("PolyscopeVersion");
  ASSERT_TRUE(version);
  EXPECT_TRUE(version->starts_with("URSoftware 5.")) << *version;
  EXPECT_EQ(d.command("quit"), "Disconnected");
  EXPECT_TRUE(d.raw().waitClosed(5.0));
}

TEST_F(UrEmulatorDashboardTest, ReportsAPlayingProgramAndStopsIt) {
  DashboardClient d(emu().dashboardPort());
  ASSERT_TRUE(d.readLine());
  sendScript("def spin():\n  while True:\n    sync()\n  end\nend\n");
  ASSERT_TRUE(waitFor([&] { return d.command("programState") == "PLAYING spin"; }));
  EXPECT_EQ(d.command("running"), "Program running: true");
  EXPECT_EQ(d.command("stop"), "Stopped");
  ASSERT_TRUE(waitFor([&] { return d.command("programState") == "STOPPED spin"; }));
}

TEST_F(UrEmulatorDashboardTest, PowerCyclesThroughIdleToRunning) {
  DashboardClient d(emu().dashboardPort());
  ASSERT_TRUE(d.readLine());
  EXPECT_EQ(d.command("power off"), "Powering off");
  ASSERT_TRUE(waitFor([&] { return d.command("robotmode") == "Robotmode: POWER_OFF"; }));
  EXPECT_EQ(d.command("power on"), "Powering on");
  ASSERT_TRUE(waitFor([&] { return d.command("robotmode") == "Robotmode: IDLE"; }));
  EXPECT_EQ(d.command("brake release"), "Brake releasing");
  ASSERT_TRUE(waitFor([&] { return d.command("robotmode") == "Robotmode: RUNNING"; }));
}

TEST_F(UrEmulatorDashboardTest, RefusesActionsInLocalControl) {
  emu().setRemoteControl(false);
  DashboardClient d(emu().dashboardPort());
  ASSERT_TRUE(d.readLine());
  EXPECT_EQ(d.command("is in remote control"), "false");
  EXPECT_EQ(d.command("power off"), std::string(DashboardServer::kNotInRemote));
  EXPECT_EQ(d.command("robotmode"), "Robotmode: RUNNING");
  // Scripts are refused too.
  sendScript("def p():\n  sync()\nend\n");
  ASSERT_TRUE(waitFor([&] { return emu().status().last_error.has_value(); }));
  EXPECT_NE(emu().status().last_error->find("remote control"), std::string::npos);
}

TEST_F(UrEmulatorDashboardTest, SilentAndSlowReplies) {
  DashboardClient d(emu().dashboardPort());
  ASSERT_TRUE(d.readLine());
  emu().setSilent(true);
  EXPECT_FALSE(d.command("robotmode", 0.3));
  emu().setSilent(false);
  emu().setReplyDelay(3.0);
  const double asked_s = emu().controllerTime_s();
  EXPECT_EQ(d.command("robotmode", 10.0), "Robotmode: RUNNING");
  EXPECT_GE(emu().controllerTime_s() - asked_s, 2.9);
}

class UrEmulatorPoweredOffTest : public EmulatorTest {
 protected:
  UrEmulatorOptions options() const override {
    UrEmulatorOptions o = EmulatorTest::options();
    o.controller.start_powered_off = true;
    return o;
  }
};

TEST_F(UrEmulatorPoweredOffTest, StartsPoweredOffAndRefusesScriptsUntilRunning) {
  DashboardClient d(emu().dashboardPort());
  ASSERT_TRUE(d.readLine());
  EXPECT_EQ(d.command("robotmode"), "Robotmode: POWER_OFF");
  sendScript("def p():\n  sync()\nend\n");
  ASSERT_TRUE(waitFor([&] { return emu().status().last_error.has_value(); }));
  EXPECT_NE(emu().status().last_error->find("POWER_OFF"), std::string::npos);
  EXPECT_EQ(d.command("brake release"), "Brake releasing");  // powers on first
  ASSERT_TRUE(waitFor([&] { return d.command("robotmode") == "Robotmode: RUNNING"; }));
  sendScript("def q():\n  write_output_integer_register(5, 5)\nend\n");
  ASSERT_TRUE(waitFor([&] { return emu().controllerState().registers.output_int[5] == 5; }));
}

}  // namespace
}  // namespace rfgrasp::sim::test
