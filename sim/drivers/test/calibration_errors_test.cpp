#include "sim/drivers/calibration_errors.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/hw/trajectory.hpp"
#include "sim/drivers/sim_cell.hpp"
#include "sim/drivers/testing/one_box_scene.hpp"

namespace rfgrasp::sim {
namespace {

using geometry::degToRad;

robot::RobotModel loadRobot() {
  auto m = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                       "/configs/robots/ur5e_cell.urdf");
  EXPECT_TRUE(m) << m.error().message;
  return std::move(*m);
}

config::CellConfig cellConfig(const std::string& yaml) {
  auto cfg = config::parseCellConfig(yaml, "test.yaml", ".");
  EXPECT_TRUE(cfg) << cfg.error().message;
  return *cfg;
}

TEST(CalibrationErrorsTest, DrawsAreDeterministicPerSeedAndSizedAsDocumented) {
  const auto a = drawCalibrationErrors(11, {1, 2});
  const auto b = drawCalibrationErrors(11, {1, 2});
  EXPECT_TRUE(a.T_Cc_Ct.isApprox(b.T_Cc_Ct, 0.0));
  EXPECT_EQ(a.encoder_offset_rad, b.encoder_offset_rad);
  ASSERT_EQ(a.antennas.size(), 2u);
  EXPECT_EQ(a.antennas[1].port, 2);
  EXPECT_NE(drawCalibrationErrors(12, {1, 2}).encoder_offset_rad, a.encoder_offset_rad);
  // RMS over seeds 1..400: each the documented size, to sampling error (~2-4%).
  const CalibrationErrorSigmas s;
  double he_t = 0, he_r = 0, enc = 0, ant_t = 0, ant_r = 0;
  constexpr int kSeeds = 400;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto e = drawCalibrationErrors(static_cast<std::uint64_t>(seed), {1});
    he_t += std::pow(translationError_m(e.T_Cc_Ct), 2);
    he_r += std::pow(rotationError_rad(e.T_Cc_Ct), 2);
    enc += e.encoder_offset_rad.squaredNorm() / kArmDof;
    ant_t += std::pow(translationError_m(e.antennas[0].T_Ac_At), 2);
    ant_r += std::pow(rotationError_rad(e.antennas[0].T_Ac_At), 2);
  }
  EXPECT_NEAR(std::sqrt(he_t / kSeeds), s.hand_eye_m, 0.1 * s.hand_eye_m);
  EXPECT_NEAR(std::sqrt(he_r / kSeeds), s.hand_eye_rad, 0.1 * s.hand_eye_rad);
  EXPECT_NEAR(std::sqrt(enc / kSeeds), s.encoder_rad, 0.1 * s.encoder_rad);
  EXPECT_NEAR(std::sqrt(ant_t / kSeeds), s.antenna_m, 0.1 * s.antenna_m);
  EXPECT_NEAR(std::sqrt(ant_r / kSeeds), s.antenna_rad, 0.1 * s.antenna_rad);
  const std::string line = describe(a);
  EXPECT_NE(line.find("hand-eye ("), std::string::npos) << line;
  EXPECT_NE(line.find("encoder offsets ("), std::string::npos) << line;
  EXPECT_NE(line.find("antenna 2 ("), std::string::npos) << line;
}

TEST(CalibrationErrorsTest, EncoderOffsetsPutTheTcpAFewMillimetresOffAtHome) {
  // The documented choice: 0.0025 rad per joint gives about 3 mm RMS at the cell's home pose.
  const robot::RobotModel robot = loadRobot();
  const JointVector home = testing::oneBoxScene("home").initial_q;
  const Vec3 p = robot.tcpPose(home).translation();
  double sum = 0.0;
  constexpr int kSeeds = 300;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto e = drawCalibrationErrors(static_cast<std::uint64_t>(seed), {});
    sum += (robot.tcpPose(home - e.encoder_offset_rad).translation() - p).squaredNorm();
  }
  const double rms = std::sqrt(sum / kSeeds);
  EXPECT_GT(rms, 0.002);
  EXPECT_LT(rms, 0.004);
}

