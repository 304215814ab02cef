#include "tests/e2e/daemon_fixture.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <chrono>
#include <fstream>
#include <iostream>
#include <thread>

extern char** environ;

namespace rfgrasp::e2e {

using nlohmann::json;
namespace fs = std::filesystem;

int freePort() {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  return a.local_endpoint().port();
}

bool finished(const json& t) {
  const std::string s = t.value("state", "");
  return s != "queued" && s != "running";
}

Daemon::Daemon(fs::path dir, int port, CellOptions options)
    : dir_(std::move(dir)), port_(port), options_(std::move(options)) {
  const std::string src = RFGRASP_SOURCE_DIR;
  std::ofstream cfg(dir_ / "cell.yaml");
  cfg << "cell: {name: e2e, hardware: " << options_.hardware << "}\n"
      << options_.devices_yaml << "robot: {urdf: " << src
      << "/configs/robots/ur5e_cell.urdf, home_q_rad: [3.14159, -1.2, 1.0, -1.37, -1.57, 0.0]}\n"
      << "rf:\n"
      << options_.rf_extra << "  reference_tags:\n"
      << "    - {epc: \"E28011700000020000000001\", p_W: [0.30, -0.55, 0.0]}\n"
      << "    - {epc: \"E28011700000020000000002\", p_W: [0.95, 0.45, 0.12]}\n"
      << "    - {epc: \"E28011700000020000000003\", p_W: [0.55, 0.15, 0.22]}\n";
  if (!options_.catalog.empty()) cfg << "  catalog: " << options_.catalog << "\n";
  cfg << "plugins:\n  dir: " << options_.plugin_dir << "\n  data_dir: " << src
      << "/plugins/grasp_rf_dqn/weights\n"
      << "  planner: {name: " << options_.planner << ", params: " << options_.planner_params
      << "}\n  grasp_policy: {name: " << options_.grasp_policy << "}\n"
      << (options_.plugins_extra.empty() ? "" : "  " + options_.plugins_extra + "\n")
      << "api: {listen: \"" << options_.listen_host << ":" << port_ << "\""
      << (options_.api_extra.empty() ? "" : ", " + options_.api_extra) << "}\n"
      << "sim: {scenario: " << src << "/configs/scenarios/" << options_.scenario
      << ", seed: " << options_.seed
      << (options_.sim_extra.empty() ? "" : ", " + options_.sim_extra) << "}\n";
}

Daemon::~Daemon() { stop(SIGKILL); }

bool Daemon::start() {
  const std::string config = (dir_ / "cell.yaml").string();
  const std::string data = (dir_ / "data").string();
  const std::string log = (dir_ / "daemon.log").string();
  std::vector<std::string> args = {RFGRASPD_PATH, "--config", config, "--data-dir", data};
  if (!options_.auth_file.empty()) {
    args.push_back("--auth");
    args.push_back(options_.auth_file);
  }
  args.insert(args.end(), options_.daemon_args.begin(), options_.daemon_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return false;
  // Wait for the daemon to answer (bounded); give up early when it has exited.
  for (int i = 0; i < 600; ++i) {
    auto r = get("/healthz");
    if (r && r->status == 200) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      pid_ = -1;
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

int Daemon::stop(int sig) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, sig);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

client::Endpoint Daemon::endpoint() const {
  client::Endpoint ep;
  ep.port = port_;
  ep.timeout_s = 10.0;
  ep.token = token_;
  return ep;
}

Expected<client::Response> Daemon::get(const std::string& target) const {
  return client::request(endpoint(), "GET", target);
}

Expected<client::Response> Daemon::post(const std::string& target, const std::string& body,
                                        std::map<std::string, std::string> headers) const {
  return client::request(endpoint(), "POST", target, body, headers);
}

json Daemon::waitTask(const std::string& id, double timeout_s,
                      const std::function<bool(const json&)>& done) const {
  json last;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    auto r = get("/v1/tasks/" + id);
    if (r && r->status == 200) {
      last = json::parse(r->body);
      if (done(last)) return last;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return last;
}

std::string Daemon::submit(const json& request) const {
  auto r = post("/v1/tasks", request.dump());
  if (!r) {
    ADD_FAILURE() << "POST /v1/tasks " << request.dump() << ": " << r.error().message;
    return "";
  }
  if (r->status != 201) {
    ADD_FAILURE() << "POST /v1/tasks " << request.dump() << " answered " << r->status << ": "
                  << r->body;
    return "";
  }
  return json::parse(r->body)["id"];
}

std::string Daemon::log() const {
  std::ifstream in(dir_ / "daemon.log");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void DaemonE2eTest::SetUp() {
  dir_ =
      fs::temp_directory_path() / ("rfgrasp-e2e-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  prepare();
  if (HasFatalFailure()) return;
  // freePort() finds a port free only for now: an emulated device of the daemon's own, binding
  // an ephemeral port before the daemon's HTTP listener opens, can take it first. The daemon then
  // exits saying so, and starting again on another port is the remedy (bounded).
  for (int attempt = 1;; ++attempt) {
    daemon_ = std::make_unique<Daemon>(dir_, freePort(), cellOptions());
    if (daemon_->start()) break;
    const std::string log = daemon_->log();
    const bool port_taken = log.find("cannot listen on") != std::string::npos &&
                            log.find("Address already in use") != std::string::npos;
    ASSERT_TRUE(port_taken && attempt < 3) << log;
    std::cerr << "the API's port was taken before the daemon could listen on it; again\n";
    daemon_.reset();
    fs::remove(dir_ / "daemon.log");
  }
}

void DaemonE2eTest::TearDown() {
  if (HasFailure() && daemon_) std::cerr << "daemon log:\n" << daemon_->log() << "\n";
  daemon_.reset();
  fs::remove_all(dir_);
}

EventRecorder::EventRecorder(const Daemon& daemon, double timeout_s)
    : reader_([this, ep = daemon.endpoint(), timeout_s]() mutable {
        ep.timeout_s = timeout_s;
        client::readEvents(ep, 0, [this](const client::Event& e) {
          events_.push_back(e);
          return e.type != "task.finished";
        });
      }) {
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
}

EventRecorder::~EventRecorder() {
  if (reader_.joinable()) reader_.join();
}

std::vector<client::Event> EventRecorder::finish() {
  if (reader_.joinable()) reader_.join();
  return std::move(events_);
}

CellOptions emulatedRealCell(const std::string& gripper_link) {
  CellOptions o;
  o.hardware = "real";
  // A watchdog of 0.5 s of wall time (250 cycles, times the time scale): two end-to-end tests
  // side by side on two cores must not starve the driver past it.
  o.devices_yaml =
      "arm: {driver: ur_rtde, host: 127.0.0.1, watchdog_cycles: 250}\n"
      "gripper: {driver: robotiq_2f85, tcp: {host: 127.0.0.1}}\n"
      "camera: {driver: realsense_ros}\n"
      "emulator: {time_scale: 8, gripper_link: " +
      gripper_link + "}\n";
  o.rf_extra = "  reader: {driver: llrp, host: 127.0.0.1}\n";
  return o;
}

}  // namespace rfgrasp::e2e
