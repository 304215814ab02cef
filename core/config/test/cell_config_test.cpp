#include "core/config/cell_config.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rfgrasp::config {
namespace {

const std::string kBase = std::string(RFGRASP_SOURCE_DIR) + "/configs/cells";

Expected<CellConfig> parse(const std::string& yaml) {
  return parseCellConfig(yaml, "test.yaml", kBase);
}

std::string errorOf(const std::string& yaml) {
  auto r = parse(yaml);
  return r ? std::string("(no error)") : r.error().message;
}

TEST(CellConfigTest, SimDefaultLoads) {
  auto cfg = loadCellConfig(kBase + "/sim-default.yaml");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->name, "sim-default");
  EXPECT_EQ(cfg->hardware, HardwareKind::kSimulated);
  EXPECT_EQ(cfg->camera.intrinsics.width_px, 640);
  EXPECT_DOUBLE_EQ(cfg->camera.intrinsics.fx_px, 615.0);
  EXPECT_EQ(cfg->rf.antennas.size(), 4u);
  EXPECT_EQ(cfg->rf.channel_count, 50);
  EXPECT_NEAR(cfg->rf.first_channel_hz + 49 * cfg->rf.channel_spacing_hz, 927.25e6, 1.0);
  EXPECT_EQ(cfg->plugins.planner.name, "planner_rf_gbsp");
  EXPECT_NE(cfg->plugins.planner.params_yaml.find("horizon"), std::string::npos);
  EXPECT_EQ(cfg->api.listen, "127.0.0.1:8080");
  EXPECT_TRUE(cfg->robot.urdf_path.ends_with("configs/robots/ur5e_cell.urdf"));
  EXPECT_NEAR(cfg->robot.home_q_rad[1], -1.2, 1e-12);
  EXPECT_EQ(cfg->robot.contact_recoveries, 2);
  ASSERT_EQ(cfg->rf.reference_tags.size(), 3u);
  EXPECT_NEAR(cfg->rf.reference_tags[2].p_W.z(), 0.22, 1e-12);
  EXPECT_EQ(cfg->rf.min_reads, 1200);
  EXPECT_DOUBLE_EQ(cfg->rf.window_s, 8.0);
  EXPECT_DOUBLE_EQ(cfg->rf.confident_sigma_m, 0.005);
  EXPECT_EQ(cfg->rf.max_windows, 3);
}

TEST(CellConfigTest, TheFixPlanIsRead) {
  auto cfg =
      parse("rf: {fix: {min_reads: 600, window_s: 4, confident_sigma_m: 0.01, max_windows: 1}}");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->rf.min_reads, 600);
  EXPECT_DOUBLE_EQ(cfg->rf.window_s, 4.0);
  EXPECT_DOUBLE_EQ(cfg->rf.confident_sigma_m, 0.01);
  EXPECT_EQ(cfg->rf.max_windows, 1);
  EXPECT_EQ(errorOf("rf: {fix: {max_windows: 0}}"),
            "test.yaml: rf.fix.max_windows: expected a number in [1, 20], got '0'");
  EXPECT_EQ(errorOf("rf: {read_cycle_s: 1.0, fix: {window_s: 0.5}}"),
            "test.yaml: rf.fix.window_s: must be at least read_cycle_s (1 s), got 0.5 s");
  const std::string unknown = errorOf("rf: {fix: {min_read: 600}}");
  EXPECT_NE(unknown.find("test.yaml: rf.fix.min_read: unknown key"), std::string::npos) << unknown;
}

TEST(CellConfigTest, TheApiLimitsRetentionBudgetAndSimFaultsAreRead) {
  auto cfg = parse(
      "api: {allowed_hosts: [cell-7.plant], limits: {max_connections: 8, header_timeout_s: 0.5},"
      " retention: {idempotency_keys_s: 3600}}\n"
      "plugins: {call_budget_s: 2}\n"
      "sim: {faults: {reader_after_cycles: 3, reader: silent}}");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->api.allowed_hosts, std::vector<std::string>{"cell-7.plant"});
  EXPECT_EQ(cfg->api.limits.max_connections, 8);
  EXPECT_DOUBLE_EQ(cfg->api.limits.header_timeout_s, 0.5);
  EXPECT_EQ(cfg->api.limits.max_queued_tasks, 1000);  // the default
  EXPECT_DOUBLE_EQ(cfg->api.retention.idempotency_keys_s, 3600.0);
  EXPECT_DOUBLE_EQ(cfg->plugins.call_budget_s, 2.0);
  EXPECT_EQ(cfg->sim_faults.reader_after_cycles, 3);
  EXPECT_TRUE(cfg->sim_faults.reader_silent);
  EXPECT_EQ(cfg->sim_faults.camera_after_frames, -1);
  EXPECT_EQ(errorOf("api: {limits: {max_connections: 2}}"),
            "test.yaml: api.limits.max_connections: expected a number in [4, 100000], got '2'");
  EXPECT_NE(errorOf("sim: {faults: {reader: sometimes}}").find("test.yaml: sim.faults.reader"),
            std::string::npos);
}

