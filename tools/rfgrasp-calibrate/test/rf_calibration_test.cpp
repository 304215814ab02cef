#include "tools/rfgrasp-calibrate/rf_calibration.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/engine/engine_config.hpp"
#include "daemon/cell.hpp"
#include "sim/drivers/sim_cell.hpp"

namespace rfgrasp::tools {
namespace {

namespace fs = std::filesystem;

double wrapPi(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

class RfCalibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto cfg =
        config::loadCellConfig(std::string(RFGRASP_SOURCE_DIR) + "/configs/cells/sim-default.yaml");
    ASSERT_TRUE(cfg) << cfg.error().message;
    cfg_ = *cfg;
    auto robot = engine::loadRobot(cfg_);
    ASSERT_TRUE(robot) << robot.error().message;
    auto cell = daemon::openDevices(cfg_, *robot);
    ASSERT_TRUE(cell) << cell.error().message;
    cell_ = std::move(*cell);
    out_ = fs::temp_directory_path() / fmt::format("rfgrasp-rf-cal-{}.yaml", ::getpid());
    fs::remove(out_);
  }
  void TearDown() override { fs::remove(out_); }
  config::CellConfig cfg_;
  std::unique_ptr<daemon::Cell> cell_;
  fs::path out_;
};

TEST_F(RfCalibrationTest, TheOffsetsAreTheSimulatedCablesAndTheDaemonStartsFromThem) {
  RfCalibrationOptions o;
  o.out_path = out_.string();
  auto r = calibrateRf(cfg_, cell_->reader(), o);
  ASSERT_TRUE(r) << r.error().message;
  // The simulated antennas' cable phases, up to one constant common to all (each tag's own
  // offset absorbs it), to 0.2 rad: the reads carry phase noise and multipath off the table.
  const auto truth = sim::simCellOptions(cfg_).rf.antennas;
  ASSERT_EQ(r->calibration.phase_offset_rad.size(), truth.size());
  const double common =
      r->calibration.phase_offset_rad.at(truth[0].port) - truth[0].phase_offset_rad;
  for (const auto& a : truth) {
    EXPECT_NEAR(wrapPi(r->calibration.phase_offset_rad.at(a.port) - a.phase_offset_rad - common),
                0.0, 0.2)
        << "antenna port " << a.port;
  }
  for (const auto& c : r->checks) EXPECT_LT(c.error_m, 0.01) << c.epc_hex;
  EXPECT_EQ(r->checks.size(), cfg_.rf.reference_tags.size());

  // Written; a config naming the file takes it, and its localizer needs no reference read.
  auto file = config::loadCalibrationFile(out_.string());
  ASSERT_TRUE(file) << file.error().message;
  ASSERT_TRUE(file->rf);
  EXPECT_EQ(file->rf->phase_offset_rad, r->calibration.phase_offset_rad);
  config::CellConfig with = cfg_;
  with.rf.reference_tags.clear();
  with.rf.calibration = file->rf;
  auto localizer = engine::localizerFor(with, cell_->reader());
  ASSERT_TRUE(localizer) << localizer.error().message;
  EXPECT_TRUE(localizer->calibrated());
  std::ostringstream text;
  printRfCalibration(*r, cfg_, text);
  EXPECT_NE(text.str().find("calibration: " + out_.string()), std::string::npos) << text.str();
}

TEST_F(RfCalibrationTest, WithoutReferenceTagsOrAFileItSaysWhatToFix) {
  RfCalibrationOptions o;
  auto no_file = calibrateRf(cfg_, cell_->reader(), o);
  ASSERT_FALSE(no_file);
  EXPECT_NE(no_file.error().message.find("--out FILE"), std::string::npos);
  config::CellConfig bare = cfg_;
  bare.rf.reference_tags.clear();
  o.out_path = out_.string();
  auto no_tags = calibrateRf(bare, cell_->reader(), o);
  ASSERT_FALSE(no_tags);
  EXPECT_NE(no_tags.error().message.find("rf.reference_tags lists no tag"), std::string::npos);
  EXPECT_FALSE(fs::exists(out_));
}

}  // namespace
}  // namespace rfgrasp::tools
