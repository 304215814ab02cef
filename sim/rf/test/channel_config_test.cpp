#include "sim/rf/channel_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace rfgrasp::sim {
namespace {

TEST(ChannelConfigTest, DefaultsValidateAndMatchTheDocumentedSetup) {
  const auto c = RfChannelConfig::defaults();
  EXPECT_TRUE(validate(c).has_value());
  ASSERT_EQ(c.antennas.size(), 4u);
  EXPECT_DOUBLE_EQ(c.antennas[0].T_W_A.translation().z(), -0.16);
  EXPECT_DOUBLE_EQ(c.channelFrequency_hz(0), 902.75e6);
  EXPECT_DOUBLE_EQ(c.channelFrequency_hz(49), 927.25e6);
  EXPECT_DOUBLE_EQ(c.phase_noise_rad, 0.1);
  ASSERT_EQ(c.reflectors.size(), 1u);
  // Boresight points at the table centre.
  const auto& T = c.antennas[2].T_W_A;
  const geometry::Vec3 dir = (geometry::Vec3(0.65, 0.0, 0.05) - T.translation()).normalized();
  EXPECT_NEAR(T.linear().col(2).dot(dir), 1.0, 1e-12);
}

TEST(ChannelConfigTest, ParsesOverridesAndKeepsOtherDefaults) {
  const char* yaml = R"(
seed: 7
phase_noise_rad: 0.05
read_rate_hz: 250
channels: {count: 10, dwell_s: 0.1}
antennas:
  - {port: 3, position: [0.1, 0.0, 0.3], aim_at: [0.6, 0.0, 0.0], phase_offset_rad: 1.5}
  - {position: [1.1, 0.0, 0.3], rpy: [0.0, 1.0, 0.0]}
reflectors: []
materials:
  metal: {attenuation_db: 60}
)";
  auto c = parseRfChannelConfig(yaml, "test.yaml");
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_EQ(c->seed, 7u);
  EXPECT_DOUBLE_EQ(c->phase_noise_rad, 0.05);
  EXPECT_DOUBLE_EQ(c->read_rate_hz, 250.0);
  EXPECT_EQ(c->channel_count, 10);
  EXPECT_DOUBLE_EQ(c->channel_dwell_s, 0.1);
  EXPECT_DOUBLE_EQ(c->first_channel_hz, 902.75e6);  // default kept
  ASSERT_EQ(c->antennas.size(), 2u);
  EXPECT_EQ(c->antennas[0].port, 3);
  EXPECT_EQ(c->antennas[1].port, 2);  // position in the list when no port is given
  EXPECT_DOUBLE_EQ(c->antennas[0].phase_offset_rad, 1.5);
  EXPECT_TRUE(c->reflectors.empty());
  EXPECT_DOUBLE_EQ(c->metal.attenuation_db, 60.0);
  EXPECT_DOUBLE_EQ(c->metal.excess_path_m, 0.0);
  EXPECT_DOUBLE_EQ(c->cardboard.attenuation_db, 0.5);
}

struct BadCase {
  const char* yaml;
  const char* key;
  const char* expected;
};

