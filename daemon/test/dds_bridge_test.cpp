// The DDS bridge over the real task service (scripted runner, fake cell) and a real Fast DDS
// domain on the loopback: what a dashboard subscribed to the three topics sees.
#include "daemon/dds_bridge.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "api/dds/bus.hpp"
#include "api/dds/camera_topics.hpp"
#include "api/dds/test/inbox.hpp"
#include "daemon/task_service.hpp"
#include "daemon/test/fakes.hpp"

namespace rfgrasp::daemon {
namespace {

using api::dds::CellStateMsg;
using api::dds::TagInventoryMsg;
using api::dds::TaskEventMsg;
using api::dds::testing::Inbox;

class DdsBridgeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = std::filesystem::temp_directory_path() /
           ("rfgrasp-dds-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    journal_ = std::move(*Journal::open((dir_ / "journal.db").string()));
    TaskServiceOptions options;
    options.cell_name = "test-cell";
    service_ = std::make_unique<TaskService>(*journal_, runner_, cell_, plugins_, options);
    ASSERT_TRUE(service_->start());
    // A domain per test process; a cell id per test, so that nothing else on the domain
    // could pass a check.
    config_.domain_id = 100 + static_cast<int>(::getpid() % 120);
    config_.cell_id = "bridge-" + std::to_string(::getpid()) + "-" + name;
    config_.localhost_only = true;
    // Long: every cell state seen in these tests was published because the state changed.
    config_.cell_state_period_s = 3600.0;

    api::dds::BusOptions bus;
    bus.domain_id = config_.domain_id;
    bus.participant_name = "dashboard";
    api::dds::SubscriberCallbacks cb;
    cb.on_task_event = events_.sink();
    cb.on_cell_state = states_.sink();
    cb.on_tags = tags_.sink();
    auto sub = api::dds::Subscriber::create(bus, cb);
    ASSERT_TRUE(sub) << sub.error().message;
    subscriber_ = std::move(*sub);
  }
  void TearDown() override {
    bridge_.reset();
    subscriber_.reset();
    service_.reset();
    journal_.reset();
    std::filesystem::remove_all(dir_);
  }
  void startBridge() {
    auto b = DdsBridge::start(*service_, config_);
    ASSERT_TRUE(b) << b.error().message;
    bridge_ = std::move(*b);
  }
  bool mine(const std::string& cell_id) const { return cell_id == config_.cell_id; }

  std::filesystem::path dir_;
  testing::ScriptedRunner runner_;
  testing::FakeCell cell_;
  testing::FakePlugins plugins_;
  std::unique_ptr<Journal> journal_;
  std::unique_ptr<TaskService> service_;
  config::DdsConfig config_;
  Inbox<TaskEventMsg> events_;
  Inbox<CellStateMsg> states_;
  Inbox<TagInventoryMsg> tags_;
  std::unique_ptr<api::dds::Subscriber> subscriber_;
  std::unique_ptr<DdsBridge> bridge_;
};

TEST_F(DdsBridgeTest, EveryTaskEventGoesOutWithTheJournalsSequence) {
  startBridge();
  runner_.setHold(false);
  engine::TaskSpec spec;
  spec.epc_hex = "3034257BF7194E4000000001";
  auto r = service_->submit(spec, std::nullopt, "fp");
  ASSERT_TRUE(r) << r.error().message;
  const std::string id = r->task.id;
  const auto finished = events_.waitFor(
      [&](const TaskEventMsg& e) { return mine(e.cell_id) && e.type == "task.finished"; });
  ASSERT_TRUE(finished);
  EXPECT_EQ(finished->task_id, id);
  EXPECT_EQ(finished->state, "succeeded");

  // What DDS carried is the journal's stream, event for event.
  auto journaled = service_->eventsAfter(0);
  ASSERT_TRUE(journaled);
  std::vector<TaskEventMsg> got;
  for (const auto& e : events_.items()) {
    if (mine(e.cell_id)) got.push_back(e);
  }
  ASSERT_EQ(got.size(), journaled->size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].seq, (*journaled)[i].id);
    EXPECT_EQ(got[i].type, (*journaled)[i].type);
    EXPECT_EQ(got[i].task_id, id);
    EXPECT_EQ(got[i].at, (*journaled)[i].at);
  }
  ASSERT_GE(got.size(), 4u);
  EXPECT_EQ(got[0].type, "task.created");
  EXPECT_EQ(got[0].state, "queued");
  EXPECT_EQ(got[0].task_kind, "retrieve");
  EXPECT_EQ(got[1].type, "task.started");
  EXPECT_EQ(got[2].type, "task.phase");
  EXPECT_EQ(got[2].phase, "exploring");
}

TEST_F(DdsBridgeTest, CellStateFollowsBusyIdleAndEstopAsTheyHappen) {
  startBridge();
  // The state at start, before anything happened.
  const auto first = states_.waitFor([&](const CellStateMsg& s) { return mine(s.cell_id); });
  ASSERT_TRUE(first);
  EXPECT_EQ(first->mode, "idle");
  EXPECT_EQ(first->name, "test-cell");
  EXPECT_EQ(first->hardware, "sim");
  ASSERT_EQ(first->plugins.size(), 1u);
  EXPECT_EQ(first->plugins[0].version, "1.0.0");
  EXPECT_FALSE(first->at.empty());

  engine::TaskSpec spec;
  spec.epc_hex = "3034257BF7194E4000000002";
  auto r = service_->submit(spec, std::nullopt, "fp");
  ASSERT_TRUE(r);
  ASSERT_TRUE(runner_.waitStarted(1));
  const std::string id = r->task.id;
  const auto busy = states_.waitFor([&](const CellStateMsg& s) {
    return mine(s.cell_id) && s.mode == "busy" && s.running_task == id;
  });
  ASSERT_TRUE(busy) << "no busy state for " << id;
  runner_.release();
  // Idle with nothing queued: the state at start, and again once the task is done.
  const auto idle = states_.waitForCount(
      [&](const CellStateMsg& s) {
        return mine(s.cell_id) && s.mode == "idle" && s.queued_tasks == 0;
      },
      2);
  ASSERT_EQ(idle.size(), 2u);
  EXPECT_EQ(idle[1].running_task, "");

  ASSERT_TRUE(service_->emergencyStop("person in the cell"));
  const auto estop =
      states_.waitFor([&](const CellStateMsg& s) { return mine(s.cell_id) && s.mode == "estop"; });
  ASSERT_TRUE(estop);
  EXPECT_NE(estop->fault.find("person in the cell"), std::string::npos) << estop->fault;
}

