// Tests of the independent RF world with answers computed here from geometry and link budget
// (Friis, image sources, ITU-R P.526 knife edge), not from the channel's own code paths.
#include "sim/rf/independent_channel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "core/rf/epc.hpp"
#include "sim/rf/channel_config.hpp"

namespace rfgrasp::sim {
namespace {

using geometry::Pose;
using geometry::Vec3;

constexpr double kC = 299792458.0;
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * kPi;

double wrapPi(double a) { return std::remainder(a, kTwoPi); }

hw::Epc epcOf(std::uint64_t serial) {
  auto s = rf::sgtinFromGtin("00614141123452", 7, serial);
  EXPECT_TRUE(s.has_value());
  return *rf::encodeSgtin96(*s);
}

/// A tag at p whose dipole (its x) points along `axis` (unit).
SimTag tagAt(std::uint64_t serial, const Vec3& p, const Vec3& axis, double theta0 = 0.5) {
  Pose T = Pose::Identity();
  const Vec3 helper = std::abs(axis.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  T.linear().col(0) = axis;
  T.linear().col(1) = helper.cross(axis).normalized();
  T.linear().col(2) = axis.cross(T.linear().col(1));
  T.translation() = p;
  return SimTag{epcOf(serial), T, theta0};
}

/// One antenna at the origin looking along +x (its x axis is world +y, its y world +z), no
/// surfaces.
IndependentRfConfig benchConfig() {
  IndependentRfConfig c = IndependentRfConfig::defaults();
  c.antennas = {{1, aimAt(Vec3::Zero(), Vec3::UnitX()), 3.0, 0.0}};
  c.fixed_surfaces.clear();
  return c;
}

IndependentRfConfig idealConfig() {
  IndependentRfConfig c = benchConfig();
  c.dispersion = {false, false, false, false};
  c.axial_ratio_db = 0.0;
  return c;
}

IndependentRfChannel make(const IndependentRfConfig& c) {
  auto ch = IndependentRfChannel::create(c);
  EXPECT_TRUE(ch.has_value()) << (ch ? "" : ch.error().message);
  return std::move(*ch);
}

TEST(IndependentChannelTest, FreeSpaceSinglePathMatchesFriis) {
  const IndependentRfConfig c = idealConfig();
  auto ch = make(c);
  for (double d : {0.7, 1.5, 3.0}) {
    for (double f : {902.75e6, 915.25e6, 927.25e6}) {
      const SimTag tag = tagAt(1, {d, 0.0, 0.0}, Vec3::UnitY(), 0.5);
      const auto l = ch.link(0, tag, f);
      const double lambda = kC / f;
      // Friis with the 3 dB loss of a circular wave on a linear dipole.
      const double p_tag = c.tx_power_dbm + c.antenna_gain_dbic + c.tag_gain_dbi -
                           10.0 * std::log10(2.0) + 20.0 * std::log10(lambda / (4 * kPi * d));
      EXPECT_NEAR(l.available_power_dbm, p_tag, 1e-9);
      EXPECT_NEAR(l.rssi_dbm, 2.0 * p_tag - c.tx_power_dbm - c.backscatter_loss_db, 1e-9);
      EXPECT_NEAR(wrapPi(l.phase_rad - (4.0 * kPi * d / lambda + 0.5)), 0.0, 1e-9);
      EXPECT_EQ(l.paths, 1);
    }
  }
}

TEST(IndependentChannelTest, MetalPlateBehindTagShiftsPhaseAsImageSourcePredicts) {
  const double d1 = 1.5;
  const double gap = 0.06;
  const SimTag tag = tagAt(1, {d1, 0.0, 0.0}, Vec3::UnitY());
  RfSurface plate;
  plate.name = "plate";
  plate.T_W_S = aimAt({d1 + gap, 0.0, 0.0}, Vec3::Zero());  // +z faces the tag and antenna
  plate.half_x_m = plate.half_y_m = 2.0;
  // Pure image source (exact), then with the finite plate's Fresnel-zone factor (a 4 m plate
  // is ~20 Fresnel units wide here: within a few percent of the infinite plane).
  for (bool fresnel_zone : {false, true}) {
    IndependentRfConfig c = benchConfig();
    c.dispersion.tag_impedance = false;  // keep the chip's power dependence out of it
    c.dispersion.phase_centre_shift = false;
    c.dispersion.drift = false;
    c.fresnel_zone_reflection = fresnel_zone;
    auto ch = make(c);
    const double tol_rad = fresnel_zone ? 0.05 : 1e-9;
    const double tol_db = fresnel_zone ? 0.5 : 1e-9;
    for (double f : {903.25e6, 915.75e6, 926.75e6}) {
      ch.setReflectors({});
      const auto free = ch.link(0, tag, f);
      ch.setReflectors({plate});
      const auto with = ch.link(0, tag, f);
      ASSERT_EQ(with.paths, 2);
      // Image of the antenna behind the plate: path d2 = d1 + 2 gap, field reversed (PEC),
      // same departure direction: the one-way field is scaled by 1 - (d1/d2) exp(-jk(d2-d1)).
      const double k = kTwoPi * f / kC;
      const double d2 = d1 + 2.0 * gap;
      const std::complex<double> ratio = 1.0 - d1 / d2 * std::polar(1.0, -k * (d2 - d1));
      EXPECT_NEAR(wrapPi(with.phase_rad - free.phase_rad + 2.0 * std::arg(ratio)), 0.0, tol_rad);
      EXPECT_NEAR(with.available_power_dbm - free.available_power_dbm,
                  20.0 * std::log10(std::abs(ratio)), tol_db);
      EXPECT_GT(std::abs(2.0 * std::arg(ratio)), 0.5);  // the effect is not small
    }
  }
}

TEST(IndependentChannelTest, TwoBouncePathBetweenParallelPlates) {
  IndependentRfConfig c = benchConfig();
  auto ch = make(c);
  auto wall = [](double y) {
    RfSurface s;
    s.name = "wall";
    s.T_W_S = aimAt({1.0, y, 0.0}, {1.0, 0.0, 0.0});
    s.half_x_m = s.half_y_m = 1.5;
    return s;
  };
  ch.setReflectors({wall(0.3), wall(-0.3)});
  // The antenna at the origin, so both images are simple: mirror in y = 0.3 then y = -0.3.
  const SimTag tag = tagAt(1, {1.5, -0.05, 0.0}, Vec3::UnitZ());
  const auto paths = ch.paths(0, tag);
  std::vector<double> two;
  int one = 0;
  for (const auto& p : paths) {
    if (p.bounces == 2) two.push_back(p.length_m);
    if (p.bounces == 1) ++one;
  }
  EXPECT_EQ(one, 2);
  ASSERT_EQ(two.size(), 2u);
  std::sort(two.begin(), two.end());
  EXPECT_NEAR(two[0], std::hypot(1.5, 1.2 - 0.05), 1e-9);  // A' = (0, 0.6), A'' = (0, -1.2)
  EXPECT_NEAR(two[1], std::hypot(1.5, 1.2 + 0.05), 1e-9);  // A' = (0, -0.6), A'' = (0, 1.2)
  auto one_bounce = c;
  one_bounce.max_bounces = 1;
  auto ch1 = make(one_bounce);
  ch1.setReflectors(ch.reflectors());
  EXPECT_GT(std::abs(ch.link(0, tag, 915e6).h_one_way - ch1.link(0, tag, 915e6).h_one_way),
            0.05 * std::abs(ch1.link(0, tag, 915e6).h_one_way));
}

TEST(IndependentChannelTest, ArmBoxBetweenAntennaAndTagAttenuatesByKnifeEdgeLoss) {
  auto ch = make(benchConfig());
  const SimTag tag = tagAt(1, {2.0, 0.0, 0.0}, Vec3::UnitY());
  const double f = 915.25e6;
  const double free = ch.link(0, tag, f).available_power_dbm;
  double last_loss = -1.0;
  for (double top : {-0.05, 0.0, 0.04, 0.10}) {  // the box's top edge relative to the ray
    RfBody link_box;
    link_box.name = "forearm";
    link_box.T_W_B.translation() = Vec3(1.0, 0.0, top - 0.3);
    link_box.half_extents_m = Vec3(0.05, 0.4, 0.3);
    ch.setRobotGeometry({link_box});
    const double loss = free - ch.link(0, tag, f).available_power_dbm;
    const double nu = top * std::sqrt(2.0 * 2.0 / (kC / f * 1.0 * 1.0));  // d1 = d2 = 1 m
    const double j = 6.9 + 20.0 * std::log10(std::sqrt((nu - 0.1) * (nu - 0.1) + 1) + nu - 0.1);
    EXPECT_NEAR(loss, j, 0.6) << "top edge " << top;
    EXPECT_GT(loss, last_loss);
    last_loss = loss;
  }
}

TEST(IndependentChannelTest, RobotBoxFaceReflectsWhenFacing) {
  auto ch = make(benchConfig());
  RfBody gripper;
  gripper.name = "gripper";
  gripper.T_W_B.translation() = Vec3(1.0, 0.35, 0.0);  // its -y face (y = 0.30) faces the ray
  gripper.half_extents_m = Vec3(0.3, 0.05, 0.3);
  ch.setRobotGeometry({gripper});
  const SimTag tag = tagAt(1, {2.0, 0.0, 0.0}, Vec3::UnitZ());
  const auto paths = ch.paths(0, tag);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[1].bounces, 1);
  EXPECT_NEAR(paths[1].length_m, std::hypot(2.0, 0.6), 1e-9);  // image of the antenna at y = 0.6
  EXPECT_NEAR(paths[1].point[0].y(), 0.30, 1e-9);
  const auto free = make(benchConfig()).link(0, tag, 915e6);
  EXPECT_GT(std::abs(ch.link(0, tag, 915e6).h_one_way - free.h_one_way),
            0.1 * std::abs(free.h_one_way));
}

TEST(IndependentChannelTest, RotatingTagAboutLineOfSightShiftsPhaseByTwiceTheAngle) {
  auto ch = make(benchConfig());  // full model: axial ratio 1 dB, chip impedance, cable
  for (double f : {904.25e6, 915.75e6, 925.25e6}) {
    const SimTag a = tagAt(1, {1.5, 0.0, 0.0}, Vec3::UnitY());
    const SimTag b = tagAt(1, {1.5, 0.0, 0.0}, Vec3::UnitZ());               // 90 deg
    const SimTag h = tagAt(1, {1.5, 0.0, 0.0}, Vec3(0, 1, 1).normalized());  // 45 deg
    const double pa = ch.link(0, a, f).phase_rad;
    // Not exactly 2x: the 1 dB axial ratio, the tag's weak loop response and the chip's
    // power dependence bend it by up to ~0.2 rad.
    EXPECT_NEAR(std::abs(wrapPi(ch.link(0, b, f).phase_rad - pa)), kPi, 0.25);
    EXPECT_NEAR(wrapPi(ch.link(0, h, f).phase_rad - pa), kPi / 2.0, 0.3);
  }
}

TEST(IndependentChannelTest, DipoleAxisPointingAtAntennaIsNotRead) {
  auto ch = make(benchConfig());
  ch.setTags({tagAt(1, {2.0, 0.0, 0.0}, Vec3::UnitY())});
  auto reads = ch.readCycle(1.0);
  ASSERT_TRUE(reads.has_value());
  EXPECT_GT(reads->size(), 100u);
  ch.setTags({tagAt(1, {2.0, 0.0, 0.0}, Vec3::UnitX())});
  EXPECT_FALSE(ch.link(0, ch.tags()[0], 915e6).powered);
  reads = ch.readCycle(1.0);
  ASSERT_TRUE(reads.has_value());
  EXPECT_TRUE(reads->empty());
}

/// Unwrapped noise-free phase over all channels and the residual of its best straight line.
struct PhaseLine {
  double slope_rad_per_hz = 0.0;
  double rms_residual_rad = 0.0;
};

PhaseLine phaseLine(const IndependentRfChannel& ch, const SimTag& tag) {
  const auto& c = ch.config();
  std::vector<double> f, phi;
  for (int i = 0; i < c.channel_count; ++i) {
    f.push_back(c.channelFrequency_hz(i));
    const double p = ch.link(0, tag, f.back()).phase_rad;
    phi.push_back(phi.empty() ? p : phi.back() + wrapPi(p - phi.back()));
  }
  const double n = static_cast<double>(f.size());
  double sf = 0, sp = 0, sff = 0, sfp = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double x = f[i] - 915e6;
    sf += x, sp += phi[i], sff += x * x, sfp += x * phi[i];
  }
  PhaseLine out;
  out.slope_rad_per_hz = (n * sfp - sf * sp) / (n * sff - sf * sf);
  const double icept = (sp - out.slope_rad_per_hz * sf) / n;
  double ss = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double r = phi[i] - icept - out.slope_rad_per_hz * (f[i] - 915e6);
    ss += r * r;
  }
  out.rms_residual_rad = std::sqrt(ss / n);
  return out;
}

