#include "core/config/cell_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/config/install_layout.hpp"
#include "core/config/yaml_reader.hpp"

namespace rfgrasp::config {

const char* toString(HardwareKind kind) {
  return kind == HardwareKind::kSimulated ? "sim" : "real";
}

namespace {

JointVector jointVector(MapReader& r, const std::string& key, const JointVector& fallback) {
  const auto v = r.numbers(key, {fallback.data(), fallback.data() + kArmDof}, kArmDof);
  return Eigen::Map<const JointVector>(v.data());
}

// Four antennas around the table facing its centre: two 16 cm below the robot base (the paper's
// height) and two on 25 cm masts on the other diagonal. Four antennas in one plane cannot tell a
// tag's height from its unknown phase offset (see sim/rf/README.md: ~3.7 cm vs ~1.3 mm in z).
std::vector<AntennaConfig> defaultAntennas() {
  std::vector<AntennaConfig> out;
  const std::array<geometry::Vec3, 4> at = {
      geometry::Vec3(0.15, -0.70, -0.16), geometry::Vec3(0.15, 0.70, 0.25),
      geometry::Vec3(1.15, -0.70, 0.25), geometry::Vec3(1.15, 0.70, -0.16)};
  const geometry::Vec3 centre(0.65, 0.0, 0.05);
  for (int i = 0; i < 4; ++i) {
    // Boresight (+z of the antenna) from the antenna toward the table centre.
    const geometry::Vec3 zA = (centre - at[i]).normalized();
    const geometry::Vec3 xA = geometry::Vec3::UnitZ().cross(zA).normalized();
    geometry::Pose T = geometry::Pose::Identity();
    T.linear().col(0) = xA;
    T.linear().col(1) = zA.cross(xA);
    T.linear().col(2) = zA;
    T.translation() = at[i];
    out.push_back({i + 1, T});
  }
  return out;
}

std::string stringOfNode(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "{}";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

}  // namespace

Expected<CellConfig> parseCellConfig(const std::string& yaml_text, const std::string& source_name,
                                     const std::string& base_dir) {
  auto doc = parseYaml(yaml_text, source_name);
  if (!doc) return std::unexpected(doc.error());

  CellConfig cfg;
  cfg.source_path = source_name;
  cfg.rf.antennas = defaultAntennas();
  ErrorSink sink(source_name);
  MapReader root(sink, *doc, "");

  {
    MapReader cell = root.child("cell");
    cfg.name = cell.string("name", cfg.name);
    cfg.hardware = cell.choice("hardware", "sim", {"sim", "real"}) == "real"
                       ? HardwareKind::kReal
                       : HardwareKind::kSimulated;
    cell.finish();
  }
  cfg.devices = readDeviceConfig(root, cfg.hardware == HardwareKind::kReal);
  {
    MapReader robot = root.child("robot");
    RobotConfig& r = cfg.robot;
    r.urdf_path = resolvePath(base_dir, robot.string("urdf", installLayout().urdf.string()));
    r.base_link = robot.string("base_link", r.base_link);
    r.flange_link = robot.string("flange_link", r.flange_link);
    r.tcp_link = robot.string("tcp_link", r.tcp_link);
    r.camera_link = robot.string("camera_link", r.camera_link);
    r.T_W_B = robot.pose("base_pose", r.T_W_B);
    r.acceleration_limits_rad_s2 =
        jointVector(robot, "acceleration_limits_rad_s2", r.acceleration_limits_rad_s2);
    if ((r.acceleration_limits_rad_s2.array() <= 0.0).any()) {
      robot.report("acceleration_limits_rad_s2", "expected 6 positive numbers");
    }
    r.home_q_rad = jointVector(robot, "home_q_rad", r.home_q_rad);
    r.contact_recoveries =
        robot.integer("contact_recoveries", r.contact_recoveries, inRange(0, 100));
    robot.finish();
    if (!sink.error && !std::filesystem::exists(r.urdf_path)) {
      robot.report("urdf", fmt::format("no such file '{}'", r.urdf_path));
    }
  }
  {
    MapReader camera = root.child("camera");
    CameraConfig& c = cfg.camera;
    MapReader in = camera.child("intrinsics");
    auto& k = c.intrinsics;
    k.width_px = in.integer("width_px", k.width_px, positive());
    k.height_px = in.integer("height_px", k.height_px, positive());
    k.fx_px = in.number("fx_px", k.fx_px, positive());
    k.fy_px = in.number("fy_px", k.fy_px, positive());
    k.cx_px = in.number("cx_px", k.width_px / 2.0, inRange(0.0, k.width_px));
    k.cy_px = in.number("cy_px", k.height_px / 2.0, inRange(0.0, k.height_px));
    k.depth_min_m = in.number("depth_min_m", k.depth_min_m, nonNegative());
    k.depth_max_m = in.number("depth_max_m", k.depth_max_m, positive());
    if (k.depth_max_m <= k.depth_min_m) {
      in.report("depth_max_m",
                fmt::format("expected a range above depth_min_m ({} m)", k.depth_min_m));
    }
    in.finish();
    cfg.devices.camera = readCameraDriver(camera, cfg.hardware == HardwareKind::kReal);
    if (camera.has("hand_eye"))
      c.T_F_C = camera.pose("hand_eye", geometry::Pose::Identity());
    else
      camera.raw("hand_eye");
    c.frame_timeout_s = camera.number("frame_timeout_s", c.frame_timeout_s, positive());
    camera.finish();
  }
  {
    MapReader rf = root.child("rf");
    RfConfig& r = cfg.rf;
    cfg.devices.reader = readRfReader(rf, cfg.hardware == HardwareKind::kReal);
    auto antennas = rf.sequence("antennas");
    if (!antennas.empty()) {
      r.antennas.clear();
      for (const auto& [path, node] : antennas) {
        MapReader a(sink, node, path);
        AntennaConfig ac;
        ac.port = a.integer("port", static_cast<int>(r.antennas.size()) + 1, inRange(1, 64));
        ac.T_W_A = a.pose("pose", geometry::Pose::Identity());
        a.finish();
        for (const auto& other : r.antennas) {
          if (other.port == ac.port)
            a.report("port", fmt::format("port {} is used twice", ac.port));
        }
        r.antennas.push_back(ac);
      }
    }
    MapReader ch = rf.child("channels");
    r.first_channel_hz = ch.number("first_hz", r.first_channel_hz, inRange(840e6, 960e6));
    r.channel_spacing_hz = ch.number("spacing_hz", r.channel_spacing_hz, positive());
    r.channel_count = ch.integer("count", r.channel_count, inRange(1, 100));
    ch.finish();
    r.read_cycle_s = rf.number("read_cycle_s", r.read_cycle_s, positive());
    MapReader fix = rf.child("fix");
    r.min_reads = fix.integer("min_reads", r.min_reads, inRange(1, 1000000));
    r.window_s = fix.number("window_s", r.window_s, positive());
    r.confident_sigma_m = fix.number("confident_sigma_m", r.confident_sigma_m, inRange(0.0, 1.0));
    r.max_windows = fix.integer("max_windows", r.max_windows, inRange(1, 20));
    fix.finish();
    if (r.window_s < r.read_cycle_s) {
      fix.report("window_s", fmt::format("must be at least read_cycle_s ({} s), got {} s",
                                         r.read_cycle_s, r.window_s));
    }
    for (const auto& [path, node] : rf.sequence("reference_tags")) {
      MapReader ref(sink, node, path);
      RfConfig::ReferenceTag t;
      t.epc_hex = ref.string("epc", "");
      if (t.epc_hex.size() != 24) {
        ref.report("epc", "expected a 96-bit EPC as 24 hexadecimal characters");
      }
      t.p_W = ref.vec3("p_W", t.p_W);
      ref.finish();
      r.reference_tags.push_back(t);
    }
    r.catalog_path = resolvePath(base_dir, rf.string("catalog", ""));
    rf.finish();
    if (r.antennas.size() < 3) {
      rf.report("antennas", fmt::format("3-D localization needs at least 3 antennas, got {}",
                                        r.antennas.size()));
    }
  }
  {
    MapReader ws = root.child("workspace");
    auto& b = cfg.workspace.bounds_W;
    b.min = ws.vec3("min_W", b.min);
    b.max = ws.vec3("max_W", b.max);
    if (!b.valid()) ws.report("max_W", "expected every coordinate above min_W's");
    cfg.workspace.table_height_m = ws.number("table_height_m", cfg.workspace.table_height_m);
    cfg.workspace.set_aside_nearest =
        ws.choice("set_aside", "nearest", {"nearest", "corner"}) == "nearest";
    for (const auto& [path, node] : ws.sequence("bins")) {
      MapReader bin(sink, node, path);
      BinConfig c;
      c.name = bin.string("name", "");
      c.drop_p_W = bin.vec3("drop_p_W", c.drop_p_W);
      if (c.name.empty()) bin.report("name", "expected the bin's name");
      for (const auto& other : cfg.workspace.bins) {
        if (other.name == c.name) bin.report("name", fmt::format("'{}' names two bins", c.name));
      }
      if (!b.contains(c.drop_p_W)) {
        bin.report("drop_p_W", "expected a point inside the workspace (min_W .. max_W)");
      }
      bin.finish();
      cfg.workspace.bins.push_back(c);
    }
    cfg.workspace.default_bin =
        ws.string("default_bin", cfg.workspace.bins.empty() ? "" : cfg.workspace.bins.front().name);
    if (!cfg.workspace.default_bin.empty() &&
        std::none_of(cfg.workspace.bins.begin(), cfg.workspace.bins.end(),
                     [&](const BinConfig& c) { return c.name == cfg.workspace.default_bin; })) {
      ws.report("default_bin", fmt::format("'{}' is none of the bins listed under bins",
                                           cfg.workspace.default_bin));
    }
    if (ws.has("set_aside_p_W")) {
      const geometry::Vec3 p = ws.vec3("set_aside_p_W", geometry::Vec3::Zero());
      if (!b.contains(p) || std::abs(p.z() - cfg.workspace.table_height_m) > 0.05) {
        ws.report("set_aside_p_W",
                  "expected a point on the table (within 5 cm of table_height_m) inside the "
                  "workspace");
      }
      cfg.workspace.set_aside_p_W = p;
    }
    ws.finish();
  }
  {
    MapReader en = root.child("engine");
    EngineSettings& e = cfg.engine;
    const auto number = [&](const char* key, std::optional<double>& out, double lo, double hi) {
      if (en.has(key)) out = en.number(key, 0.0, inRange(lo, hi));
    };
    const auto integer = [&](const char* key, std::optional<int>& out, int lo, int hi) {
      if (en.has(key)) out = en.integer(key, 0, inRange(lo, hi));
    };
    number("velocity_fraction", e.velocity_fraction, 0.01, 1.0);
    number("approach_height_m", e.approach_height_m, 0.05, 0.3);
    number("lift_height_m", e.lift_height_m, 0.1, 0.8);
    number("carry_height_m", e.carry_height_m, 0.1, 1.0);
    number("grasp_view_height_m", e.grasp_view_height_m, 0.0, 1.0);
    if (e.grasp_view_height_m && *e.grasp_view_height_m > 0.0 && *e.grasp_view_height_m < 0.3) {
      en.report("grasp_view_height_m",
                fmt::format("expected 0 (no grasp view) or a height in [0.3, 1] m, got {}",
                            *e.grasp_view_height_m));
    }
    number("grasp_site_view_m", e.grasp_site_view_m, 0.0, 1.0);
    integer("max_servo_steps", e.max_servo_steps, 1, 1000);
    integer("servo_waypoints_per_plan", e.servo_waypoints_per_plan, 0, 50);
    number("grip_force_n", e.grip_force_n, 20.0, 235.0);
    number("grip_speed_m_s", e.grip_speed_m_s, 0.02, 0.15);
    en.finish();
  }
  {
    MapReader pl = root.child("plugins");
    // Left out: the plugins and weights installed with the binaries (or built beside them).
    const InstallLayout& layout = installLayout();
    cfg.plugins.dir = resolvePath(base_dir, pl.string("dir", layout.plugin_dir.string()));
    cfg.plugins.data_dir =
        resolvePath(base_dir, pl.string("data_dir", layout.weights_dir.string()));
    cfg.plugins.call_budget_s =
        pl.number("call_budget_s", cfg.plugins.call_budget_s, inRange(0.05, 3600.0));
    for (auto [key, slot] : {std::pair{"planner", &cfg.plugins.planner},
                             std::pair{"grasp_policy", &cfg.plugins.grasp_policy}}) {
      MapReader s = pl.child(key);
      slot->name = s.string("name", slot->name);
      if (slot->name.empty()) s.report("name", "expected a plugin name");
      slot->params_yaml = stringOfNode(s.raw("params"));
      s.finish();
    }
    pl.finish();
  }
  {
    MapReader api = root.child("api");
    cfg.api.listen = api.string("listen", cfg.api.listen);
    if (cfg.api.listen.rfind(':') == std::string::npos) {
      api.report("listen", fmt::format("expected HOST:PORT, got '{}'", cfg.api.listen));
    }
    cfg.api.unix_socket = api.string("unix_socket", cfg.api.unix_socket);
    cfg.api.browser_guard = api.boolean("browser_guard", cfg.api.browser_guard);
    for (const auto& [path, node] : api.sequence("allowed_hosts")) {
      if (!node.IsScalar() || node.Scalar().empty()) {
        api.report("allowed_hosts", fmt::format("{}: expected a host name", path));
        continue;
      }
      cfg.api.allowed_hosts.push_back(node.Scalar());
    }
    {
      MapReader lim = api.child("limits");
      ApiLimits& l = cfg.api.limits;
      l.max_connections = lim.integer("max_connections", l.max_connections, inRange(4, 100000));
      l.max_event_subscribers =
          lim.integer("max_event_subscribers", l.max_event_subscribers, inRange(1, 10000));
      l.header_timeout_s =
          lim.number("header_timeout_s", l.header_timeout_s, inRange(0.05, 3600.0));
      l.body_timeout_s = lim.number("body_timeout_s", l.body_timeout_s, inRange(0.05, 3600.0));
      l.idle_timeout_s = lim.number("idle_timeout_s", l.idle_timeout_s, inRange(0.05, 86400.0));
      l.max_header_bytes =
          lim.integer("max_header_bytes", l.max_header_bytes, inRange(1024, 1 << 20));
      l.max_body_bytes = lim.integer("max_body_bytes", l.max_body_bytes, inRange(1024, 1 << 28));
      l.subscriber_queue_events =
          lim.integer("subscriber_queue_events", l.subscriber_queue_events, inRange(16, 1000000));
      l.max_queued_tasks = lim.integer("max_queued_tasks", l.max_queued_tasks, inRange(1, 1000000));
      lim.finish();
    }
    {
      MapReader ret = api.child("retention");
      RetentionConfig& r = cfg.api.retention;
      r.events_s = ret.number("events_s", r.events_s, inRange(60.0, 3.2e8));
      r.idempotency_keys_s =
          ret.number("idempotency_keys_s", r.idempotency_keys_s, inRange(60.0, 3.2e8));
      r.max_events = ret.integer("max_events", r.max_events, inRange(1000, 1000000000));
      r.prune_period_s = ret.number("prune_period_s", r.prune_period_s, inRange(1.0, 86400.0));
      ret.finish();
    }
    api.finish();
  }
  {
    MapReader dds = root.child("dds");
    DdsConfig& d = cfg.dds;
    d.enabled = dds.boolean("enabled", d.enabled);
    d.domain_id = dds.integer("domain_id", d.domain_id, inRange(0, 232));
    d.cell_id = dds.string("cell_id", cfg.name);
    if (d.cell_id.empty()) dds.report("cell_id", "expected a non-empty id (default: cell.name)");
    d.localhost_only = dds.boolean("localhost_only", d.localhost_only);
    d.cell_state_period_s =
        dds.number("cell_state_period_s", d.cell_state_period_s, inRange(0.05, 3600.0));
    d.joint_state_period_s =
        dds.number("joint_state_period_s", d.joint_state_period_s, inRange(0.01, 60.0));
    d.required = dds.boolean("required", d.required);
    dds.finish();
  }
  {
    MapReader sim = root.child("sim");
    cfg.scenario_path = resolvePath(base_dir, sim.string("scenario", ""));
    cfg.sim_seed = static_cast<std::uint64_t>(sim.integer("seed", 1, nonNegative()));
    cfg.sim_occluders = sim.integer("occluders", cfg.sim_occluders, inRange(0, 5));
    cfg.sim_world = sim.choice("world", "ideal", {"ideal", "independent"}) == "independent"
                        ? CellConfig::SimWorld::kIndependent
                        : CellConfig::SimWorld::kIdeal;
    const bool independent = cfg.sim_world == CellConfig::SimWorld::kIndependent;
    cfg.sim_independent_rf = sim.choice("rf", independent ? "independent" : "ideal",
                                        {"ideal", "independent"}) == "independent";
    cfg.sim_friction_grip =
        sim.choice("grip", independent ? "friction" : "weld", {"weld", "friction"}) == "friction";
    cfg.sim_independent_sensors = sim.choice("sensors", independent ? "independent" : "ideal",
                                             {"ideal", "independent"}) == "independent";
    {
      MapReader f = sim.child("faults");
      CellConfig::SimFaults& sf = cfg.sim_faults;
      sf.camera_after_frames =
          f.integer("camera_after_frames", sf.camera_after_frames, inRange(-1, 1e9));
      sf.reader_after_cycles =
          f.integer("reader_after_cycles", sf.reader_after_cycles, inRange(-1, 1e9));
      sf.reader_silent = f.choice("reader", "disconnect", {"disconnect", "silent"}) == "silent";
      sf.gripper_after_closes =
          f.integer("gripper_after_closes", sf.gripper_after_closes, inRange(-1, 1e9));
      f.finish();
    }
    sim.finish();
  }
  cfg.calibration_path = resolvePath(base_dir, root.string("calibration", ""));
  root.finish();
  if (sink.error) return std::unexpected(*sink.error);
  if (!cfg.calibration_path.empty()) {
    auto cal = loadCalibrationFile(cfg.calibration_path);
    if (!cal) return std::unexpected(cal.error().withContext(source_name + ": calibration"));
    if (cal->hand_eye) cfg.camera.T_F_C = cal->hand_eye->T_F_C;
    cfg.rf.calibration = cal->rf;
    if (cal->rf) {
      for (const auto& a : cfg.rf.antennas) {
        if (!cal->rf->phase_offset_rad.contains(a.port)) {
          return fail(ErrorCode::kInvalidArgument,
                      fmt::format("{}: rf.phase_offsets_rad: no offset for antenna port {} of the "
                                  "cell config; calibrate again (rfgrasp-calibrate rf)",
                                  cfg.calibration_path, a.port));
        }
      }
    }
  }
  return cfg;
}

Expected<CellConfig> loadCellConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(ErrorCode::kNotFound, fmt::format("{}: cannot open the cell config", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parseCellConfig(ss.str(), path, dir.empty() ? "." : dir);
}

}  // namespace rfgrasp::config
