// Both DQN grasp plugins loaded as plugins: descriptors, weights errors, the self-test with the
// shipped weights, and decide() on a canned scene (its time is printed, not asserted).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "core/geometry/top_down.hpp"
#include "plugins/dqn_core/dqn_policy.hpp"
#include "plugins/loader/plugin_library.hpp"

namespace rfgrasp::plugin {
namespace {

using geometry::Vec3;

std::string pluginPath(const std::string& name) {
  return std::string(RFGRASP_TEST_PLUGIN_DIR) + "/lib" + name + ".so";
}

class GraspPluginTest : public ::testing::TestWithParam<std::string> {
 protected:
  std::shared_ptr<GraspPolicy> make() {
    auto lib = PluginLibrary::open(pluginPath(GetParam()), RFGRASP_PLUGIN_GRASP_POLICY);
    EXPECT_TRUE(lib) << (lib ? "" : lib.error().message);
    if (!lib) return nullptr;
    EXPECT_EQ((*lib)->info().name, GetParam());
    EXPECT_EQ((*lib)->info().version, "1.0.0");
    auto p = (*lib)->createGraspPolicy();
    EXPECT_TRUE(p);
    return p ? *p : nullptr;
  }
  GraspContext shippedWeights() {
    GraspContext c;
    c.data_dir = RFGRASP_WEIGHTS_DIR;
    return c;
  }
  // Each plugin reads its own shipped weights (grasp_rf_dqn.pt, grasp_color_dqn.pt).
  std::string params() const { return ""; }
};

TEST_P(GraspPluginTest, MissingWeightsAreAClearError) {
  auto p = make();
  ASSERT_TRUE(p);
  GraspContext c;
  c.data_dir = (std::filesystem::temp_directory_path() / "rfgrasp_nothing_here").string();
  auto r = p->configure(c, "");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  EXPECT_NE(r.error().message.find(GetParam() + ".pt"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("weights"), std::string::npos);
}

TEST_P(GraspPluginTest, LeansBeyondTheEnginesOrTooManyAreAClearError) {
  auto p = make();
  ASSERT_TRUE(p);
  auto r = p->configure(shippedWeights(), params() + "leans_rad: [0.3, 0.9]\n");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("leans_rad[1]: must be in (0, 0.6]"), std::string::npos)
      << r.error().message;
  r = p->configure(shippedWeights(), params() + "leans_rad: [0.1, 0.2, 0.3, 0.4]\n");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("at most 3 leans"), std::string::npos) << r.error().message;
  // None: straight down only.
  EXPECT_TRUE(p->configure(shippedWeights(), params() + "leans_rad: []\n"));
  // Their approach: a length along the tool's axis, half a metre at most.
  r = p->configure(shippedWeights(), params() + "lean_approach_m: 0.8\n");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("lean_approach_m"), std::string::npos) << r.error().message;
  EXPECT_TRUE(p->configure(shippedWeights(), params() + "lean_approach_m: 0.2\n"));
}

TEST_P(GraspPluginTest, ShippedWeightsPassTheSelfTest) {
  auto p = make();
  ASSERT_TRUE(p);
  auto r = p->configure(shippedWeights(), params());
  ASSERT_TRUE(r) << r.error().message;
  auto st = p->selfTest();
  EXPECT_TRUE(st) << st.error().message;
}

TEST_P(GraspPluginTest, DecidesOnACannedBlock) {
  auto p = make();
  ASSERT_TRUE(p);
  ASSERT_TRUE(p->configure(shippedWeights(), params() + "threads: 2\n"));
  const Vec3 block(0.7, -0.05, 0.025);
  const auto maps = dqn::cannedBlockMaps(block, Vec3(0.05, 0.05, 0.05));
  GraspRequest req;
  req.maps = &maps;
  req.tag.seen = true;
  req.tag.p_W = block;
  req.tag.Sigma_p = geometry::Mat3::Identity() * 1e-4;
  req.target_color = Vec3(0.1, 0.6, 0.15);
  std::vector<double> ms;
  Expected<GraspDecision> d = fail(ErrorCode::kInternal, "not run");
  for (int i = 0; i < 5; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    d = p->decide(req);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_TRUE(d) << d.error().message;
  }
  std::sort(ms.begin(), ms.end());
  std::printf("%s decide() over 16 rotations at 224 px, 2 threads: median %.1f ms\n",
              GetParam().c_str(), ms[2]);
  EXPECT_LT(std::abs(d->p_W.x() - block.x()), 0.025 + 0.002);
  EXPECT_LT(std::abs(d->p_W.y() - block.y()), 0.025 + 0.002);
  EXPECT_GE(d->rotation_index, 0);
  EXPECT_LT(d->rotation_index, 16);
  // A lone block on the open table clears straight down: no lean.
  EXPECT_EQ(d->tilt_rad, 0.0);
  // A request without what the policy attends to is refused.
  GraspRequest bare;
  bare.maps = &maps;
  auto refused = p->decide(bare);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
}