TEST(IndependentChannelTest, PhaseVersusChannelIsNotTheFreeSpaceLine) {
  const double d = 1.2;
  const SimTag tag = tagAt(1, {d, 0.0, 0.0}, Vec3::UnitY());
  const double free_slope = 4.0 * kPi * d / kC;
  IndependentRfConfig c = benchConfig();
  c.dispersion.drift = false;
  const auto full = phaseLine(make(c), tag);
  c.dispersion.tag_impedance = false;
  const auto no_tag = phaseLine(make(c), tag);
  const auto ideal = phaseLine(make(idealConfig()), tag);
  // Pure free space: exactly 4 pi d / c and a straight line.
  EXPECT_NEAR(ideal.slope_rad_per_hz / free_slope, 1.0, 1e-9);
  EXPECT_LT(ideal.rms_residual_rad, 1e-9);
  // The cable's round trip adds 4 pi L / (v c); the phase centre (15 mm behind, moving 0.1
  // mm/MHz) adds 4 pi (-delta)/c - 2 k d(delta)/df.
  const double cable_slope = 4.0 * kPi * 3.0 / (c.cable_velocity_factor * kC);
  const double k = kTwoPi * 915e6 / kC;
  const double centre_slope =
      4.0 * kPi * -c.phase_centre_m / kC - 2.0 * k * c.phase_centre_slope_m_per_hz;
  EXPECT_NEAR(no_tag.slope_rad_per_hz, free_slope + cable_slope + centre_slope, 0.02 * cable_slope);
  // The tag's resonance adds its own group delay and bends the line.
  EXPECT_GT(std::abs(full.slope_rad_per_hz - no_tag.slope_rad_per_hz), 2e-9);
  EXPECT_GT(full.rms_residual_rad, 0.005);
  std::printf(
      "phase vs channel at %.1f m: slope %.4f rad/MHz = free space %.4f + cable %.4f + "
      "phase centre %.4f + tag %.4f; rms residual of the best line %.3f rad\n",
      d, full.slope_rad_per_hz * 1e6, free_slope * 1e6, cable_slope * 1e6, centre_slope * 1e6,
      (full.slope_rad_per_hz - no_tag.slope_rad_per_hz) * 1e6, full.rms_residual_rad);
}

