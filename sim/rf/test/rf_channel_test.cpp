#include "sim/rf/rf_channel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "core/rf/epc.hpp"

namespace rfgrasp::sim {
namespace {

using geometry::Pose;
using geometry::Vec3;

constexpr double kC = 299792458.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrapPi(double a) { return std::remainder(a, kTwoPi); }

hw::Epc epcOf(std::uint64_t serial) {
  auto s = rf::sgtinFromGtin("00614141123452", 7, serial);
  EXPECT_TRUE(s.has_value());
  return *rf::encodeSgtin96(*s);
}

Pose at(const Vec3& p) {
  Pose T = Pose::Identity();
  T.translation() = p;
  return T;
}

RfChannelConfig quietConfig() {
  RfChannelConfig c = RfChannelConfig::defaults();
  c.phase_noise_rad = 0.0;
  c.rssi_noise_db = 0.0;
  c.noise_floor_dbm = -400.0;  // no SNR-dependent phase noise
  return c;
}

class RfChannelTest : public ::testing::Test {
 protected:
  SimTag tag(std::uint64_t serial, const Vec3& p, double offset = 1.0) {
    return SimTag{epcOf(serial), at(p), offset};
  }
};

TEST_F(RfChannelTest, OnePathNoNoisePhaseIsRoundTripPathPlusOffsets) {
  RfChannelConfig c = quietConfig();
  c.reflectors.clear();
  auto ch = RfChannel::create(c);
  ASSERT_TRUE(ch.has_value()) << ch.error().message;
  const Vec3 p(0.6, 0.1, 0.05);
  ch->setTags({tag(1, p, 1.25)});
  auto reads = ch->readCycle(3.0);
  ASSERT_TRUE(reads.has_value());
  ASSERT_GT(reads->size(), 500u);
  std::set<int> ports;
  std::set<double> freqs;
  for (const auto& r : *reads) {
    const auto& ant = *std::find_if(c.antennas.begin(), c.antennas.end(),
                                    [&](const SimAntenna& a) { return a.port == r.antenna; });
    const double d = (p - ant.T_W_A.translation()).norm();
    const double expected =
        4.0 * std::numbers::pi * d * r.frequency_hz / kC + 1.25 + ant.phase_offset_rad;
    EXPECT_NEAR(wrapPi(r.phase_rad - expected), 0.0, 1e-9);
    EXPECT_GE(r.phase_rad, 0.0);
    EXPECT_LT(r.phase_rad, kTwoPi);
    ports.insert(r.antenna);
    freqs.insert(r.frequency_hz);
  }
  EXPECT_EQ(ports.size(), 4u);
  EXPECT_GE(freqs.size(), 10u);  // hops every 0.2 s
  for (double f : freqs) {
    const double k = (f - 902.75e6) / 500e3;
    EXPECT_NEAR(k, std::round(k), 1e-9);
    EXPECT_GE(k, 0.0);
    EXPECT_LE(k, 49.0);
  }
}

TEST_F(RfChannelTest, TableReflectionAddsPathOnlyWhereGeometric) {
  auto ch = RfChannel::create(quietConfig());
  ASSERT_TRUE(ch.has_value());
  const SimTag t = tag(1, {0.6, 0.1, 0.05});
  const double f = 915.25e6;
  // Antenna 2 is on a mast above the table: direct + reflected path; antenna 1 is below the
  // table top, where the top cannot reflect towards it.
  const Link above = ch->link(1, t, f);
  const Link below = ch->link(0, t, f);
  EXPECT_EQ(above.paths, 2);
  EXPECT_EQ(below.paths, 1);
  RfChannelConfig no_refl = quietConfig();
  no_refl.reflectors.clear();
  auto direct = RfChannel::create(no_refl);
  ASSERT_TRUE(direct.has_value());
  const Link only = direct->link(1, t, f);
  EXPECT_EQ(only.paths, 1);
  EXPECT_GT(std::abs(wrapPi(above.phase_rad - only.phase_rad)), 1e-4);
  EXPECT_NEAR(wrapPi(below.phase_rad - direct->link(0, t, f).phase_rad), 0.0, 1e-12);
}

TEST_F(RfChannelTest, MetalBoxDropsAllReadsCardboardOnlyAttenuates) {
  auto ch = RfChannel::create(quietConfig());
  ASSERT_TRUE(ch.has_value());
  const Vec3 p(0.6, -0.1, 0.03);
  ch->setTags({tag(1, p)});
  const Link open = ch->link(1, ch->tags()[0], 910e6);
  RfOccluder box{at({0.6, -0.1, 0.05}), {0.1, 0.1, 0.06}, Material::kCardboard};
  ch->setOccluders({box});
  const Link cardboard = ch->link(1, ch->tags()[0], 910e6);
  // One wall between tag and antenna: 0.5 dB each way, 1 dB round trip.
  EXPECT_NEAR(open.rssi_dbm - cardboard.rssi_dbm, 1.0, 1e-9);
  auto reads = ch->readCycle(1.0);
  ASSERT_TRUE(reads.has_value());
  EXPECT_GT(reads->size(), 100u);

  box.material = Material::kMetal;
  ch->setOccluders({box});
  reads = ch->readCycle(1.0);
  ASSERT_TRUE(reads.has_value());
  EXPECT_EQ(reads->size(), 0u);
}

TEST_F(RfChannelTest, MetalPlateShadowsOneAntennaOnly) {
  RfChannelConfig c = quietConfig();
  auto ch = RfChannel::create(c);
  ASSERT_TRUE(ch.has_value());
  const Vec3 p(0.6, 0.0, 0.05);
  ch->setTags({tag(1, p)});
  // A plate across the line from the tag to antenna 3, half way.
  const Vec3 a3 = c.antennas[2].T_W_A.translation();
  Pose plate = aimAt(0.5 * (p + a3), a3);
  ch->setOccluders({{plate, {0.15, 0.15, 0.005}, Material::kMetal}});
  auto reads = ch->readCycle(2.0);
  ASSERT_TRUE(reads.has_value());
  std::set<int> ports;
  for (const auto& r : *reads) ports.insert(r.antenna);
  EXPECT_EQ(ports.count(3), 0u);
  EXPECT_EQ(ports.size(), 3u);
}

TEST_F(RfChannelTest, DeterministicPerSeed) {
  RfChannelConfig c = RfChannelConfig::defaults();
  c.seed = 42;
  auto a = RfChannel::create(c);
  auto b = RfChannel::create(c);
  c.seed = 43;
  auto other = RfChannel::create(c);
  ASSERT_TRUE(a && b && other);
  for (auto* ch : {&*a, &*b, &*other})
    ch->setTags({tag(1, {0.5, 0.2, 0.0}), tag(2, {0.9, -0.3, 0.1})});
  auto ra = a->readCycle(1.5), rb = b->readCycle(1.5), ro = other->readCycle(1.5);
  ASSERT_TRUE(ra && rb && ro);
  ASSERT_EQ(ra->size(), rb->size());
  for (std::size_t i = 0; i < ra->size(); ++i) {
    EXPECT_EQ((*ra)[i].epc, (*rb)[i].epc);
    EXPECT_EQ((*ra)[i].antenna, (*rb)[i].antenna);
    EXPECT_EQ((*ra)[i].phase_rad, (*rb)[i].phase_rad);
    EXPECT_EQ((*ra)[i].rssi_dbm, (*rb)[i].rssi_dbm);
    EXPECT_EQ((*ra)[i].stamp_s, (*rb)[i].stamp_s);
  }
  bool differs = ra->size() != ro->size();
  for (std::size_t i = 0; !differs && i < ra->size(); ++i) {
    differs = (*ra)[i].phase_rad != (*ro)[i].phase_rad;
  }
  EXPECT_TRUE(differs);
}

TEST_F(RfChannelTest, ReadRateIsSharedAmongTags) {
  RfChannelConfig c = RfChannelConfig::defaults();
  c.read_rate_hz = 300.0;
  auto ch = RfChannel::create(c);
  ASSERT_TRUE(ch.has_value());
  ch->setTags({tag(1, {0.5, 0.2, 0.02})});
  auto one = ch->readCycle(4.0);
  ASSERT_TRUE(one.has_value());
  EXPECT_NEAR(static_cast<double>(one->size()), 1200.0, 150.0);
  ch->setTags({tag(1, {0.5, 0.2, 0.02}), tag(2, {0.8, -0.2, 0.02}), tag(3, {0.7, 0.4, 0.1})});
  auto three = ch->readCycle(4.0);
  ASSERT_TRUE(three.has_value());
  EXPECT_NEAR(static_cast<double>(three->size()), 1200.0, 150.0);
  const auto first = std::count_if(three->begin(), three->end(),
                                   [&](const hw::TagRead& r) { return r.epc == epcOf(1); });
  EXPECT_NEAR(static_cast<double>(first), 400.0, 90.0);
  EXPECT_NEAR(ch->now_s(), 8.0, 1e-9);
}

TEST_F(RfChannelTest, FarTagIsBelowSensitivity) {
  auto ch = RfChannel::create(RfChannelConfig::defaults());
  ASSERT_TRUE(ch.has_value());
  ch->setTags({tag(1, {30.0, 0.0, 0.0})});
  auto reads = ch->readCycle(1.0);
  ASSERT_TRUE(reads.has_value());
  EXPECT_TRUE(reads->empty());
  EXPECT_FALSE(ch->link(0, ch->tags()[0], 915e6).powered);
}

TEST_F(RfChannelTest, RejectsBadDurationsAndUnknownTags) {
  auto ch = RfChannel::create(RfChannelConfig::defaults());
  ASSERT_TRUE(ch.has_value());
  for (double d : {0.0, -1.0, std::nan(""), 61.0}) {
    auto r = ch->readCycle(d);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  }
  auto moved = ch->setTagPose(epcOf(9), Pose::Identity());
  ASSERT_FALSE(moved.has_value());
  EXPECT_EQ(moved.error().code, ErrorCode::kNotFound);
  EXPECT_NE(moved.error().message.find(rf::toHex(epcOf(9))), std::string::npos);
  ch->setTag(tag(9, {0.5, 0.0, 0.0}));
  EXPECT_TRUE(ch->setTagPose(epcOf(9), at({0.6, 0.0, 0.0})).has_value());
  EXPECT_DOUBLE_EQ(ch->tags()[0].T_W_T.translation().x(), 0.6);
  EXPECT_TRUE(ch->removeTag(epcOf(9)).has_value());
  EXPECT_TRUE(ch->tags().empty());
}

TEST_F(RfChannelTest, InvalidConfigIsRefused) {
  RfChannelConfig c = RfChannelConfig::defaults();
  c.read_rate_hz = -5.0;
  auto ch = RfChannel::create(c);
  ASSERT_FALSE(ch.has_value());
  EXPECT_NE(ch.error().message.find("read_rate_hz"), std::string::npos);
}

TEST(SurfaceCrossingsTest, CountsWallsOfAnOrientedBox) {
  RfOccluder box{geometry::poseFromXyzRpy({1.0, 0.0, 0.0}, {0.0, 0.0, std::numbers::pi / 4}),
                 {0.1, 0.1, 0.1},
                 Material::kCloth};
  EXPECT_EQ(surfaceCrossings(box, {0.0, 0.0, 0.0}, {2.0, 0.0, 0.0}), 2);  // through
  EXPECT_EQ(surfaceCrossings(box, {1.0, 0.0, 0.0}, {2.0, 0.0, 0.0}), 1);  // from inside
  EXPECT_EQ(surfaceCrossings(box, {0.0, 0.5, 0.0}, {2.0, 0.5, 0.0}), 0);  // beside
  EXPECT_EQ(surfaceCrossings(box, {0.0, 0.0, 0.0}, {0.8, 0.0, 0.0}), 0);  // stops short
  // The rotated box's corner reaches 0.1*sqrt(2) along x: a segment ending at x = 0.88 enters.
  EXPECT_EQ(surfaceCrossings(box, {0.0, 0.0, 0.0}, {0.88, 0.0, 0.0}), 1);
}

}  // namespace
}  // namespace rfgrasp::sim
