// rfgraspd in its own process, DDS on, loopback only: a subscriber in this process sees the
// cell's state, the events of an inventory task submitted over REST, and the tags it found;
// another reads the arm on ROS 2's rt/joint_states, rt/tf and rt/tf_static.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <boost/asio.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "api/dds/bus.hpp"
#include "api/dds/markers.hpp"
#include "api/dds/robot_state.hpp"
#include "api/dds/test/inbox.hpp"
#include "clients/http_client.hpp"
#include "core/robot/robot_model.hpp"

extern char** environ;

namespace rfgrasp::e2e {
namespace {

using api::dds::CellStateMsg;
using api::dds::TagInventoryMsg;
using api::dds::TaskEventMsg;
using api::dds::testing::Inbox;
namespace fs = std::filesystem;

int freePort() {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  return a.local_endpoint().port();
}

class DaemonDdsE2eTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rfgrasp-dds-e2e-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "no-plugins");  // inventory needs no planner or policy
    port_ = freePort();
    domain_ = 100 + static_cast<int>(::getpid() % 120);
    cell_id_ = "e2e-" + std::to_string(::getpid());
    const std::string src = RFGRASP_SOURCE_DIR;
    std::ofstream cfg(dir_ / "cell.yaml");
    cfg << "cell: {name: dds-e2e, hardware: sim}\n"
        << "robot: {urdf: " << src << "/configs/robots/ur5e_cell.urdf, home_q_rad: [3.14159, "
        << "-1.2, 1.0, -1.37, -1.57, 0.0]}\n"
        << "rf:\n  reference_tags:\n"
        << "    - {epc: \"E28011700000020000000001\", p_W: [0.30, -0.55, 0.0]}\n"
        << "    - {epc: \"E28011700000020000000002\", p_W: [0.95, 0.45, 0.12]}\n"
        << "    - {epc: \"E28011700000020000000003\", p_W: [0.55, 0.15, 0.22]}\n"
        << "plugins: {dir: " << (dir_ / "no-plugins").string() << "}\n"
        << "api: {listen: 127.0.0.1:" << port_ << "}\n"
        << "dds: {enabled: true, required: true, localhost_only: true, domain_id: " << domain_
        << ", cell_id: " << cell_id_ << ", cell_state_period_s: 0.5}\n"
        << "sim: {scenario: " << src << "/configs/scenarios/open-block.yaml, seed: 3}\n";
  }
  void TearDown() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (HasFailure()) std::cerr << "daemon log:\n" << log() << "\n";
    fs::remove_all(dir_);
  }
  bool startDaemon() {
    const std::string log_path = (dir_ / "daemon.log").string();
    std::vector<std::string> args = {RFGRASPD_PATH, "--config", (dir_ / "cell.yaml").string(),
                                     "--data-dir", (dir_ / "data").string()};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    return rc == 0;
  }
  int stopDaemon() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  /// Polls GET /healthz until it answers 200 (bounded): the daemon publishes on DDS just
  /// before its HTTP listener opens, so a cell state seen on DDS does not mean REST is up yet.
  bool waitHttp(double timeout_s) const {
    client::Endpoint ep;
    ep.port = port_;
    ep.timeout_s = 2.0;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      auto r = client::request(ep, "GET", "/healthz", "");
      if (r && r->status == 200) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  Expected<client::Response> post(const std::string& target, const std::string& body) const {
    client::Endpoint ep;
    ep.port = port_;
    ep.timeout_s = 10.0;
    return client::request(ep, "POST", target, body);
  }
  std::string log() const {
    std::ifstream in(dir_ / "daemon.log");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  fs::path dir_;
  int port_ = 0;
  int domain_ = 0;
  std::string cell_id_;
  pid_t pid_ = -1;
};

TEST_F(DaemonDdsE2eTest, AnInventoryTaskIsFollowedOnDds) {
  Inbox<TaskEventMsg> events;
  Inbox<CellStateMsg> states;
  Inbox<TagInventoryMsg> tags;
  api::dds::BusOptions bus;
  bus.domain_id = domain_;
  bus.participant_name = "dds-e2e-dashboard";
  api::dds::SubscriberCallbacks cb;
  cb.on_task_event = events.sink();
  cb.on_cell_state = states.sink();
  cb.on_tags = tags.sink();
  auto sub = api::dds::Subscriber::create(bus, cb);
  ASSERT_TRUE(sub) << sub.error().message;
  Inbox<std::vector<api::dds::MarkerMsg>> markers;
  auto marker_sub = api::dds::MarkerSubscriber::create(bus, markers.sink());
  ASSERT_TRUE(marker_sub) << marker_sub.error().message;
  ASSERT_TRUE(startDaemon());

  auto mine = [&](const auto& m) { return m.cell_id == cell_id_; };
  // The daemon's first cell state, over the loopback from another process: discovery works
  // without a network. (Start-up calibrates the RF antennas first: bounded generously.)
  const auto idle =
      states.waitFor([&](const CellStateMsg& s) { return mine(s) && s.mode == "idle"; }, 120.0);
  ASSERT_TRUE(idle) << "no cell state on DDS";
  EXPECT_EQ(idle->name, "dds-e2e");
  EXPECT_EQ(idle->hardware, "sim");
  EXPECT_EQ(idle->q_rad.size(), 6u);
  ASSERT_TRUE(waitHttp(30.0)) << "the daemon's HTTP API did not come up";

  const auto t0 = std::chrono::steady_clock::now();
  auto created = post("/v1/tasks", R"({"kind": "inventory"})");
  ASSERT_TRUE(created) << created.error().message;
  ASSERT_EQ(created->status, 201) << created->body;
  const std::string id = nlohmann::json::parse(created->body)["id"];
  // Reported, not asserted: from sending the POST to its task.created arriving over DDS.
  if (events.waitFor([&](const TaskEventMsg& e) { return mine(e) && e.task_id == id; }, 10.0)) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "POST /v1/tasks -> task.created on DDS: " << ms << " ms (upper bound)\n";
  }

  const auto finished = events.waitFor(
      [&](const TaskEventMsg& e) {
        return mine(e) && e.task_id == id && e.type == "task.finished";
      },
      120.0);
  ASSERT_TRUE(finished) << "no task.finished on DDS";
  EXPECT_EQ(finished->state, "succeeded") << finished->data_json;
  const auto first =
      events.waitFor([&](const TaskEventMsg& e) { return mine(e) && e.task_id == id; }, 1.0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->type, "task.created");
  EXPECT_GT(first->stamp.sec, 0);  // builtin_interfaces/Time, the same instant as `at`
  EXPECT_EQ(first->stamp, api::dds::RosTime::fromRfc3339(first->at));
  EXPECT_EQ(first->task_kind, "inventory");
  EXPECT_LT(first->seq, finished->seq);
  const auto busy = states.waitFor(
      [&](const CellStateMsg& s) { return mine(s) && s.mode == "busy" && s.running_task == id; },
      1.0);
  EXPECT_TRUE(busy) << "the cell was never seen busy with " << id;

  // open-block.yaml: the target's tag at (0.66, 0, 0.0501), the can's at (0.75, -0.1, 0.1001).
  const auto inv = tags.waitFor([&](const TagInventoryMsg& m) { return mine(m); }, 10.0);
  ASSERT_TRUE(inv) << "no tags on DDS";
  EXPECT_EQ(inv->task_id, id);
  const std::map<std::string, std::array<double, 3>> truth = {
      {"3034257BF400B7800000002A", {0.66, 0.0, 0.0501}},
      {"3034257BF400C3400000002B", {0.75, -0.1, 0.1001}}};
  int found = 0;
  for (const auto& t : inv->tags) {
    auto it = truth.find(t.epc);
    if (it == truth.end()) continue;
    const double d = std::hypot(t.p_W_m[0] - it->second[0], t.p_W_m[1] - it->second[1],
                                t.p_W_m[2] - it->second[2]);
    EXPECT_LT(d, 0.03) << t.epc;
    ++found;
  }
  EXPECT_EQ(found, 2);
  // RViz's picture: a DELETEALL, then one 3-sigma ellipsoid per inventoried tag.
  const auto inventoryMarkers = [](const std::vector<api::dds::MarkerMsg>& a) {
    return std::count_if(a.begin(), a.end(), [](const auto& m) { return m.ns == "inventory"; });
  };
  const auto picture = markers.waitFor(
      [&](const auto& a) {
        return inventoryMarkers(a) == static_cast<std::ptrdiff_t>(inv->tags.size());
      },
      10.0);
  ASSERT_TRUE(picture) << "no marker array with the inventory on rt/rfgrasp/markers";
  EXPECT_EQ(picture->front().action, api::dds::MarkerMsg::kDeleteAll);

  EXPECT_EQ(stopDaemon(), 0);
}

