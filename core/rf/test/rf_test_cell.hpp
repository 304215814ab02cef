#pragma once
// A simulated cell for the RF perception tests: the default channel (or a variant), reference
// tags for calibration, and helpers to read one tag. Tests may use the simulator; the library
// under test never does.

#include <gtest/gtest.h>

#include <optional>

#include "core/rf/epc.hpp"
#include "core/rf/localizer.hpp"
#include "sim/rf/rf_channel.hpp"

namespace rfgrasp::rf::testing {

inline hw::Epc epcOf(std::uint64_t serial) {
  return *encodeSgtin96(*sgtinFromGtin("00614141123452", 7, serial));
}

inline geometry::Pose poseAt(const geometry::Vec3& p, double yaw = 0.3) {
  geometry::Pose T = geometry::Pose::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, geometry::Vec3::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

/// The default channel without noise and without the table reflection.
inline sim::RfChannelConfig quietChannel() {
  auto c = sim::RfChannelConfig::defaults();
  c.phase_noise_rad = 0.0;
  c.rssi_noise_db = 0.0;
  c.noise_floor_dbm = -400.0;
  c.reflectors.clear();
  return c;
}

class SimCell {
 public:
  /// Builds the channel and a localizer calibrated with three reference tags (one on the table,
  /// two raised), read for 6 s and then removed.
  explicit SimCell(const sim::RfChannelConfig& cfg, LocalizerConfig lcfg = {}) {
    auto ch = sim::RfChannel::create(cfg);
    EXPECT_TRUE(ch.has_value());
    channel.emplace(std::move(*ch));
    auto loc = Localizer::create(channel->antennas(), lcfg);
    EXPECT_TRUE(loc.has_value());
    localizer.emplace(std::move(*loc));
    std::vector<sim::SimTag> tags;
    for (const auto& r : references) tags.push_back({r.epc, poseAt(r.p_W, 0.8), std::nullopt});
    channel->setTags(tags);
    auto reads = channel->readCycle(6.0);
    EXPECT_TRUE(reads.has_value());
    auto cal = calibrateAntennas(*reads, references, channel->antennas(), lcfg);
    EXPECT_TRUE(cal.has_value()) << cal.error().message;
    calibration = *cal;
    EXPECT_TRUE(localizer->setCalibration(*cal).has_value());
    channel->setTags({});
  }

  /// Reads the scene for `window_s` and returns the reads of `epc`.
  std::vector<hw::TagRead> readsOf(const hw::Epc& epc, double window_s) {
    auto reads = channel->readCycle(window_s);
    EXPECT_TRUE(reads.has_value());
    std::vector<hw::TagRead> mine;
    for (const auto& r : *reads) {
      if (r.epc == epc) mine.push_back(r);
    }
    return mine;
  }

  /// Places one tag alone in the scene and reads it.
  std::vector<hw::TagRead> readTag(const hw::Epc& epc, const geometry::Vec3& p, double window_s,
                                   double yaw = 0.3) {
    channel->setTags({{epc, poseAt(p, yaw), std::nullopt}});
    return readsOf(epc, window_s);
  }

  const std::vector<ReferenceTag> references{{epcOf(900001), {0.30, -0.55, 0.0}},
                                             {epcOf(900002), {0.95, 0.45, 0.12}},
                                             {epcOf(900003), {0.55, 0.15, 0.22}}};
  std::optional<sim::RfChannel> channel;
  std::optional<Localizer> localizer;
  AntennaCalibration calibration;
};

}  // namespace rfgrasp::rf::testing
