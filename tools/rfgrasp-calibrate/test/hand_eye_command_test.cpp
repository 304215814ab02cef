#include "tools/rfgrasp-calibrate/hand_eye_command.hpp"

#include <gtest/gtest.h>

#include "core/engine/engine_config.hpp"
#include "sim/drivers/sim_cell.hpp"

namespace rfgrasp::tools {
namespace {

sim::Scene emptyTable(const config::CellConfig& cfg) {
  auto robot = engine::loadRobot(cfg);
  EXPECT_TRUE(robot);
  auto scene = calibrationTable(cfg, **robot);
  EXPECT_TRUE(scene) << scene.error().message;
  return *scene;
}

// The simulated cell's camera sits where the URDF's mount plus an offset puts it; the tool
// plans its views with the URDF's mount alone and must find the offset.
TEST(HandEyeCommandTest, TheSimulatedCellsMountIsFoundFromTheBoardItShows) {
  auto cfg =
      config::loadCellConfig(std::string(RFGRASP_SOURCE_DIR) + "/configs/cells/sim-default.yaml");
  ASSERT_TRUE(cfg) << cfg.error().message;
  cfg->camera.T_F_C.reset();
  auto nominal = engine::loadRobot(*cfg);
  ASSERT_TRUE(nominal) << nominal.error().message;
  const geometry::Pose offset =
      geometry::poseFromXyzRpy({0.004, -0.003, 0.005}, {0.02, -0.015, 0.025});
  config::CellConfig truth_cfg = *cfg;
  truth_cfg.camera.T_F_C = (*nominal)->flangeToCamera() * offset;
  auto truth = engine::loadRobot(truth_cfg);
  ASSERT_TRUE(truth) << truth.error().message;

  HandEyeOptions o;
  auto board = handEyeBoard(*cfg, o);
  ASSERT_TRUE(board) << board.error().message;
  sim::SimCellOptions so = sim::simCellOptions(truth_cfg);
  so.decals = *board;
  auto sim = sim::SimCell::create(emptyTable(*cfg), **truth, so);
  ASSERT_TRUE(sim) << sim.error().message;
  auto run =
      collectAndSolveHandEye(**nominal, (*sim)->arm(), (*sim)->camera(), boardPose(*cfg, o), o);
  ASSERT_TRUE(run) << run.error().message;
  for (const auto& s : run->skipped) ADD_FAILURE() << s;
  EXPECT_GE(run->views_seen, 10);
  const geometry::Pose err = run->result.T_F_C.inverse() * *truth_cfg.camera.T_F_C;
  EXPECT_LT(err.translation().norm(), 0.002);
  EXPECT_LT(Eigen::AngleAxisd(err.rotation()).angle(), geometry::degToRad(0.3));
  EXPECT_LT(run->result.residual_m, 0.002);
  // Brought back where it started.
  auto js = (*sim)->arm().jointState();
  ASSERT_TRUE(js);
  EXPECT_LT((js->q - cfg->robot.home_q_rad).norm(), 1e-3);
}

TEST(HandEyeCommandTest, ABoardOutOfReachIsAnErrorNamingIt) {
  auto cfg =
      config::loadCellConfig(std::string(RFGRASP_SOURCE_DIR) + "/configs/cells/sim-default.yaml");
  ASSERT_TRUE(cfg);
  auto robot = engine::loadRobot(*cfg);
  ASSERT_TRUE(robot);
  HandEyeOptions o;
  o.board_center_W = {3.0, 0.0};
  auto sim = sim::SimCell::create(emptyTable(*cfg), **robot, sim::simCellOptions(*cfg));
  ASSERT_TRUE(sim) << sim.error().message;
  auto run =
      collectAndSolveHandEye(**robot, (*sim)->arm(), (*sim)->camera(), boardPose(*cfg, o), o);
  ASSERT_FALSE(run);
  EXPECT_NE(run.error().message.find("reach"), std::string::npos) << run.error().message;
}

}  // namespace
}  // namespace rfgrasp::tools