TEST_F(DdsBridgeTest, ASucceededInventoryIsPublishedAsTags) {
  startBridge();
  engine::InventoryEntry tag;
  tag.epc_hex = "3034257BF400B7800000002A";
  tag.class_name = "block";
  tag.p_W = {0.66, 0.0, 0.05};
  tag.Sigma_p = geometry::Mat3::Identity() * 1e-6;
  tag.read_count = 12;
  runner_.next.inventory = {tag};
  runner_.setHold(false);
  engine::TaskSpec spec;
  spec.kind = engine::TaskKind::kInventory;
  auto r = service_->submit(spec, std::nullopt, "fp");
  ASSERT_TRUE(r) << r.error().message;
  const auto got = tags_.waitFor([&](const TagInventoryMsg& m) { return mine(m.cell_id); });
  ASSERT_TRUE(got);
  EXPECT_EQ(got->task_id, r->task.id);
  ASSERT_EQ(got->tags.size(), 1u);
  EXPECT_EQ(got->tags[0].epc, tag.epc_hex);
  EXPECT_EQ(got->tags[0].class_name, "block");
  EXPECT_NEAR(got->tags[0].sigma_m, 1e-3, 1e-12);
  EXPECT_EQ(got->tags[0].read_count, 12);

  // A restarted bridge (a restarted daemon) publishes the journaled inventory at once.
  bridge_.reset();
  Inbox<TagInventoryMsg> late;
  api::dds::BusOptions bus;
  bus.domain_id = config_.domain_id;
  api::dds::SubscriberCallbacks cb;
  cb.on_tags = late.sink();
  auto sub = api::dds::Subscriber::create(bus, cb);
  ASSERT_TRUE(sub);
  startBridge();
  const auto again = late.waitFor([&](const TagInventoryMsg& m) { return mine(m.cell_id); });
  ASSERT_TRUE(again);
  EXPECT_EQ(again->task_id, r->task.id);
  EXPECT_EQ(again->tags.size(), 1u);
}

TEST_F(DdsBridgeTest, ACapturedFrameGoesOutOnTheCameraTopics) {
  api::dds::BusOptions bus;
  bus.domain_id = config_.domain_id;
  bus.participant_name = "rviz";
  Inbox<api::dds::ImageMsg> colors, depths;
  Inbox<api::dds::CameraInfoMsg> infos;
  api::dds::CameraCallbacks cb;
  cb.on_color = colors.sink();
  cb.on_info = infos.sink();
  cb.on_depth = depths.sink();
  auto sub = api::dds::CameraSubscriber::create(bus, cb);
  ASSERT_TRUE(sub) << sub.error().message;
  startBridge();
  for (int i = 0; i < 250 && (*sub)->matchedWriters(api::dds::kDepthImageTopic) < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  hw::RgbdFrame f;
  f.intrinsics.width_px = 8;
  f.intrinsics.height_px = 6;
  f.intrinsics.fx_px = 7.5;
  f.intrinsics.cx_px = 4.0;
  f.rgb.assign(8 * 6 * 3, 200);
  f.depth_m.assign(8 * 6, 0.5f);
  f.stamp_s = 1714557600.5;
  // Best effort: hand frames on until one of each arrived (the engine captures many).
  for (int i = 0;
       i < 50 && (colors.items().empty() || infos.items().empty() || depths.items().empty()); ++i) {
    bridge_->onFrame(f);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const auto c = colors.waitFor([](const auto&) { return true; }, 5.0);
  const auto k = infos.waitFor([](const auto&) { return true; }, 5.0);
  const auto d = depths.waitFor([](const auto&) { return true; }, 5.0);
  ASSERT_TRUE(c && k && d);
  EXPECT_EQ(c->encoding, "rgb8");
  EXPECT_EQ(c->frame_id, "camera_color_optical_frame");  // the tf frame of the hand-eye
  EXPECT_EQ(c->width, 8u);
  EXPECT_EQ(c->step, 24u);
  EXPECT_EQ(c->data, f.rgb);
  EXPECT_EQ(c->stamp, (api::dds::RosTime{1714557600, 500000000}));
  EXPECT_EQ(k->k[0], 7.5);
  EXPECT_EQ(k->k[2], 4.0);
  EXPECT_EQ(k->p[3], 0.0);
  EXPECT_EQ(d->encoding, "32FC1");
  EXPECT_EQ(d->data.size(), 8u * 6u * 4u);
}

TEST_F(DdsBridgeTest, ABadDomainFailsToStartWithTheReason) {
  config_.domain_id = 500;  // the config reader refuses this; the bridge must too
  auto b = DdsBridge::start(*service_, config_);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("DDS domain id 500 is out of range; expected 0..232"),
            std::string::npos)
      << b.error().message;
}

}  // namespace
}  // namespace rfgrasp::daemon
