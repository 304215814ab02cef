#pragma once
// The end-to-end fixture: rfgraspd started as a child process on a free port with a temporary
// data folder and a cell config written for the test, and an HTTP client to talk to it.
// Shared by every e2e test file; a test that needs another cell overrides
// DaemonE2eTest::cellOptions().

#include <gtest/gtest.h>
#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "clients/http_client.hpp"

namespace rfgrasp::e2e {

inline constexpr const char* kTargetEpc = "3034257BF400B7800000002A";  // open-block.yaml's target
inline constexpr const char* kCanEpc = "3034257BF400C3400000002B";

/// What the cell config of one test's daemon says.
struct CellOptions {
  /// Scenario file name in configs/scenarios/.
  std::string scenario = "open-block.yaml";
  int seed = 3;
  /// The folder the plugin host loads from and watches (default: the build's plugins).
  std::string plugin_dir = RFGRASP_PLUGIN_DIR;
  std::string planner = "planner_rf_gbsp";
  std::string planner_params = "{}";  ///< YAML flow map
  std::string grasp_policy = "grasp_rf_dqn";
  std::string catalog;    ///< rf.catalog: a class catalog file; empty for none
  std::string auth_file;  ///< --auth; empty: the API is open
  /// More keys of the config's api map, as YAML flow text (e.g. "limits: {max_connections: 8}").
  std::string api_extra;
  std::string listen_host = "127.0.0.1";
  /// More keys of the config's plugins map, as YAML block lines (e.g. "call_budget_s: 1").
  std::string plugins_extra;
  /// More keys of the config's sim map, as YAML flow text (e.g. "faults: {camera_after_frames:
  /// 0}").
  std::string sim_extra;
  /// cell.hardware, and the top-level sections a real cell adds (arm:, gripper:, emulator:).
  std::string hardware = "sim";
  std::string devices_yaml;
  /// More keys of the config's rf map, as YAML block lines (e.g. "  reader: {driver: llrp}\n").
  std::string rf_extra;
  /// More command-line arguments of rfgraspd (e.g. {"--log-format", "json"}).
  std::vector<std::string> daemon_args;
};

/// A free TCP port on 127.0.0.1 (the kernel's pick).
int freePort();

/// cell.hardware real with every device behind its driver and the drivers pointed at the
/// simulated cell's protocol emulators (the gripper over Modbus `tcp` or `rtu`), at 8x time.
CellOptions emulatedRealCell(const std::string& gripper_link = "tcp");

/// Whether a task JSON is in a final state.
bool finished(const nlohmann::json& task);

class Daemon {
 public:
  Daemon(std::filesystem::path dir, int port, CellOptions options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Starts rfgraspd and waits (bounded) until /healthz answers.
  bool start();
  /// Sends a signal and waits for the exit status.
  int stop(int sig);
  /// The exit status of a daemon that ended by itself during start() (-1: it did not).
  [[nodiscard]] int exitStatus() const { return exit_status_; }
  [[nodiscard]] pid_t pid() const { return pid_; }

  [[nodiscard]] client::Endpoint endpoint() const;
  /// The bearer token sent with every request (empty: none).
  void setToken(std::string token) { token_ = std::move(token); }

  Expected<client::Response> get(const std::string& target) const;
  Expected<client::Response> post(const std::string& target, const std::string& body = "",
                                  std::map<std::string, std::string> headers = {}) const;
  /// Polls a task until `done(task)` (bounded by timeout_s); returns its last JSON.
  nlohmann::json waitTask(const std::string& id, double timeout_s,
                          const std::function<bool(const nlohmann::json&)>& done) const;
  /// POST /v1/tasks; fails the calling test (and returns "") unless it answers 201.
  std::string submit(const nlohmann::json& request) const;
  [[nodiscard]] std::string log() const;
  [[nodiscard]] const CellOptions& options() const { return options_; }

 private:
  std::filesystem::path dir_;
  int port_;
  CellOptions options_;
  std::string token_;
  pid_t pid_ = -1;
  int exit_status_ = -1;
};

/// The daemon's event stream from its start (id 0), read on a thread of its own until a
/// task.finished event or timeout_s. Construct it before what it should see: it waits until
/// the stream is open.
class EventRecorder {
 public:
  EventRecorder(const Daemon& daemon, double timeout_s);
  ~EventRecorder();
  EventRecorder(const EventRecorder&) = delete;
  EventRecorder& operator=(const EventRecorder&) = delete;
  /// Waits for the reader to end and returns what it read.
  std::vector<client::Event> finish();

 private:
  std::vector<client::Event> events_;
  std::thread reader_;
};

/// One daemon per test, in a temporary folder named after the test; its log is printed when
/// the test fails.
class DaemonE2eTest : public ::testing::Test {
 protected:
  /// The cell this fixture's daemon runs; override for another scenario or plugins.
  virtual CellOptions cellOptions() const { return {}; }
  /// Runs before the daemon starts (e.g. to fill a private plugin folder in dir_).
  virtual void prepare() {}

  void SetUp() override;
  void TearDown() override;

  std::filesystem::path dir_;
  std::unique_ptr<Daemon> daemon_;
};

/// A daemon on one of the hand-written scenes of configs/scenarios (`kScenario`, a file name
/// there), everything else as configured by default.
template <const char* kScenario>
class ScenarioE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o;
    o.scenario = kScenario;
    return o;
  }
};

}  // namespace rfgrasp::e2e