TEST(CalibrationErrorsTest, TheConfigsSensorsSwitchThemOnFromTheSeed) {
  const SimCellOptions ideal = simCellOptions(cellConfig(""));
  EXPECT_FALSE(ideal.calibration_errors);
  EXPECT_FALSE(ideal.render.stereo_noise.enabled);
  EXPECT_FALSE(ideal.render.depth_holes.enabled);
  const SimCellOptions rf_only =
      simCellOptions(cellConfig("sim: {world: independent, "
                                "sensors: ideal}"));
  EXPECT_FALSE(rf_only.calibration_errors);
  EXPECT_TRUE(rf_only.independent_rf_world);
  const config::CellConfig cfg = cellConfig("sim: {world: independent, seed: 42}");
  const SimCellOptions o = simCellOptions(cfg);
  ASSERT_TRUE(o.calibration_errors);
  EXPECT_TRUE(o.render.stereo_noise.enabled);
  EXPECT_TRUE(o.render.depth_holes.enabled);
  std::vector<int> ports;
  for (const auto& a : cfg.rf.antennas) ports.push_back(a.port);
  ASSERT_GE(ports.size(), 3u);  // the config's default antennas
  const auto want = drawCalibrationErrors(42, ports);
  EXPECT_EQ(o.calibration_errors->encoder_offset_rad, want.encoder_offset_rad);
  EXPECT_TRUE(o.calibration_errors->T_Cc_Ct.isApprox(want.T_Cc_Ct, 0.0));
  ASSERT_EQ(o.calibration_errors->antennas.size(), ports.size());
  // The channel's options still hold the configured poses; the cell moves them when it builds.
  ASSERT_EQ(o.independent_rf.antennas.size(), ports.size());
  EXPECT_TRUE(o.independent_rf.antennas[0].T_W_A.isApprox(cfg.rf.antennas[0].T_W_A, 0.0));
}

class SimCellErrorsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    robot_.emplace(loadRobot());
    scene_ = testing::oneBoxScene("calibration-errors-test");
  }
  std::unique_ptr<SimCell> makeCell(const SimCellOptions& o) {
    auto cell = SimCell::create(scene_, *robot_, o);
    EXPECT_TRUE(cell) << cell.error().message;
    return std::move(*cell);
  }
  static SimCellOptions exactCamera() {
    SimCellOptions o;
    o.render.depth_noise = false;
    o.render.lighting_variation = false;
    o.render.color_noise_levels = 0.0;
    return o;
  }
  std::optional<robot::RobotModel> robot_;
  Scene scene_;
};

TEST_F(SimCellErrorsTest, TheArmReportsTheCommandedJointsAndStandsWhereTheOffsetPutsThem) {
  SimCellOptions o;
  CalibrationErrors e = drawCalibrationErrors(5, {});
  e.T_Cc_Ct = Pose::Identity();
  o.calibration_errors = e;
  auto cell = makeCell(o);
  ASSERT_TRUE(cell);
  ASSERT_TRUE(cell->calibrationErrors());
  const JointVector off = e.encoder_offset_rad;
  hw::Arm& arm = cell->arm();
  // At start the joints stand at the scene's q and the encoders read q + offset.
  const JointVector q0 = arm.jointState()->q;
  EXPECT_TRUE(q0.isApprox(scene_.initial_q + off, 1e-12));
  auto fingerPose = [&] {
    for (const auto& b : cell->groundTruth().bodies) {
      if (b.kind == BodyKind::kFinger) return b.T_W_B;
    }
    ADD_FAILURE() << "no finger";
    return Pose::Identity();
  };
  const Pose finger0 = fingerPose();
  JointVector q1 = q0;
  q1[0] += 0.2;
  q1[3] -= 0.15;
  auto r = arm.execute(hw::timeParameterize(q0, q1, robot_->limits()), nullptr);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->status, hw::ExecutionResult::Status::kCompleted) << r->fault.message;
  EXPECT_TRUE(r->final_state.q.isApprox(q1, 1e-9));
  EXPECT_TRUE(arm.jointState()->q.isApprox(q1, 1e-9));
  // The finger moved rigidly with the tcp that q1 - offset puts in the world...
  const Pose T_E0 = robot_->tcpPose(scene_.initial_q);
  const Pose want = robot_->tcpPose(q1 - off) * T_E0.inverse() * finger0;
  EXPECT_LT((fingerPose().translation() - want.translation()).norm(), 1e-6);
  // ... not with the one the configured model at the reported q1 predicts.
  const Pose believed = robot_->tcpPose(q1) * T_E0.inverse() * finger0;
  EXPECT_GT((fingerPose().translation() - believed.translation()).norm(), 5e-4);
  // The controller's servo: the same offset both ways.
  JointVector q2 = q1;
  q2[1] += 0.05;
  hw::JointState s;
  for (int i = 0; i < 1500; ++i) s = *cell->servoArm(q2, 0.002);
  EXPECT_TRUE(s.q.isApprox(q2, 1e-6));
  EXPECT_TRUE(arm.jointState()->q.isApprox(q2, 1e-6));
}

