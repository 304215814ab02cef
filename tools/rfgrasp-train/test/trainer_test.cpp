// rfgrasp-train on a tiny scene: a few iterations in the simulated cell, then the loss over the
// collected experiences falls under replay training; checkpoints resume; the reward is the
// paper's.
#include "tools/rfgrasp-train/trainer.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "sim/scene/nominal_camera.hpp"

namespace rfgrasp::train {
namespace {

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