TEST(ChannelConfigTest, ErrorsNameTheSourceTheKeyAndWhatIsExpected) {
  const BadCase cases[] = {
      {"phase_noise: 0.1", "phase_noise", "unknown key"},
      {"phase_noise_rad: loud", "phase_noise_rad", "expected a number, got 'loud'"},
      {"read_rate_hz: -3", "read_rate_hz", "must be in (0, 5000]"},
      {"channels: {count: many}", "channels.count", "expected an integer"},
      {"channels: {spacing: 1}", "channels.spacing", "unknown key"},
      {"antennas: [{position: [0, 0]}]", "antennas[0].position", "list of 3 numbers"},
      {"antennas: [{position: [0, 0, 0]}]", "antennas[0]", "exactly one of aim_at"},
      {"antennas: [{aim_at: [0, 0, 0]}]", "antennas[0].position", "is required"},
      {"reflectors: [{normal: [0, 0, 0]}]", "reflectors[0].normal", "non-zero"},
      {"reflectors: [{coefficient: 2}]", "reflectors", "coefficient must be in [0, 1]"},
      {"materials: {wood: {attenuation_db: 1}}", "materials.wood", "unknown key"},
      {"materials: {cloth: {attenuation_db: -1}}", "materials.cloth", "must be >= 0"},
      {"seed: -4", "seed", "non-negative integer"},
  };
  for (const auto& c : cases) {
    auto r = parseRfChannelConfig(c.yaml, "cell.yaml");
    ASSERT_FALSE(r.has_value()) << c.yaml;
    const auto& msg = r.error().message;
    EXPECT_EQ(r.error().code, ErrorCode::kParse) << msg;
    EXPECT_EQ(msg.rfind("cell.yaml: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(std::string("key '") + c.key + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expected), std::string::npos) << msg;
  }
}

TEST(ChannelConfigTest, SyntaxErrorsAndMissingFiles) {
  auto syntax = parseRfChannelConfig("antennas: [", "broken.yaml");
  ASSERT_FALSE(syntax.has_value());
  EXPECT_NE(syntax.error().message.find("broken.yaml: not valid YAML"), std::string::npos);

  const auto missing = (std::filesystem::path(::testing::TempDir()) / "no_such_rf.yaml").string();
  auto nofile = loadRfChannelConfig(missing);
  ASSERT_FALSE(nofile.has_value());
  EXPECT_EQ(nofile.error().code, ErrorCode::kNotFound);
  EXPECT_NE(nofile.error().message.find(missing), std::string::npos);
}

TEST(ChannelConfigTest, LoadsAFileAndNamesItInErrors) {
  const auto path = (std::filesystem::path(::testing::TempDir()) / "rf_channel_test.yaml").string();
  {
    std::ofstream out(path);
    out << "phase_noise_rad: 0.2\nrssi_noise_db: 1\n";
  }
  auto ok = loadRfChannelConfig(path);
  ASSERT_TRUE(ok.has_value()) << ok.error().message;
  EXPECT_DOUBLE_EQ(ok->phase_noise_rad, 0.2);
  {
    std::ofstream out(path);
    out << "rssi_noise_db: [1]\n";
  }
  auto bad = loadRfChannelConfig(path);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find(path + ": key 'rssi_noise_db': expected a number"),
            std::string::npos)
      << bad.error().message;
  std::filesystem::remove(path);
}

TEST(ChannelConfigTest, MaterialNames) {
  EXPECT_EQ(*materialFromString("metal"), Material::kMetal);
  EXPECT_EQ(*materialFromString("paper"), Material::kPaper);
  EXPECT_FALSE(materialFromString("wood").has_value());
}

}  // namespace
}  // namespace rfgrasp::sim

namespace rfgrasp::sim {
namespace {

// The shipped example files parse; the written-out defaults equal the built-in ones.
TEST(ChannelConfigTest, ShippedConfigsLoad) {
  const std::string dir = std::string(RFGRASP_SOURCE_DIR) + "/sim/rf/configs/";
  auto written = loadRfChannelConfig(dir + "default_channel.yaml");
  ASSERT_TRUE(written.has_value()) << written.error().message;
  const auto builtin = RfChannelConfig::defaults();
  ASSERT_EQ(written->antennas.size(), builtin.antennas.size());
  for (std::size_t i = 0; i < builtin.antennas.size(); ++i) {
    EXPECT_TRUE(written->antennas[i].T_W_A.isApprox(builtin.antennas[i].T_W_A, 1e-12));
    EXPECT_EQ(written->antennas[i].phase_offset_rad, builtin.antennas[i].phase_offset_rad);
  }
  ASSERT_EQ(written->reflectors.size(), 1u);
  EXPECT_TRUE(written->reflectors[0].bounds_W.min.isApprox(builtin.reflectors[0].bounds_W.min));
  EXPECT_TRUE(written->reflectors[0].bounds_W.max.isApprox(builtin.reflectors[0].bounds_W.max));
  EXPECT_EQ(written->read_rate_hz, builtin.read_rate_hz);
  EXPECT_EQ(written->cloth.attenuation_db, builtin.cloth.attenuation_db);
  auto coplanar = loadRfChannelConfig(dir + "coplanar_antennas.yaml");
  ASSERT_TRUE(coplanar.has_value()) << coplanar.error().message;
  for (const auto& a : coplanar->antennas) EXPECT_DOUBLE_EQ(a.T_W_A.translation().z(), -0.16);
}

}  // namespace
}  // namespace rfgrasp::sim