TEST(IndependentChannelTest, SwitchingEveryEffectOffLeavesTheFreeSpaceLine) {
  // The cell's own installation (table, floor, four antennas on 3-6 m cables), a tag lying on the
  // table with its dipole across antenna 1's line of sight.
  IndependentRfConfig c = IndependentRfConfig::defaults();
  const Vec3 p(0.6, 0.0, 0.02);
  const Vec3 A = c.antennas[0].T_W_A.translation();
  const Vec3 across = (p - A).cross(Vec3::UnitZ()).normalized();
  const SimTag tag = tagAt(1, p, across);
  const double free_slope = 4.0 * kPi * (p - A).norm() / kC;
  const auto full = phaseLine(make(c), tag);
  EXPECT_GT(std::abs(full.slope_rad_per_hz / free_slope - 1.0), 0.5);  // 3 m of coax, at least
  ASSERT_TRUE(switchOff(c, {"multipath", "cable", "phase_centre", "tag_circuit", "drift",
                            "coupling", "surfaces", "noise"}));
  EXPECT_EQ(c.max_bounces, 0);
  EXPECT_TRUE(c.fixed_surfaces.empty());
  // What is left: the patch's pattern moving a little with frequency (a tenth of a millimetre).
  const auto bare = phaseLine(make(c), tag);
  EXPECT_NEAR(bare.slope_rad_per_hz / free_slope, 1.0, 1e-3);
  EXPECT_LT(bare.rms_residual_rad, 1e-5);
  // Reflections alone bend the line: the table top and the floor stay, the rest is off.
  IndependentRfConfig mp = IndependentRfConfig::defaults();
  ASSERT_TRUE(switchOff(mp, {"cable", "phase_centre", "tag_circuit", "drift", "coupling"}));
  EXPECT_GT(phaseLine(make(mp), tag).rms_residual_rad, 1e-4);
  auto bad = switchOff(c, {"surfaces", "weather"});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("'weather'"), std::string::npos) << bad.error().message;
}

