#pragma once
// The cell configuration: one YAML file per cell (configs/cells/*.yaml) loaded into plain structs
// with defaults and validated once. Every error names the file, the key and what is expected.

#include <optional>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/config/calibration_file.hpp"
#include "core/config/device_config.hpp"
#include "core/geometry/joints.hpp"
#include "core/geometry/pose.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::config {

enum class HardwareKind { kSimulated, kReal };

struct RobotConfig {
  std::string urdf_path;  ///< resolved against the config file's folder
  std::string base_link = "base_link";
  std::string flange_link = "tool0";
  std::string tcp_link = "tcp";
  std::string camera_link = "camera_color_optical_frame";
  geometry::Pose T_W_B = geometry::Pose::Identity();  ///< arm base in the world
  JointVector acceleration_limits_rad_s2 = JointVector::Constant(8.0);
  JointVector home_q_rad = JointVector::Zero();  ///< where tasks start and end
  /// Protective stops per task that the arm backs out of and the task goes on from (the
  /// engine's contact_recoveries); 0: each one ends the task as a cell fault.
  int contact_recoveries = 2;
};

struct CameraConfig {
  hw::CameraIntrinsics intrinsics;
  /// Calibrated flange-to-optical-frame transform; empty = the URDF's camera frame.
  std::optional<geometry::Pose> T_F_C;
  double frame_timeout_s = 1.0;
};

struct AntennaConfig {
  int port = 0;
  geometry::Pose T_W_A = geometry::Pose::Identity();
};

struct RfConfig {
  std::vector<AntennaConfig> antennas;
  double first_channel_hz = 902.75e6;
  double channel_spacing_hz = 500e3;
  int channel_count = 50;
  double read_cycle_s = 0.5;
  /// A tag's fix: reads of it that make one read window, and the longest window (none within
  /// it: the tag is not in the cell). A fix whose rms sigma is above `confident_sigma_m` gets
  /// another window, located with the ones before, up to `max_windows`.
  int min_reads = 1200;
  double window_s = 8.0;
  double confident_sigma_m = 0.005;
  int max_windows = 3;
  /// Tags at known places, read at start-up to calibrate the antennas' phase offsets and the
  /// table's reflection (references at several heights make the reflection observable).
  struct ReferenceTag {
    std::string epc_hex;
    geometry::Vec3 p_W = geometry::Vec3::Zero();
  };
  std::vector<ReferenceTag> reference_tags;
  /// The antennas' offsets as `rfgrasp-calibrate rf` measured them (the calibration file's `rf`);
  /// set, start-up uses them and reads no reference tag.
  std::optional<RfCalibration> calibration;
  /// EPC/GTIN class catalog file (resolved against the config's folder); empty = none.
  std::string catalog_path;
};

/// One of the cell's bins: where the tcp lets go of what it drops into it.
struct BinConfig {
  std::string name;
  geometry::Vec3 drop_p_W = geometry::Vec3::Zero();  ///< above the bin, clear of its rim
};

struct WorkspaceConfig {
  geometry::Aabb bounds_W{{0.25, -0.6, 0.0}, {1.05, 0.6, 0.4}};  ///< above the table
  double table_height_m = 0.0;
  /// The cell's bins (`bins: [{name, drop_p_W}]`, names unique, drop points inside bounds_W).
  /// Empty: a simulated cell takes its scene's bins; a real cell has none.
  std::vector<BinConfig> bins;
  std::string default_bin;  ///< where a task that names none goes (default: the first bin)
  /// The configured set-aside place (`set_aside_p_W`, on the table inside bounds_W, which the
  /// cell keeps clear); empty: the workspace's corner at its least x and greatest y, 10 cm in.
  std::optional<geometry::Vec3> set_aside_p_W;
  /// Where items that are not the target are put down: on the seen free spot nearest the grasp
  /// (true: `set_aside: nearest`), or (`set_aside: corner`) in the workspace's corner at its
  /// least x and greatest y, which the cell keeps clear, and where that is not free, on the
  /// free spot nearest it.
  bool set_aside_nearest = true;
};

