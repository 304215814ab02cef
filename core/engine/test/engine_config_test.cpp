// The engine's settings from a cell config: what the config says where it says it, the engine's
// defaults elsewhere.
#include "core/engine/engine_config.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::engine {
namespace {

config::CellConfig parse(const std::string& yaml) {
  auto cfg = config::parseCellConfig(yaml, "test.yaml",
                                     std::string(RFGRASP_SOURCE_DIR) + "/configs/cells");
  EXPECT_TRUE(cfg) << cfg.error().message;
  return cfg ? *cfg : config::CellConfig{};
}

TEST(EngineConfigTest, BinsSetAsideAndMotionComeFromTheCellConfig) {
  const EngineConfig e = engineConfig(parse(
      "workspace: {bins: [{name: a, drop_p_W: [0.4, -0.4, 0.27]}, {name: b, drop_p_W: [0.4, 0.4, "
      "0.27]}], default_bin: b, set_aside_p_W: [0.9, 0.5, 0.0]}\n"
      "engine: {approach_height_m: 0.15, grasp_view_height_m: 0, max_servo_steps: 12}"));
  ASSERT_EQ(e.bins.size(), 2u);
  EXPECT_EQ(e.bins.at("a"), geometry::Vec3(0.4, -0.4, 0.27));
  EXPECT_EQ(e.default_bin, "b");
  EXPECT_EQ(e.set_aside_p_W, geometry::Vec3(0.9, 0.5, 0.0));
  EXPECT_EQ(e.approach_height_m, 0.15);
  EXPECT_EQ(e.grasp_view_height_m, 0.0);
  EXPECT_EQ(e.max_servo_steps, 12);
  // Unset: the engine's defaults.
  const EngineConfig defaults;
  EXPECT_EQ(e.lift_height_m, defaults.lift_height_m);
  EXPECT_EQ(e.grip_force_n, defaults.grip_force_n);
  EXPECT_EQ(e.grasp_site_view_m, defaults.grasp_site_view_m);
}

TEST(EngineConfigTest, WithoutBinsOrPlaceTheCornerIsTheSetAsidePlace) {
  const EngineConfig e =
      engineConfig(parse("workspace: {min_W: [0.2, -0.5, 0], max_W: [1, 0.5, 0.4]}"));
  EXPECT_TRUE(e.bins.empty());
  EXPECT_EQ(e.default_bin, "");
  EXPECT_NEAR((e.set_aside_p_W - geometry::Vec3(0.3, 0.4, 0.0)).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace rfgrasp::engine
