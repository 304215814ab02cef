#include "core/rf/localizer.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "core/rf/epc.hpp"
#include "sim/rf/rf_channel.hpp"

namespace rfgrasp::rf {
namespace {

using geometry::Pose;
using geometry::Vec3;

hw::Epc epcOf(std::uint64_t serial) {
  return *encodeSgtin96(*sgtinFromGtin("00614141123452", 7, serial));
}

Pose at(const Vec3& p, double yaw = 0.3) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

// A simulated cell: channel, calibrated localizer, reference tag at a known pose.
class LocalizerTest : public ::testing::Test {
 protected:
  void build(sim::RfChannelConfig cfg, LocalizerConfig lcfg = {}) {
    auto ch = sim::RfChannel::create(cfg);
    ASSERT_TRUE(ch.has_value()) << ch.error().message;
    channel_.emplace(std::move(*ch));
    auto loc = Localizer::create(channel_->antennas(), lcfg);
    ASSERT_TRUE(loc.has_value()) << loc.error().message;
    localizer_.emplace(std::move(*loc));
    channel_->setTags({{ref_epc_, at(p_ref_, 0.8), std::nullopt}});
    auto reads = channel_->readCycle(5.0);
    ASSERT_TRUE(reads.has_value());
    auto cal = calibrateAntennas(*reads, ref_epc_, p_ref_, channel_->antennas());
    ASSERT_TRUE(cal.has_value()) << cal.error().message;
    ASSERT_TRUE(localizer_->setCalibration(*cal).has_value());
  }

  static sim::RfChannelConfig quiet() {
    auto c = sim::RfChannelConfig::defaults();
    c.phase_noise_rad = 0.0;
    c.rssi_noise_db = 0.0;
    c.noise_floor_dbm = -400.0;
    c.reflectors.clear();
    return c;
  }

  std::vector<hw::TagRead> readTag(const Vec3& p, double window_s, double yaw = 0.3) {
    channel_->setTags({{ref_epc_, at(p_ref_, 0.8), std::nullopt}, {epc_, at(p, yaw), std::nullopt}});
    auto reads = channel_->readCycle(window_s);
    EXPECT_TRUE(reads.has_value());
    std::vector<hw::TagRead> mine;
    for (const auto& r : *reads) {
      if (r.epc == epc_) mine.push_back(r);
    }
    return mine;
  }

  const hw::Epc ref_epc_ = epcOf(1);
  const hw::Epc epc_ = epcOf(2);
  const Vec3 p_ref_{0.30, -0.55, 0.0};
  std::optional<sim::RfChannel> channel_;
  std::optional<Localizer> localizer_;
};

TEST_F(LocalizerTest, ExactRecoveryWithoutNoiseOrMultipath) {
  build(quiet());
  for (const Vec3& p : {Vec3(0.6, 0.1, 0.05), Vec3(0.9, -0.4, 0.0), Vec3(0.35, 0.5, 0.3)}) {
    const auto reads = readTag(p, 2.0);
    auto e = localizer_->localize(reads);
    ASSERT_TRUE(e.has_value()) << e.error().message;
    EXPECT_LT((e->p_W - p).norm(), 1e-4) << e->p_W.transpose() << " vs " << p.transpose();
    EXPECT_EQ(e->antenna_count, 4);
    EXPECT_EQ(e->read_count, static_cast<int>(reads.size()));
  }
}

}  // namespace
}  // namespace rfgrasp::rf
