// rfgrasp-train on a tiny scene: a few iterations in the simulated cell, then the loss over the
// collected experiences falls under replay training; checkpoints resume; the reward is the
// paper's.
#include "tools/rfgrasp-train/trainer.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "sim/scene/nominal_camera.hpp"

namespace rfgrasp::train {
namespace {

using geometry::topDownPose;
using geometry::Vec3;

sim::Scene tinyScene() {
  sim::Scene s;
  s.name = "tiny";
  s.initial_q = sim::defaultInitialQ();
  sim::Object block;
  block.name = "target";
  block.shape = sim::Box{Vec3(0.05, 0.05, 0.05)};
  block.T_W_O = geometry::poseFromXyzRpy(Vec3(0.6, 0.0, 0.025), Vec3::Zero());
  block.color = sim::Rgb{0.12, 0.62, 0.2};
  block.tag = sim::RfidTag{"3034257BF7194E4000000001", Vec3::Zero()};
  s.objects.push_back(block);
  sim::Object other = block;
  other.name = "other";
  other.tag.reset();
  other.color = sim::Rgb{0.7, 0.2, 0.2};
  other.T_W_O = geometry::poseFromXyzRpy(Vec3(0.6, 0.09, 0.025), Vec3::Zero());
  s.objects.push_back(other);
  s.targets = {"target"};
  return s;
}

std::shared_ptr<const robot::RobotModel> cellRobot() {
  auto m = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                       "/configs/robots/ur5e_cell.urdf");
  EXPECT_TRUE(m) << (m ? "" : m.error().message);
  return m ? std::make_shared<const robot::RobotModel>(std::move(*m)) : nullptr;
}

TrainerConfig tinyConfig(const std::string& dir) {
  TrainerConfig c;
  c.seed = 3;
  c.iterations = 4;
  c.max_attempts = 2;
  c.policy.crop_px = 64;
  c.policy.mask_side_m = 0.08;
  c.sgd.learning_rate = 1e-3;
  c.epsilon_start = 1.0;  // explore: random pixels on objects, so grasps succeed now and then
  c.epsilon_end = 1.0;
  c.checkpoint_dir = dir;
  c.checkpoint_every = 0;
  c.cell.render_noise = false;
  c.scene_factory = [](std::uint64_t) -> Expected<sim::Scene> { return tinyScene(); };
  return c;
}

// The trainer executes a decision exactly as the engine does: tcp Rz(yaw) * Rx(pi), fingers
// closing along the tcp's y axis; and the policy's rotation i closes them along rotationAngle(i)
// from world +x. A bar 3 cm wide along x and 12 cm long along y (longer than the 85 mm stroke)
// is only grasped with the fingers closing along x.
TEST(SimGraspCellTest, DecisionYawFollowsTheEngineConvention) {
  const geometry::Pose T = topDownPose(Vec3(0.6, 0.0, 0.02), 0.3);
  const geometry::Mat3 expect =
      (Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(M_PI, Vec3::UnitX()))
          .toRotationMatrix();
  EXPECT_TRUE(T.linear().isApprox(expect, 1e-12));
  const geometry::Mat3 R0 = topDownPose(Vec3::Zero(), 0.0).linear();
  EXPECT_NEAR(R0.col(2).z(), -1.0, 1e-12);           // tcp z down
  EXPECT_NEAR(std::abs(R0.col(1).y()), 1.0, 1e-12);  // yaw 0: fingers close along world y
  for (int i : {0, 5, 8}) {
    const geometry::Mat3 Ri = topDownPose(Vec3::Zero(), dqn::graspYaw(i)).linear();
    const Vec3 closing(std::cos(dqn::rotationAngle(i)), std::sin(dqn::rotationAngle(i)), 0.0);
    EXPECT_NEAR(std::abs(Ri.col(1).dot(closing)), 1.0, 1e-12) << "rotation " << i;
  }

  auto robot = cellRobot();
  ASSERT_TRUE(robot);
  const auto bar_scene = [] {
    sim::Scene s = tinyScene();
    s.objects.resize(1);
    s.objects[0].shape = sim::Box{Vec3(0.03, 0.12, 0.05)};
    return s;
  };
  const auto held = [&](double yaw) -> std::optional<std::string> {
    GraspCellOptions o;
    o.render_noise = false;
    auto cell = SimGraspCell::create(bar_scene(), robot, o, 1);
    EXPECT_TRUE(cell) << (cell ? "" : cell.error().message);
    if (!cell) return std::nullopt;
    plugin::GraspDecision d;
    d.p_W = Vec3(0.6, 0.0, 0.02);
    d.yaw_rad = yaw;
    auto out = (*cell)->execute(d);
    EXPECT_TRUE(out) << (out ? "" : out.error().message);
    return out ? out->held : std::nullopt;
  };
  EXPECT_EQ(held(M_PI / 2).value_or("nothing"), "target");          // tcp y along world x
  EXPECT_EQ(held(dqn::graspYaw(0)).value_or("nothing"), "target");  // rotation 0: along x
  EXPECT_FALSE(held(0.0).has_value());                              // along y: too long
  EXPECT_FALSE(held(dqn::graspYaw(8)).has_value());
}

// A movable open box lifted by its rim takes what lies in it along, as the engine carries it
// away whole: the target inside is gone from the episode, not left on the table for the next
// grasp.
TEST(SimGraspCellTest, ABoxLiftedByItsRimTakesWhatIsInIt) {
  auto robot = cellRobot();
  ASSERT_TRUE(robot);
  sim::Scene s = tinyScene();
  s.objects.resize(1);  // the target, a 5 cm cube at (0.6, 0)
  sim::Occluder box;
  box.name = "box";
  box.kind = sim::OccluderKind::kOpenBox;
  box.T_W_O = geometry::poseFromXyzRpy(Vec3(0.62, 0.0, 0.0), Vec3::Zero());
  box.size_m = Vec3(0.2, 0.2, 0.15);
  box.mass_kg = 0.3;
  box.fixed = false;
  s.occluders.push_back(box);
  GraspCellOptions o;
  o.render_noise = false;
  auto cell = SimGraspCell::create(s, robot, o, 1);
  ASSERT_TRUE(cell) << cell.error().message;
  // The fingers straddle the +x wall (x = 0.72) 2 cm below its rim, closing across it.
  plugin::GraspDecision d;
  d.p_W = Vec3(0.717, 0.0, 0.13);
  d.yaw_rad = M_PI / 2;
  auto out = (*cell)->execute(d);
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_EQ(out->held.value_or("nothing"), "box");
  EXPECT_FALSE(out->target);
  EXPECT_TRUE((*cell)->targetRemoved());
  EXPECT_TRUE((*cell)->ended());
}

TEST(GraspRewardTest, PaperReward) {
  const Vec3 p(0.6, 0.0, 0.02);
  EXPECT_EQ(graspReward(true, true, p, p + Vec3(0.1, 0, 0)), 1.0);
  EXPECT_EQ(graspReward(false, false, p, p), 0.0);
  EXPECT_NEAR(graspReward(true, false, p, p + Vec3(0.07, 0, 0)), 0.1, 1e-12);
  EXPECT_EQ(graspReward(true, false, p, p + Vec3(0.005, 0, 0)), 1.0);  // within rho
}

TEST(ReplayThresholdTest, PaperSchedule) {
  EXPECT_NEAR(replayThreshold(0), 0.05, 1e-12);
  EXPECT_NEAR(replayThreshold(10), 0.55, 1e-12);
  EXPECT_NEAR(replayThreshold(1000), 4.05, 1e-12);
}

TEST(TrainerTest, LossFallsAndCheckpointsResume) {
  auto robot = cellRobot();
  ASSERT_TRUE(robot);
  const std::string dir =
      (std::filesystem::temp_directory_path() / "rfgrasp_trainer_test").string();
  std::filesystem::remove_all(dir);
  auto t = Trainer::create(tinyConfig(dir), robot);
  ASSERT_TRUE(t) << t.error().message;
  std::vector<CurveRow> rows;
  auto run = (*t)->run([&](const CurveRow& r) { rows.push_back(r); });
  ASSERT_TRUE(run) << run.error().message;
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows.back().iteration, 4);
  for (const auto& r : rows) {
    EXPECT_GE(r.reward, 0.0);
    EXPECT_LE(r.reward, 1.0);
    EXPECT_TRUE(std::isfinite(r.loss));
  }
  auto before = (*t)->replayLoss();
  ASSERT_TRUE(before) << before.error().message;
  ASSERT_TRUE((*t)->replayOnly(40));
  auto after = (*t)->replayLoss();
  ASSERT_TRUE(after);
  EXPECT_LT(*after, *before) << "loss " << *before << " -> " << *after;

  // run() wrote a checkpoint at iteration 4; a new trainer continues from it.
  auto t2 = Trainer::create(tinyConfig(dir), robot);
  ASSERT_TRUE(t2);
  auto resumed = (*t2)->resume();
  ASSERT_TRUE(resumed) << resumed.error().message;
  EXPECT_TRUE(*resumed);
  EXPECT_EQ((*t2)->iteration(), 4);
  EXPECT_EQ((*t2)->curve().size(), 4u);
  auto loss2 = (*t2)->replayLoss();
  ASSERT_TRUE(loss2);
  EXPECT_NEAR(*loss2, *before, 1e-6);  // the checkpoint holds the network of iteration 4

  const std::string csv = dir + "/curve.csv", png = dir + "/curve.png";
  ASSERT_TRUE(writeCurveCsv(rows, csv));
  ASSERT_TRUE(writeCurvePng(rows, png));
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rfgrasp::train