TEST(IndependentChannelTest, CloseTagsDetuneEachOther) {
  auto ch = make(benchConfig());
  const SimTag a = tagAt(1, {1.5, 0.0, 0.0}, Vec3::UnitY());
  const double f = 915.25e6;
  const auto alone = ch.link(0, a, f);
  ch.setTags({a, tagAt(2, {1.5, 0.0, 0.004}, Vec3::UnitY())});  // stacked 4 mm apart
  const auto close = ch.link(0, a, f);
  ch.setTags({a, tagAt(2, {1.5, 0.0, 0.12}, Vec3::UnitY())});
  const auto far = ch.link(0, a, f);
  EXPECT_LT(close.chip_power_dbm, alone.chip_power_dbm - 3.0);
  EXPECT_GT(std::abs(wrapPi(close.phase_rad - alone.phase_rad)), 0.1);
  EXPECT_NEAR(far.chip_power_dbm, alone.chip_power_dbm, 0.5);
}

TEST(IndependentChannelTest, CardboardBoxAttenuatesLittleAndDelays) {
  auto ch = make(benchConfig());
  const SimTag tag = tagAt(1, {1.5, 0.0, 0.0}, Vec3::UnitY());
  const auto free = ch.link(0, tag, 915e6);
  RfOccluder box;
  box.T_W_O.translation() = Vec3(1.5, 0.0, 0.0);
  box.half_extents_m = Vec3(0.15, 0.15, 0.1);
  box.material = Material::kCardboard;
  ch.setOccluders({box});
  const auto boxed = ch.link(0, tag, 915e6);
  const double loss = free.available_power_dbm - boxed.available_power_dbm;
  EXPECT_GT(loss, 0.0);
  EXPECT_LT(loss, 1.0);
  EXPECT_GT(std::abs(wrapPi(boxed.phase_rad - free.phase_rad)), 1e-3);
}