TEST(CellConfigTest, EmptyFileTakesDefaults) {
  auto cfg = parse("");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->camera.intrinsics.height_px, 480);
  EXPECT_TRUE(cfg->workspace.set_aside_nearest);
  auto corner = parse("workspace: {set_aside: corner}");
  ASSERT_TRUE(corner) << corner.error().message;
  EXPECT_FALSE(corner->workspace.set_aside_nearest);
  ASSERT_EQ(cfg->rf.antennas.size(), 4u);
  // Default antennas: ports 1 and 4 sit 16 cm below the base, 2 and 3 on 25 cm masts; all look
  // at the table centre.
  for (const auto& a : cfg->rf.antennas) {
    EXPECT_NEAR(a.T_W_A.translation().z(), (a.port == 1 || a.port == 4) ? -0.16 : 0.25, 1e-12);
    const geometry::Vec3 to_centre =
        (geometry::Vec3(0.65, 0, 0.05) - a.T_W_A.translation()).normalized();
    EXPECT_NEAR(a.T_W_A.linear().col(2).dot(to_centre), 1.0, 1e-12);
  }
}

TEST(CellConfigTest, AntennaPosesFromConfig) {
  auto cfg = parse(R"(
rf:
  antennas:
    - {port: 1, pose: {xyz: [0, 0, -0.1], rpy: [0, 0, 0]}}
    - {port: 2, pose: {xyz: [1, 0, -0.1], rpy: [0, 0, 0]}}
    - {port: 3, pose: {xyz: [1, 1, -0.1], rpy: [0, 0, 1.0]}}
)");
  ASSERT_TRUE(cfg) << cfg.error().message;
  ASSERT_EQ(cfg->rf.antennas.size(), 3u);
  EXPECT_EQ(cfg->rf.antennas[2].port, 3);
  EXPECT_NEAR(cfg->rf.antennas[2].T_W_A.translation().y(), 1.0, 1e-12);
}

TEST(CellConfigTest, ErrorsNameFileKeyAndExpectation) {
  EXPECT_EQ(errorOf("camera: {intrinsics: {fx_px: -3}}"),
            "test.yaml: camera.intrinsics.fx_px: expected a positive number, got '-3'");
  EXPECT_EQ(errorOf("camera: {intrinsics: {width_px: wide}}"),
            "test.yaml: camera.intrinsics.width_px: expected a whole number, got 'wide'");
  EXPECT_EQ(errorOf("cell: {hardware: robot}"),
            "test.yaml: cell.hardware: expected one of sim, real, got 'robot'");
  EXPECT_EQ(errorOf("robot: {home_q_rad: [0, 1, 2]}"),
            "test.yaml: robot.home_q_rad: expected a list of 6 numbers, got 3 entries");
  EXPECT_EQ(errorOf("robot: {contact_recoveries: -1}"),
            "test.yaml: robot.contact_recoveries: expected a number in [0, 100], got '-1'");
  EXPECT_EQ(errorOf("api: {listen: 8080}"),
            "test.yaml: api.listen: expected HOST:PORT, got '8080'");
  EXPECT_EQ(errorOf("robot: {urdf: missing.urdf}"),
            "test.yaml: robot.urdf: no such file '" + kBase + "/missing.urdf'");
  EXPECT_EQ(errorOf("workspace: {min_W: [0, 0, 0], max_W: [1, -1, 1]}"),
            "test.yaml: workspace.max_W: expected every coordinate above min_W's");
  EXPECT_EQ(errorOf("workspace: {set_aside: floor}"),
            "test.yaml: workspace.set_aside: expected one of nearest, corner, got 'floor'");
  EXPECT_EQ(errorOf("rf: {antennas: [{port: 1}, {port: 1}, {port: 2}]}"),
            "test.yaml: rf.antennas[1].port: port 1 is used twice");
  EXPECT_EQ(errorOf("rf: {antennas: [{port: 1}, {port: 2}]}"),
            "test.yaml: rf.antennas: 3-D localization needs at least 3 antennas, got 2");
  EXPECT_EQ(errorOf("camera: 5"), "test.yaml: camera: expected a mapping of keys, got 5");
}