TEST_P(GraspPluginTest, RefusesWhereTheWristWouldMeetAWallUnlessALeanClearsIt) {
  auto loaded = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                            "/configs/robots/ur5e_cell.urdf");
  ASSERT_TRUE(loaded) << loaded.error().message;
  auto robot = std::make_shared<const robot::RobotModel>(std::move(*loaded));
  const Vec3 block(0.7, -0.05, 0.025);
  auto maps = dqn::cannedBlockMaps(block, Vec3(0.05, 0.05, 0.05));
  // A 10 cm column, 40 cm tall, where the wrist's first link is when the tcp grasps the block:
  // every grasp near the block straight down puts that link into it.
  auto q = robot->inverseKinematicsNearest(geometry::topDownPose(block, 0.0),
                                           dqn::ArmCheckOptions{}.seed_q);
  ASSERT_TRUE(q);
  Vec3 wrist = Vec3::Zero();
  for (const robot::PlacedSphere& s : robot->placedSpheres(*q)) {
    if (s.link == "wrist_1_link") wrist = s.center_W;
  }
  for (int r = 0; r < maps.height_px; ++r) {
    for (int c = 0; c < maps.width_px; ++c) {
      const Vec3 d = maps.pixelCenter_W(r, c) - wrist;
      if (std::abs(d.x()) < 0.05 && std::abs(d.y()) < 0.05) maps.height_m[maps.index(r, c)] = 0.4f;
    }
  }
  GraspRequest req;
  req.maps = &maps;
  req.tag.seen = true;
  req.tag.p_W = block;
  req.tag.Sigma_p = geometry::Mat3::Identity() * 1e-4;
  req.target_color = Vec3(0.1, 0.6, 0.15);
  GraspContext with_robot = shippedWeights();
  with_robot.robot = robot;
  {
    auto p = make();
    ASSERT_TRUE(p);
    ASSERT_TRUE(p->configure(with_robot, params() + "leans_rad: []\n"));
    auto d = p->decide(req);
    ASSERT_FALSE(d) << "grasp at " << d->p_W.transpose();
    EXPECT_EQ(d.error().code, ErrorCode::kUnreachable);
    EXPECT_NE(d.error().message.find("arm"), std::string::npos) << d.error().message;
  }
  {
    // Leaning, the wrist swings out of the column: the grasp leans, and no sphere of the
    // wrist's first link is within its radius of the column there.
    auto p = make();
    ASSERT_TRUE(p);
    ASSERT_TRUE(p->configure(with_robot, params()));
    auto d = p->decide(req);
    ASSERT_TRUE(d) << d.error().message;
    EXPECT_GT(std::abs(d->tilt_rad) + std::abs(d->pitch_rad), 0.0);
    auto leant = robot->inverseKinematicsNearest(
        geometry::graspPose(d->p_W, d->yaw_rad, {d->tilt_rad, d->pitch_rad}),
        dqn::ArmCheckOptions{}.seed_q);
    ASSERT_TRUE(leant);
    for (const robot::PlacedSphere& s : robot->placedSpheres(*leant)) {
      if (s.link != "wrist_1_link") continue;
      const Vec3 off = s.center_W - wrist;
      EXPECT_GT(std::max(std::abs(off.x()), std::abs(off.y())) - 0.05, s.radius_m)
          << "a wrist sphere at " << s.center_W.transpose();
    }
  }
  {
    // The same policy with the arm check off grasps into the wall's shadow.
    auto p = make();
    ASSERT_TRUE(p);
    ASSERT_TRUE(p->configure(with_robot, params() + "arm_check: false\n"));
    EXPECT_TRUE(p->decide(req));
  }
}

INSTANTIATE_TEST_SUITE_P(Plugins, GraspPluginTest,
                         ::testing::Values(std::string("grasp_rf_dqn"),
                                           std::string("grasp_color_dqn")));

}  // namespace
}  // namespace rfgrasp::plugin
