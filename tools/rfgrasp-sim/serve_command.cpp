// rfgrasp-sim serve: the simulated cell's arm and gripper behind their real protocols, for
// trying the drivers (or any UR / Robotiq client) without a robot. Runs until SIGINT/SIGTERM;
// reads fault injections from stdin, one per line.

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>

#include "core/robot/robot_model.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/robotiq_emulator/robotiq_emulator.hpp"
#include "sim/scene/scenario_yaml.hpp"
#include "sim/ur_emulator/ur_emulator.hpp"
#include "tools/rfgrasp-sim/commands.hpp"

namespace rfgrasp::tools {

namespace {

volatile sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

constexpr const char* kHelp =
    "commands: protective-stop | estop | release-estop | drop | silent | resume | "
    "gripper-fault | gripper-ok | quit\n";

// One fault-injection command; false for an unknown one.
bool inject(const std::string& cmd, sim::UrEmulator& ur, sim::RobotiqEmulator& gripper) {
  if (cmd == "protective-stop") {
    ur.triggerProtectiveStop("injected from the console");
  } else if (cmd == "estop") {
    ur.pressEmergencyStop();
  } else if (cmd == "release-estop") {
    ur.releaseEmergencyStop();
  } else if (cmd == "drop") {
    ur.dropConnections();
    gripper.dropConnections();
  } else if (cmd == "silent") {
    ur.setSilent(true);
    gripper.setSilent(true);
  } else if (cmd == "resume") {
    ur.setSilent(false);
    gripper.setSilent(false);
  } else if (cmd == "gripper-fault") {
    gripper.model().setDeviceFault(0x0E);  // overcurrent
  } else if (cmd == "gripper-ok") {
    gripper.model().setDeviceFault(0);
  } else {
    return false;
  }
  return true;
}

}  // namespace

int runServe(const ServeArgs& args) {
  auto scene = sim::loadScenarioFile(args.scenario_path);
  if (!scene) {
    std::fprintf(stderr, "rfgrasp-sim: %s\n", scene.error().message.c_str());
    return 2;
  }
  auto robot = robot::RobotModel::loadFile(args.robot_urdf);
  if (!robot) {
    std::fprintf(stderr, "rfgrasp-sim: %s\n", robot.error().message.c_str());
    return 2;
  }
  sim::SimCellOptions cell_options;
  cell_options.seed = args.seed;
  auto cell = sim::SimCell::create(*scene, *robot, cell_options);
  if (!cell) {
    std::fprintf(stderr, "rfgrasp-sim: %s\n", cell.error().message.c_str());
    return 1;
  }
  sim::UrEmulatorOptions uo;
  uo.host = args.host;
  uo.rtde_port = args.rtde_port;
  uo.primary_port = args.primary_port;
  uo.secondary_port = args.secondary_port;
  uo.dashboard_port = args.dashboard_port;
  uo.controller.time_scale = args.time_scale;
  uo.controller.start_powered_off = args.powered_off;
  auto ur = sim::UrEmulator::start(**cell, uo);
  if (!ur) {
    std::fprintf(stderr, "rfgrasp-sim: UR emulator: %s\n", ur.error().message.c_str());
    return 1;
  }
  sim::RobotiqEmulatorOptions go;
  go.tcp_port = args.modbus_port;
  go.model.activation_time_s = 1.0 / args.time_scale;
  auto gripper = sim::RobotiqEmulator::start((*cell)->gripper(), go);
  if (!gripper) {
    std::fprintf(stderr, "rfgrasp-sim: Robotiq emulator: %s\n", gripper.error().message.c_str());
    return 1;
  }
  std::printf(
      "serving scene '%s' at %gx real time\n"
      "UR controller on %s: RTDE %d, primary %d, secondary %d, dashboard %d\n"
      "Robotiq 2F-85 (unit 9): Modbus TCP 127.0.0.1:%d, Modbus RTU on %s (115200 8N1)\n%s",
      scene->name.c_str(), args.time_scale, args.host.c_str(), (*ur)->rtdePort(),
      (*ur)->primaryPort(), (*ur)->secondaryPort(), (*ur)->dashboardPort(), (*gripper)->tcpPort(),
      (*gripper)->rtuDevice().c_str(), kHelp);
  std::fflush(stdout);
  ::signal(SIGINT, onSignal);
  ::signal(SIGTERM, onSignal);
  std::string line;
  bool console = true;
  while (g_stop == 0) {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (!console || ::poll(&p, 1, 200) <= 0) {
      if (!console) ::usleep(200000);
      continue;
    }
    if (!std::getline(std::cin, line)) {
      console = false;  // stdin closed: serve on until a signal
      continue;
    }
    if (line == "quit") break;
    if (line.empty()) continue;
    if (!inject(line, **ur, **gripper))
      std::fprintf(stderr, "unknown command '%s'; %s", line.c_str(), kHelp);
  }
  std::printf("stopping\n");
  return 0;
}

}  // namespace rfgrasp::tools