TEST(CellConfigTest, BinsAndTheSetAsidePlaceAreReadAndChecked) {
  auto cfg = parse(
      "workspace: {bins: [{name: a, drop_p_W: [0.4, -0.4, 0.27]}, {name: b, drop_p_W: [0.4, 0.4, "
      "0.27]}], default_bin: b, set_aside_p_W: [0.9, 0.5, 0.0]}");
  ASSERT_TRUE(cfg) << cfg.error().message;
  ASSERT_EQ(cfg->workspace.bins.size(), 2u);
  EXPECT_EQ(cfg->workspace.bins[1].name, "b");
  EXPECT_DOUBLE_EQ(cfg->workspace.bins[0].drop_p_W.y(), -0.4);
  EXPECT_EQ(cfg->workspace.default_bin, "b");
  ASSERT_TRUE(cfg->workspace.set_aside_p_W);
  EXPECT_DOUBLE_EQ(cfg->workspace.set_aside_p_W->x(), 0.9);
  // The first bin is the default; none listed, none (a simulated cell takes its scene's).
  auto first = parse("workspace: {bins: [{name: a, drop_p_W: [0.4, -0.4, 0.27]}]}");
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_EQ(first->workspace.default_bin, "a");
  auto none = parse("");
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_TRUE(none->workspace.bins.empty());
  EXPECT_EQ(none->workspace.default_bin, "");
  EXPECT_FALSE(none->workspace.set_aside_p_W);

  EXPECT_EQ(errorOf("workspace: {bins: [{name: a, drop_p_W: [0.4, 0, 0.3]}, {name: a, drop_p_W: "
                    "[0.5, 0, 0.3]}]}"),
            "test.yaml: workspace.bins[1].name: 'a' names two bins");
  EXPECT_EQ(errorOf("workspace: {bins: [{name: a, drop_p_W: [2.0, 0, 0.3]}]}"),
            "test.yaml: workspace.bins[0].drop_p_W: expected a point inside the workspace "
            "(min_W .. max_W)");
  EXPECT_EQ(errorOf("workspace: {bins: [{drop_p_W: [0.4, 0, 0.3]}]}"),
            "test.yaml: workspace.bins[0].name: expected the bin's name");
  EXPECT_EQ(errorOf("workspace: {bins: [{name: a, drop_p_W: [0.4, 0, 0.3]}], default_bin: c}"),
            "test.yaml: workspace.default_bin: 'c' is none of the bins listed under bins");
  EXPECT_EQ(errorOf("workspace: {set_aside_p_W: [0.5, 0.0, 0.3]}"),
            "test.yaml: workspace.set_aside_p_W: expected a point on the table (within 5 cm of "
            "table_height_m) inside the workspace");
}

TEST(CellConfigTest, TheEnginesSettingsAreReadOnlyWhereGiven) {
  auto cfg = parse("engine: {approach_height_m: 0.15, max_servo_steps: 20, grip_force_n: 40}");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->engine.approach_height_m, 0.15);
  EXPECT_EQ(cfg->engine.max_servo_steps, 20);
  EXPECT_EQ(cfg->engine.grip_force_n, 40.0);
  EXPECT_FALSE(cfg->engine.lift_height_m);
  EXPECT_FALSE(cfg->engine.grasp_view_height_m);
  EXPECT_EQ(errorOf("engine: {grip_force_n: 300}"),
            "test.yaml: engine.grip_force_n: expected a number in [20, 235], got '300'");
  EXPECT_EQ(errorOf("engine: {grasp_view_height_m: 0.1}"),
            "test.yaml: engine.grasp_view_height_m: expected 0 (no grasp view) or a height in "
            "[0.3, 1] m, got 0.1");
  EXPECT_NE(errorOf("engine: {speed: 1}").find("engine.speed"), std::string::npos)
      << errorOf("engine: {speed: 1}");
}

TEST(CellConfigTest, TheSimulatedWorldIsIdealUnlessToldAndEachHalfCanBeTakenApart) {
  auto ideal = parse("");
  ASSERT_TRUE(ideal) << ideal.error().message;
  EXPECT_EQ(ideal->sim_world, CellConfig::SimWorld::kIdeal);
  EXPECT_FALSE(ideal->sim_independent_rf);
  EXPECT_FALSE(ideal->sim_friction_grip);
  auto independent = parse("sim: {world: independent}");
  ASSERT_TRUE(independent) << independent.error().message;
  EXPECT_TRUE(independent->sim_independent_rf);
  EXPECT_TRUE(independent->sim_friction_grip);
  auto rf_only = parse("sim: {world: independent, grip: weld}");
  ASSERT_TRUE(rf_only) << rf_only.error().message;
  EXPECT_TRUE(rf_only->sim_independent_rf);
  EXPECT_FALSE(rf_only->sim_friction_grip);
  auto grip_only = parse("sim: {grip: friction}");
  ASSERT_TRUE(grip_only) << grip_only.error().message;
  EXPECT_FALSE(grip_only->sim_independent_rf);
  EXPECT_TRUE(grip_only->sim_friction_grip);
  EXPECT_NE(errorOf("sim: {world: real}").find("sim.world"), std::string::npos);
  EXPECT_NE(errorOf("sim: {grip: glue}").find("sim.grip"), std::string::npos);
}