/// The engine's motion and grasp settings a cell may change (`engine:`); each one unset keeps
/// the engine's default (engine::EngineConfig, core/engine/mechanical_search.hpp).
struct EngineSettings {
  std::optional<double> velocity_fraction;      ///< of the joint velocity limits, (0, 1]
  std::optional<double> approach_height_m;      ///< pre-grasp height above the grasp, [0.05, 0.3]
  std::optional<double> lift_height_m;          ///< tcp height after a grasp, [0.1, 0.8]
  std::optional<double> carry_height_m;         ///< tcp height while carrying, [0.1, 1.0]
  std::optional<double> grasp_view_height_m;    ///< 0 (none) or [0.3, 1.0] above the table
  std::optional<double> grasp_site_view_m;      ///< [0, 1]; 0: never
  std::optional<int> max_servo_steps;           ///< replans per exploration, [1, 1000]
  std::optional<int> servo_waypoints_per_plan;  ///< [0, 50]; 0: the whole plan
  std::optional<double> grip_force_n;           ///< the 2F-85's range, [20, 235] N
  std::optional<double> grip_speed_m_s;         ///< the 2F-85's range, [0.02, 0.15] m/s
};

struct PluginSlotConfig {
  std::string name;         ///< e.g. "planner_rf_gbsp"; the file is <dir>/lib<name>.so
  std::string params_yaml;  ///< the slot's `params` mapping, as YAML text for the plugin
};

struct PluginsConfig {
  std::string dir;       ///< resolved against the config's folder; may be overridden at start-up
  std::string data_dir;  ///< where grasp policies find their weights (resolved likewise)
  PluginSlotConfig planner{"planner_rf_gbsp", "{}"};
  PluginSlotConfig grasp_policy{"grasp_rf_dqn", "{}"};
  /// The longest one plan() or decide() call may take; past it the call fails, the task with
  /// it, and the slot is unhealthy until a reload.
  double call_budget_s = 30.0;
};

/// What one client may hold of the daemon. Past a limit a request is refused with a status that
/// says which (503, 431, 429, 408), never queued without bound.
struct ApiLimits {
  int max_connections = 256;           ///< open connections (TCP and Unix); past it: 503 and close
  int max_event_subscribers = 64;      ///< open GET /v1/events streams; past it: 503
  double header_timeout_s = 10.0;      ///< from a request's first byte to its last header byte
  double body_timeout_s = 30.0;        ///< to read a request's body
  double idle_timeout_s = 60.0;        ///< a kept-alive connection with no request is closed
  int max_header_bytes = 16384;        ///< the request line and headers together; past it: 431
  int max_body_bytes = 1 << 20;        ///< past it: 413
  int subscriber_queue_events = 4096;  ///< a stream this far behind is closed (resume by id)
  int max_queued_tasks = 1000;         ///< queued tasks; past it POST /v1/tasks answers 429
};

/// How long the journal keeps what is no longer live.
struct RetentionConfig {
  double events_s = 7 * 86400.0;        ///< events of finished tasks and of the cell
  double idempotency_keys_s = 86400.0;  ///< a key can be reused for a new task after this
  int max_events = 1000000;             ///< the oldest events beyond this many are pruned
  double prune_period_s = 600.0;        ///< how often the daemon prunes
};

struct ApiConfig {
  std::string listen = "127.0.0.1:8080";
  std::string unix_socket;  ///< empty = none
  /// Host / Origin / Content-Type checks against browsers (CSRF, DNS rebinding). Always on
  /// when the API runs open (no --auth); with --auth this switch keeps them.
  bool browser_guard = true;
  /// Host names accepted besides the listen address, localhost and loopback addresses.
  std::vector<std::string> allowed_hosts;
  ApiLimits limits;
  RetentionConfig retention;
};

