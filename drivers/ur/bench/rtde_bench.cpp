// RTDE over the loopback against the UR controller emulator, in real time: how regularly the
// 500 Hz state packages arrive (receive jitter) and how long a setpoint takes to come back as the
// control program's echo (round trip), each against the 2 ms control period it must fit in.
//   rtde_bench [seconds]   (default 5)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/robot/robot_model.hpp"
#include "drivers/ur/control_program.hpp"
#include "drivers/ur/rtde_client.hpp"
#include "drivers/ur/tcp_stream.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/drivers/testing/one_box_scene.hpp"
#include "sim/ur_emulator/ur_emulator.hpp"

namespace {

using namespace rfgrasp;
using Clock = std::chrono::steady_clock;
constexpr double kPeriod_ms = 2.0;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

void report(const char* what, const std::vector<double>& ms) {
  const double p50 = percentile(ms, 0.5), p99 = percentile(ms, 0.99), worst = percentile(ms, 1);
  std::printf("%-22s n=%-6zu p50 %6.3f ms (%4.2fx period)  p99 %6.3f ms (%4.2fx)  max %6.3f ms\n",
              what, ms.size(), p50, p50 / kPeriod_ms, p99, p99 / kPeriod_ms, worst);
}

int fail(const std::string& what) {
  std::fprintf(stderr, "rtde_bench: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::stod(argv[1]) : 5.0;
  auto robot = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                           "/configs/robots/ur5e_cell.urdf");
  if (!robot) return fail(robot.error().message);
  const sim::Scene scene = sim::testing::oneBoxScene("rtde-bench");
  auto cell = sim::SimCell::create(scene, *robot, {});
  if (!cell) return fail(cell.error().message);
  sim::UrEmulatorOptions eo;
  eo.rtde_port = eo.primary_port = eo.secondary_port = eo.dashboard_port = 0;
  auto emu = sim::UrEmulator::start(**cell, eo);
  if (!emu) return fail(emu.error().message);

  using drivers::ur::RtdeClient;
  namespace rtde = drivers::ur::rtde;
  auto client = RtdeClient::connect("127.0.0.1", (*emu)->rtdePort(), 2.0, {});
  if (!client) return fail(client.error().message);
  auto& c = **client;
  if (auto ok = c.negotiate(2.0); !ok) return fail(ok.error().message);
  if (auto r = c.setupOutputs(500.0, {"timestamp", "output_int_register_24"}, 2.0); !r) {
    return fail(r.error().message);
  }
  std::vector<std::string> inputs = {"input_int_register_24", "input_int_register_25"};
  for (int j = 24; j < 30; ++j) inputs.push_back("input_double_register_" + std::to_string(j));
  if (auto r = c.setupInputs(inputs, 2.0); !r) return fail(r.error().message);
  if (auto ok = c.start(2.0); !ok) return fail(ok.error().message);
  auto script = drivers::ur::TcpStream::connect("127.0.0.1", (*emu)->secondaryPort(), 2.0);
  if (!script) return fail(script.error().message);
  if (auto ok = script->writeAll(drivers::ur::controlProgram({}), 2.0); !ok) {
    return fail(ok.error().message);
  }
  script->shutdown();

  std::vector<double> interval_ms, round_trip_ms;
  std::map<std::int32_t, Clock::time_point> sent;
  std::int32_t beat = 0;
  const auto start = Clock::now();
  auto last = start;
  bool warm = false;
  while (Clock::now() - start < std::chrono::duration<double>(seconds + 0.5)) {
    auto values = c.receiveData(1.0);
    if (!values) return fail(values.error().message);
    const auto now = Clock::now();
    // Half a second to start the program and settle the sockets.
    if (!warm && now - start > std::chrono::milliseconds(500)) warm = true;
    if (warm) interval_ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
    last = now;
    const std::int32_t echo = std::get<std::int32_t>((*values)[1]);
    if (auto it = sent.find(echo); it != sent.end()) {
      if (warm) {
        round_trip_ms.push_back(
            std::chrono::duration<double, std::milli>(now - it->second).count());
      }
      sent.erase(sent.begin(), std::next(it));
    }
    ++beat;
    std::vector<rtde::Value> in = {rtde::Value(beat), rtde::Value(std::int32_t{0})};
    for (int j = 0; j < 6; ++j) in.emplace_back(0.0);
    if (auto ok = c.send(in, 1.0); !ok) return fail(ok.error().message);
    sent[beat] = Clock::now();
  }
  std::printf("RTDE against the emulator over loopback, %.0f s at 500 Hz (period %.1f ms)\n",
              seconds, kPeriod_ms);
  report("package interval", interval_ms);
  report("setpoint round trip", round_trip_ms);
  return 0;
}