TEST(CellConfigTest, TheSimulatedSensorsFollowTheWorldUnlessTold) {
  auto ideal = parse("");
  ASSERT_TRUE(ideal) << ideal.error().message;
  EXPECT_FALSE(ideal->sim_independent_sensors);
  auto independent = parse("sim: {world: independent}");
  ASSERT_TRUE(independent) << independent.error().message;
  EXPECT_TRUE(independent->sim_independent_sensors);
  auto exact_sensors = parse("sim: {world: independent, sensors: ideal}");
  ASSERT_TRUE(exact_sensors) << exact_sensors.error().message;
  EXPECT_FALSE(exact_sensors->sim_independent_sensors);
  EXPECT_TRUE(exact_sensors->sim_independent_rf);
  EXPECT_TRUE(exact_sensors->sim_friction_grip);
  auto sensors_only = parse("sim: {sensors: independent}");
  ASSERT_TRUE(sensors_only) << sensors_only.error().message;
  EXPECT_TRUE(sensors_only->sim_independent_sensors);
  EXPECT_FALSE(sensors_only->sim_independent_rf);
  EXPECT_FALSE(sensors_only->sim_friction_grip);
  EXPECT_EQ(sensors_only->sim_world, CellConfig::SimWorld::kIdeal);
  const std::string e = errorOf("sim: {sensors: noisy}");
  EXPECT_NE(e.find("test.yaml: sim.sensors"), std::string::npos) << e;
  EXPECT_NE(e.find("independent"), std::string::npos) << e;  // says what it accepts
}

TEST(CellConfigTest, UnknownKeyIsAnError) {
  const std::string e = errorOf("camera: {intrinsic: {fx_px: 600}}");
  EXPECT_NE(e.find("test.yaml: camera.intrinsic: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("intrinsics"), std::string::npos) << e;  // lists the known keys
}

TEST(CellConfigTest, SyntaxErrorNamesLine) {
  const std::string e = errorOf("camera:\n  intrinsics: [1, 2\n");
  EXPECT_NE(e.find("test.yaml: line"), std::string::npos) << e;
}

TEST(CellConfigTest, DdsDefaultsToLoopbackWithTheCellNameAsId) {
  auto cfg = parse("cell: {name: aisle-7}");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_TRUE(cfg->dds.enabled);
  EXPECT_TRUE(cfg->dds.localhost_only);
  EXPECT_FALSE(cfg->dds.required);
  EXPECT_EQ(cfg->dds.domain_id, 0);
  EXPECT_EQ(cfg->dds.cell_id, "aisle-7");
  EXPECT_DOUBLE_EQ(cfg->dds.cell_state_period_s, 1.0);

  auto set = parse(
      "dds: {enabled: false, domain_id: 42, cell_id: fleet-a/3, localhost_only: "
      "false, cell_state_period_s: 0.5, required: true}");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_FALSE(set->dds.enabled);
  EXPECT_EQ(set->dds.domain_id, 42);
  EXPECT_EQ(set->dds.cell_id, "fleet-a/3");
  EXPECT_FALSE(set->dds.localhost_only);
  EXPECT_DOUBLE_EQ(set->dds.cell_state_period_s, 0.5);
  EXPECT_TRUE(set->dds.required);

  auto file = loadCellConfig(kBase + "/sim-default.yaml");
  ASSERT_TRUE(file) << file.error().message;
  EXPECT_TRUE(file->dds.enabled);
  EXPECT_TRUE(file->dds.localhost_only);
  EXPECT_EQ(file->dds.cell_id, "sim-default");
}

TEST(CellConfigTest, DdsErrorsNameFileAndKey) {
  EXPECT_EQ(errorOf("dds: {domain_id: 233}"),
            "test.yaml: dds.domain_id: expected a number in [0, 232], got '233'");
  EXPECT_EQ(errorOf("dds: {domain_id: one}"),
            "test.yaml: dds.domain_id: expected a whole number, got 'one'");
  EXPECT_EQ(errorOf("dds: {enabled: maybe}"),
            "test.yaml: dds.enabled: expected true or false, got 'maybe'");
  EXPECT_EQ(errorOf("dds: {cell_id: ''}"),
            "test.yaml: dds.cell_id: expected a non-empty id (default: cell.name)");
  EXPECT_EQ(errorOf("dds: {cell_state_period_s: 0}"),
            "test.yaml: dds.cell_state_period_s: expected a number in [0.05, 3600], got '0'");
  const std::string e = errorOf("dds: {domain: 3}");
  EXPECT_NE(e.find("test.yaml: dds.domain: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("domain_id"), std::string::npos) << e;
}

TEST(CellConfigTest, MissingFileIsNotFound) {
  auto r = loadCellConfig("no/such/cell.yaml");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace rfgrasp::config
