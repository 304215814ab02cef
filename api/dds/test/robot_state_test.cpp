// rt/joint_states, rt/tf and rt/tf_static over a real Fast DDS domain on the loopback, read
// with the ROS 2 type names (sensor_msgs::msg::dds_::JointState_, tf2_msgs::msg::dds_::TFMessage_)
// and tf2's QoS.
#include "api/dds/robot_state.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>

#include "api/dds/markers.hpp"
#include "api/dds/test/inbox.hpp"

namespace rfgrasp::api::dds {
namespace {

using testing::Inbox;

BusOptions uniqueBus() {
  BusOptions o;
  o.domain_id = 100 + static_cast<int>((::getpid() + 7) % 120);
  o.localhost_only = true;
  return o;
}

struct Transforms {
  std::vector<TransformMsg> transforms;
  bool fixed = false;
};

TEST(RobotStateTest, JointStatesAndTransformsArriveWithEveryField) {
  const auto bus = uniqueBus();
  auto pub = RobotStatePublisher::create(bus);
  ASSERT_TRUE(pub) << pub.error().message;
  // The static transforms are written before anyone listens: transient local keeps them.
  const TransformMsg camera{RosTime{100, 5},
                            "tool0",
                            "camera_color_optical_frame",
                            {0.0, -0.07, 0.04},
                            {0.0, 0.0, 0.7071067811865476, 0.7071067811865476}};
  ASSERT_TRUE((*pub)->publishTransforms({camera}, true));

  Inbox<JointStateMsg> joints;
  Inbox<Transforms> tfs;
  RobotStateCallbacks cb;
  cb.on_joints = joints.sink();
  cb.on_transforms = [sink = tfs.sink()](const std::vector<TransformMsg>& t, bool fixed) {
    sink(Transforms{t, fixed});
  };
  auto sub = RobotStateSubscriber::create(bus, cb);
  ASSERT_TRUE(sub) << sub.error().message;
  const auto fixed = tfs.waitFor([](const Transforms& t) { return t.fixed; });
  ASSERT_TRUE(fixed);
  ASSERT_EQ(fixed->transforms.size(), 1u);
  EXPECT_EQ(fixed->transforms[0], camera);

  // Volatile topics: write once the reader has matched, as a joint state broadcaster would
  // keep writing.
  for (int i = 0; i < 200 && ((*pub)->matchedReaders(kJointStatesTopic) < 1 ||
                              (*pub)->matchedReaders(kTfTopic) < 1);
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ((*pub)->matchedReaders(kJointStatesTopic), 1);
  const JointStateMsg js{RosTime{101, 7},
                         "",
                         {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"},
                         {3.14159, -1.2, 1.0},
                         {0.0, 0.1, 0.0},
                         {}};
  ASSERT_TRUE((*pub)->publishJoints(js));
  const std::vector<TransformMsg> moving{
      {RosTime{101, 7}, "base_link", "shoulder_link", {0.0, 0.0, 0.1625}, {0, 0, 0, 1}},
      {RosTime{101, 7}, "shoulder_link", "upper_arm_link", {0.0, 0.0, 0.0}, {0.5, 0.5, 0.5, 0.5}}};
  ASSERT_TRUE((*pub)->publishTransforms(moving, false));
  const auto got = joints.waitFor([](const JointStateMsg&) { return true; });
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, js);
  const auto tf = tfs.waitFor([](const Transforms& t) { return !t.fixed; });
  ASSERT_TRUE(tf);
  EXPECT_EQ(tf->transforms, moving);
  EXPECT_EQ((*sub)->matchedWriters(kTfStaticTopic), 1);
}

TEST(RobotStateTest, ALateJoinerGetsTheLastMarkerArray) {
  BusOptions bus = uniqueBus();
  auto pub = MarkerPublisher::create(bus);
  ASSERT_TRUE(pub) << pub.error().message;
  MarkerMsg clear;
  clear.action = MarkerMsg::kDeleteAll;
  MarkerMsg region;
  region.stamp = {100, 1};
  region.ns = "occluded_regions";
  region.id = 3;
  region.position = {0.6, 0.0, 0.05};
  region.orientation_xyzw = {0.0, 0.0, 0.7071067811865476, 0.7071067811865476};
  region.scale = {0.04, 0.08, 0.12};
  region.color_rgba = {0.86f, 0.15f, 0.15f, 0.35f};
  MarkerMsg path;
  path.ns = "camera_path";
  path.type = MarkerMsg::kLineStrip;
  path.points = {{0.5, 0.1, 0.5}, {0.6, 0.0, 0.4}};
  path.text = "plan";
  ASSERT_TRUE((*pub)->publish({clear}));
  const std::vector<MarkerMsg> last{clear, region, path};
  ASSERT_TRUE((*pub)->publish(last));
  Inbox<std::vector<MarkerMsg>> arrays;
  auto sub = MarkerSubscriber::create(bus, arrays.sink());
  ASSERT_TRUE(sub) << sub.error().message;
  const auto got = arrays.waitFor([](const auto&) { return true; });
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, last);  // keep last 1, transient local: only the newest array
}

}  // namespace
}  // namespace rfgrasp::api::dds