TEST_F(SimCellErrorsTest, TheCameraSeesFromItsTrueMountAndReportsTheConfiguredOne) {
  SimCellOptions o = exactCamera();
  CalibrationErrors e;
  e.T_Cc_Ct = drawCalibrationErrors(3, {}).T_Cc_Ct;
  o.calibration_errors = e;
  auto off_cell = makeCell(o);
  auto exact_cell = makeCell(exactCamera());
  ASSERT_TRUE(off_cell && exact_cell);
  const JointVector q = off_cell->arm().jointState()->q;
  ASSERT_TRUE(q.isApprox(scene_.initial_q, 0.0));
  auto frame = off_cell->camera().capture();
  auto exact = exact_cell->camera().capture();
  ASSERT_TRUE(frame && exact);
  const Pose T_W_Cc = robot_->cameraPose(q);
  const Pose T_W_Ct = T_W_Cc * e.T_Cc_Ct;
  EXPECT_TRUE(frame->T_W_C.isApprox(T_W_Cc, 1e-12));
  // The frame is exactly a render from the true mount.
  auto renderer = Renderer::create();
  ASSERT_TRUE(renderer);
  auto world = World::create(scene_, *robot_, o.world);
  ASSERT_TRUE(world) << world.error().message;
  renderer->setScene(worldPrimitives(**world));
  std::mt19937_64 rng(o.seed);
  const auto truth = renderer->render(T_W_Ct, o.intrinsics, o.render, rng);
  EXPECT_EQ(frame->depth_m, truth.depth_m);
  // The box's top centre appears where the true camera projects it: the green top face's
  // centroid moved from the exactly calibrated cell's image by what the offset predicts.
  const hw::CameraIntrinsics& K = o.intrinsics;
  auto project = [&](const Pose& T_W_C) {
    const Vec3 p_C = T_W_C.inverse() * Vec3(0.7, 0.1, 0.05);
    return Eigen::Vector2d(K.fx_px * p_C.x() / p_C.z() + K.cx_px,
                           K.fy_px * p_C.y() / p_C.z() + K.cy_px);
  };
  auto topCentroid = [&](const hw::RgbdFrame& f) {
    float top = 1e9f;
    for (std::size_t px = 0; px < f.depth_m.size(); ++px) {
      const std::uint8_t* c = &f.rgb[3 * px];
      if (c[1] > c[0] + 60 && f.depth_m[px] > 0.0f) top = std::min(top, f.depth_m[px]);
    }
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
    for (int v = 0; v < K.height_px; ++v) {
      for (int u = 0; u < K.width_px; ++u) {
        const std::size_t px = static_cast<std::size_t>(v * K.width_px + u);
        const std::uint8_t* c = &f.rgb[3 * px];
        if (c[1] > c[0] + 60 && f.depth_m[px] > 0.0f && f.depth_m[px] < top + 0.002f) {
          sum += Eigen::Vector2d(u, v);
          ++n;
        }
      }
    }
    EXPECT_GT(n, 1000);
    return Eigen::Vector2d(sum / std::max(n, 1));
  };
  const Eigen::Vector2d moved = topCentroid(*frame) - topCentroid(*exact);
  const Eigen::Vector2d predicted = project(T_W_Ct) - project(T_W_Cc);
  EXPECT_GT(predicted.norm(), 1.0);  // the drawn offset moves it visibly
  EXPECT_LT((moved - predicted).norm(), 0.3)
      << moved.transpose() << " vs " << predicted.transpose();
}

TEST_F(SimCellErrorsTest, TheChannelHasTheTrueAntennasAndTheReaderTheConfiguredOnes) {
  SimCellOptions with_errors;
  CalibrationErrors e;
  for (const auto& a : with_errors.rf.antennas) {
    e.antennas.push_back(
        {a.port, geometry::poseFromXyzRpy({0.01, -0.006, 0.004}, {0.02, 0.01, -0.03})});
  }
  ASSERT_FALSE(e.antennas.empty());
  with_errors.calibration_errors = e;
  // The same cell built directly with the antennas at their true poses.
  SimCellOptions moved;
  for (auto& a : moved.rf.antennas) a.T_W_A = a.T_W_A * e.antennas.front().T_Ac_At;
  auto cell = makeCell(with_errors);
  auto truth = makeCell(moved);
  ASSERT_TRUE(cell && truth);
  const auto reported = cell->rfReader().antennas();
  ASSERT_EQ(reported.size(), with_errors.rf.antennas.size());
  for (std::size_t i = 0; i < reported.size(); ++i) {
    EXPECT_TRUE(reported[i].T_W_A.isApprox(with_errors.rf.antennas[i].T_W_A, 0.0));
    EXPECT_FALSE(truth->rfReader().antennas()[i].T_W_A.isApprox(reported[i].T_W_A, 1e-6));
  }
  auto reads = cell->rfReader().readCycle(0.5);
  auto true_reads = truth->rfReader().readCycle(0.5);
  ASSERT_TRUE(reads && true_reads);
  ASSERT_FALSE(reads->empty());
  ASSERT_EQ(reads->size(), true_reads->size());
  for (std::size_t i = 0; i < reads->size(); ++i) {
    EXPECT_EQ((*reads)[i].phase_rad, (*true_reads)[i].phase_rad);
    EXPECT_EQ((*reads)[i].rssi_dbm, (*true_reads)[i].rssi_dbm);
  }
}

}  // namespace
}  // namespace rfgrasp::sim