TEST_F(DaemonDdsE2eTest, TheArmIsOnTheRos2TopicsAsRobotStatePublisherPutsIt) {
  using api::dds::JointStateMsg;
  using api::dds::TransformMsg;
  struct Tf {
    std::vector<TransformMsg> transforms;
    bool fixed = false;
  };
  Inbox<JointStateMsg> joints;
  Inbox<Tf> tfs;
  api::dds::BusOptions bus;
  bus.domain_id = domain_;
  bus.participant_name = "dds-e2e-rviz";
  api::dds::RobotStateCallbacks cb;
  cb.on_joints = joints.sink();
  cb.on_transforms = [sink = tfs.sink()](const std::vector<TransformMsg>& t, bool fixed) {
    sink(Tf{t, fixed});
  };
  auto sub = api::dds::RobotStateSubscriber::create(bus, cb);
  ASSERT_TRUE(sub) << sub.error().message;
  ASSERT_TRUE(startDaemon());

  // The idle cell's joints as REST reports them; the URDF gives the frames they put the arm in.
  ASSERT_TRUE(waitHttp(120.0)) << "the daemon's HTTP API did not come up";
  client::Endpoint ep;
  ep.port = port_;
  auto cell = client::request(ep, "GET", "/v1/cell", "");
  ASSERT_TRUE(cell && cell->status == 200);
  const auto q_rad = nlohmann::json::parse(cell->body)["q_rad"].get<std::vector<double>>();
  ASSERT_EQ(q_rad.size(), 6u);
  JointVector q;
  for (int i = 0; i < 6; ++i) q[i] = q_rad[static_cast<std::size_t>(i)];
  const std::string urdf = std::string(RFGRASP_SOURCE_DIR) + "/configs/robots/ur5e_cell.urdf";
  auto model = robot::RobotModel::loadFile(urdf);
  ASSERT_TRUE(model) << model.error().message;
  const auto js = joints.waitFor([](const JointStateMsg& j) { return !j.name.empty(); }, 30.0);
  ASSERT_TRUE(js) << "no joint state on rt/joint_states";
  EXPECT_EQ(js->name, model->jointNames());
  ASSERT_EQ(js->position.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(js->position[static_cast<std::size_t>(i)], q[i], 1e-9);
  const double now_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  EXPECT_NEAR(js->stamp.sec + js->stamp.nanosec * 1e-9, now_s, 60.0);  // builtin_interfaces/Time

  const auto fixed = tfs.waitFor([](const Tf& t) { return t.fixed; }, 30.0);
  ASSERT_TRUE(fixed) << "no rt/tf_static";
  const auto moving =
      tfs.waitFor([](const Tf& t) { return !t.fixed && !t.transforms.empty(); }, 30.0);
  ASSERT_TRUE(moving) << "no rt/tf";
  // Walk the tree from the camera's optical frame up to world, as tf2 would.
  std::map<std::string, TransformMsg> parent_of;
  for (const auto* set : {&fixed->transforms, &moving->transforms}) {
    for (const auto& t : *set) parent_of[t.child_frame] = t;
  }
  auto pose = [](const TransformMsg& t) {
    geometry::Pose T = geometry::Pose::Identity();
    T.linear() = Eigen::Quaterniond(t.rotation_xyzw[3], t.rotation_xyzw[0], t.rotation_xyzw[1],
                                    t.rotation_xyzw[2])
                     .toRotationMatrix();
    T.translation() = geometry::Vec3(t.translation_m[0], t.translation_m[1], t.translation_m[2]);
    return T;
  };
  auto chain = [&](std::string frame) {
    geometry::Pose T = geometry::Pose::Identity();
    int hops = 0;
    while (frame != "world" && hops++ < 20) {
      auto it = parent_of.find(frame);
      if (it == parent_of.end()) break;
      T = pose(it->second) * T;
      frame = it->second.parent_frame;
    }
    EXPECT_EQ(frame, "world");
    return T;
  };
  const geometry::Pose camera = chain("camera_color_optical_frame");
  const geometry::Pose expected = model->cameraPose(q);
  EXPECT_LT((camera.translation() - expected.translation()).norm(), 1e-3);
  EXPECT_LT((camera.linear() - expected.linear()).norm(), 1e-3);
  EXPECT_LT((chain("tcp").translation() - model->tcpPose(q).translation()).norm(), 1e-3);
  EXPECT_EQ(stopDaemon(), 0) << log();
}

}  // namespace
}  // namespace rfgrasp::e2e