TEST(IndependentChannelTest, DeterministicForSeed) {
  auto run = [](std::uint64_t seed) {
    IndependentRfConfig c = IndependentRfConfig::defaults();
    c.seed = seed;
    auto ch = make(c);
    ch.setTags(
        {tagAt(1, {0.6, 0.1, 0.05}, Vec3::UnitX()), tagAt(2, {0.8, -0.2, 0.05}, Vec3::UnitY())});
    return *ch.readCycle(1.0);
  };
  const auto a = run(7);
  const auto b = run(7);
  const auto other = run(8);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].epc, b[i].epc);
    EXPECT_EQ(a[i].phase_rad, b[i].phase_rad);
    EXPECT_EQ(a[i].rssi_dbm, b[i].rssi_dbm);
    EXPECT_EQ(a[i].stamp_s, b[i].stamp_s);
    // Impinj reporting: 12-bit phase codes and 0.5 dB RSSI steps.
    EXPECT_NEAR(std::remainder(a[i].phase_rad / (kTwoPi / 4096), 1.0), 0.0, 1e-9);
    EXPECT_NEAR(std::remainder(a[i].rssi_dbm / 0.5, 1.0), 0.0, 1e-9);
  }
  bool differs = a.size() != other.size();
  for (std::size_t i = 0; !differs && i < a.size(); ++i)
    differs = a[i].phase_rad != other[i].phase_rad;
  EXPECT_TRUE(differs);
}

TEST(IndependentChannelTest, InvalidConfigNamesTheField) {
  auto expectField = [](IndependentRfConfig c, const std::string& field) {
    auto ch = IndependentRfChannel::create(std::move(c));
    ASSERT_FALSE(ch.has_value()) << field;
    EXPECT_EQ(ch.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(ch.error().message.find("'" + field), std::string::npos) << ch.error().message;
  };
  auto c = IndependentRfConfig::defaults();
  c.cable_velocity_factor = 1.4;
  expectField(c, "cable_velocity_factor");
  c = IndependentRfConfig::defaults();
  c.antennas[1].port = c.antennas[0].port;
  expectField(c, "antennas[1].port");  // the second use is named
  c = IndependentRfConfig::defaults();
  c.max_bounces = 3;
  expectField(c, "max_bounces");
  c = IndependentRfConfig::defaults();
  c.gen2.tari_s = 50e-6;
  expectField(c, "gen2.tari_s");
  c = IndependentRfConfig::defaults();
  c.chip_capacitance_f = 0.0;
  expectField(c, "chip_capacitance_f");
  c = IndependentRfConfig::defaults();
  c.fixed_surfaces[0].thickness_m = -1.0;
  expectField(c, "fixed_surfaces[0]");
  auto ch = make(IndependentRfConfig::defaults());
  EXPECT_FALSE(ch.readCycle(0.0).has_value());
  EXPECT_FALSE(ch.readCycle(std::nan("")).has_value());
  EXPECT_EQ(ch.removeTag(epcOf(9)).error().code, ErrorCode::kNotFound);
  EXPECT_EQ(ch.setTagPose(epcOf(9), Pose::Identity()).error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace rfgrasp::sim