/// The daemon's DDS publishing (api/dds; topics, types and QoS in the README's DDS section).
/// The defaults keep DDS on this host (loopback only), so it needs no network and reaches no
/// one else until `localhost_only: false`.
struct DdsConfig {
  bool enabled = true;
  int domain_id = 0;                 ///< 0..232, as ROS_DOMAIN_ID
  std::string cell_id;               ///< names this cell among a fleet's; defaults to cell.name
  bool localhost_only = true;        ///< false: every interface, multicast discovery
  double cell_state_period_s = 1.0;  ///< cell_state is also published on every change
  /// rt/joint_states and rt/tf (the arm, as ROS 2 tools read it) are sampled this often.
  double joint_state_period_s = 0.1;
  /// false: when DDS cannot start the daemon logs why and serves without it; true: it exits.
  bool required = false;
};

struct CellConfig {
  std::string source_path;  ///< the file this was loaded from
  std::string name = "cell";
  HardwareKind hardware = HardwareKind::kSimulated;
  DeviceConfig devices;  ///< the real arm and gripper, and their emulators
  RobotConfig robot;
  CameraConfig camera;
  RfConfig rf;
  WorkspaceConfig workspace;
  EngineSettings engine;
  PluginsConfig plugins;
  ApiConfig api;
  DdsConfig dds;
  /// The calibration file (`calibration:`, resolved against the config's folder; empty: none).
  /// Its hand_eye replaces camera.hand_eye, its rf fills rf.calibration.
  std::string calibration_path;
  std::string scenario_path;  ///< simulated cell only: the scene to load (empty = generated)
  int sim_occluders = 2;      ///< generated scene: M large occluders (0..5)
  std::uint64_t sim_seed = 1;
  /// Simulated cell only: which physics it runs (sim.world). ideal: the RF channel is the
  /// localizer's own model and a grasp holds what both fingers touch (tests with exact
  /// answers); independent: RF from published propagation physics (sim/rf's
  /// IndependentRfChannel) and grasps held by friction, for evaluation.
  /// sim.rf, sim.grip and sim.sensors take the independent world apart (each defaults to
  /// sim.world's), to tell which of them a result owes to.
  enum class SimWorld { kIdeal, kIndependent };
  SimWorld sim_world = SimWorld::kIdeal;
  bool sim_independent_rf = false;  ///< sim.rf: ideal | independent
  bool sim_friction_grip = false;   ///< sim.grip: weld | friction
  /// sim.sensors: ideal | independent. ideal: the camera, arm and antennas are exactly where
  /// the config and the URDF say and depth is the renderer's ideal model; independent: stereo
  /// depth noise and holes (sim/render's depth_artifacts.hpp), and a hand-eye, joint-encoder
  /// and antenna-pose error drawn once from sim.seed (sim/drivers' calibration_errors.hpp).
  bool sim_independent_sensors = false;
  /// Simulated cell only: device faults injected after so many uses (-1: never), counted from
  /// when the cell starts serving, so that a client's handling of a hardware fault can be tried
  /// on the simulated cell (sim.faults).
  struct SimFaults {
    int camera_after_frames = -1;  ///< then the camera delivers no frame
    int reader_after_cycles = -1;  ///< then the reader fails (disconnect) or reads nothing (silent)
    bool reader_silent = false;
    int gripper_after_closes = -1;  ///< then the gripper reports a device fault
  } sim_faults;
};

/// Loads and validates a cell config file. Relative paths inside are resolved against the
/// file's folder.
Expected<CellConfig> loadCellConfig(const std::string& path);
/// Same from YAML text; `source_name` names it in errors and `base_dir` resolves paths.
Expected<CellConfig> parseCellConfig(const std::string& yaml_text, const std::string& source_name,
                                     const std::string& base_dir);

const char* toString(HardwareKind kind);

}  // namespace rfgrasp::config
