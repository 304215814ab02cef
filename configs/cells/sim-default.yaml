# The simulated cell: what rfgraspd runs when no other config is given.
# Paths are relative to this file. Units: metres, radians, seconds, hertz.
cell:
  name: sim-default
  hardware: sim            # sim | real

robot:
  # urdf: FILE   # default: the installed robot (share/rfgrasp/robots; configs/robots here)
  base_pose: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  # UR5e: the controller's default joint acceleration limit is about 8 rad/s^2 (460 deg/s^2).
  acceleration_limits_rad_s2: [8.0, 8.0, 8.0, 8.0, 8.0, 8.0]
  # Facing the table (+x), the camera 0.5 m above it looking straight down at x = 0.72 m.
  home_q_rad: [3.14159, -1.2, 1.0, -1.37, -1.57, 0.0]
  # Protective stops per task that the arm backs out of (the way it came) and the task goes on
  # from; never an e-stop. 0: each one ends the task as a cell fault.
  contact_recoveries: 2

camera:
  intrinsics:                # RealSense D415 colour stream at 640x480
    width_px: 640
    height_px: 480
    fx_px: 615.0
    fy_px: 615.0
    cx_px: 320.0
    cy_px: 240.0
    depth_min_m: 0.16
    depth_max_m: 3.0
  frame_timeout_s: 1.0
  # hand_eye: {xyz: [0.0, -0.08, 0.03], rpy: [...]}   # calibrated flange->optical; default: URDF

rf:
  # Four antennas around the table facing its centre: ports 1 and 4 16 cm below the robot base
  # (the paper's height), ports 2 and 3 on 25 cm masts (so that tag heights are observable).
  # Omit `antennas` to use exactly this default; list {port, pose: {xyz, rpy}} to override.
  channels: {first_hz: 902.75e6, spacing_hz: 500.0e3, count: 50}
  read_cycle_s: 0.5
  # A fix: 1200 reads of the tag make a window (at most 8 s; none: not in the cell); a fix whose
  # rms sigma is above 5 mm reads another window and locates with all of them, up to 3.
  fix: {min_reads: 1200, window_s: 8.0, confident_sigma_m: 0.005, max_windows: 3}
  # Tags at known places (one on the table, two on posts) read at start-up calibrate the
  # antennas' phase offsets and the table's reflection; the simulated installer then removes them.
  reference_tags:
    - {epc: "E28011700000020000000001", p_W: [0.30, -0.55, 0.0]}
    - {epc: "E28011700000020000000002", p_W: [0.95, 0.45, 0.12]}
    - {epc: "E28011700000020000000003", p_W: [0.55, 0.15, 0.22]}

workspace:
  min_W: [0.25, -0.6, 0.0]
  max_W: [1.05, 0.6, 0.4]
  table_height_m: 0.0
  # Items lifted that are not the target: put down on the seen free spot nearest the grasp, at
  # least 25 cm from the target (nearest), or in the corner the cell keeps clear, at min x and
  # max y (corner).
  set_aside: nearest
  # The corner place the cell keeps clear (default: 10 cm in from min x and max y):
  # set_aside_p_W: [0.35, 0.5, 0.0]
  # The cell's bins and where the tcp lets go over each; a simulated cell that lists none takes
  # its scene's (the drop point 12 cm over each bin's rim). A real cell lists its own:
  # bins:
  #   - {name: place_bin, drop_p_W: [0.38, -0.44, 0.27]}
  # default_bin: place_bin   # where a task that names no bin goes (default: the first)

# The engine's motion and grasp settings (core/engine/mechanical_search.hpp's EngineConfig); a
# key left out keeps the engine's default, as here:
# engine:
#   velocity_fraction: 0.5         # of the joint velocity limits, for point-to-point moves
#   approach_height_m: 0.12        # pre-grasp height above the grasp point
#   lift_height_m: 0.25            # tcp height after a grasp
#   carry_height_m: 0.45           # tcp height while carrying (lower where the arm cannot reach)
#   grasp_view_height_m: 0.6       # the camera above the table before a grasp decision; 0: none
#   grasp_site_view_m: 0.15        # a grasp this far off the view is looked at first; 0: never
#   max_servo_steps: 40            # replans per exploration before grasping anyway
#   servo_waypoints_per_plan: 1    # waypoints executed per replan; 0: the whole plan
#   grip_force_n: 60               # the 2F-85: 20..235 N
#   grip_speed_m_s: 0.1            # the 2F-85: 0.02..0.15 m/s

plugins:
  # dir: FOLDER   # default: the installed plugins (lib/rfgrasp/plugins; the build's plugins/)
  # data_dir: FOLDER   # the grasp weights; default: share/rfgrasp/weights (the repo's)
  call_budget_s: 30          # one plan() / decide() call; past it the slot is unhealthy
  planner:
    name: planner_rf_gbsp
    params: {horizon: 5}
  grasp_policy:
    name: grasp_rf_dqn
    params: {}

api:
  listen: 127.0.0.1:8080     # without --auth only loopback is served
  unix_socket: ""
  browser_guard: true        # Host / Origin / Content-Type checks (always on without --auth)
  allowed_hosts: []          # Host names clients use besides the listen address and localhost
  # What one client may hold of the daemon (the defaults); past a limit: 503, 431, 408, 413, 429.
  limits: {max_connections: 256, max_event_subscribers: 64, header_timeout_s: 10,
           body_timeout_s: 30, idle_timeout_s: 60, max_header_bytes: 16384,
           max_body_bytes: 1048576, subscriber_queue_events: 4096, max_queued_tasks: 1000}
  # How long the journal keeps finished tasks' events and idempotency keys (Stripe keeps keys 24 h).
  retention: {events_s: 604800, idempotency_keys_s: 86400, max_events: 1000000,
              prune_period_s: 600}

dds:                         # task events, cell state and tags on DDS (README: "DDS")
  enabled: true
  domain_id: 0               # as ROS_DOMAIN_ID
  cell_id: sim-default       # names this cell in a fleet; default: cell.name
  localhost_only: true       # loopback only (no network needed); false: every interface
  cell_state_period_s: 1.0   # cell_state also goes out on every change
  joint_state_period_s: 0.1  # rt/joint_states and rt/tf (ROS 2's names and types)
  required: false            # false: if DDS cannot start, log it and serve anyway

sim:
  scenario: ""               # empty: a generated scene (seeded)
  seed: 1
  occluders: 2               # generated scene: large occluders (0..5)
  # ideal: RF is the localizer's own model, grasps hold what both fingers touch; independent:
  # RF from published propagation physics (multipath, the arm's shadow, polarisation, cable
  # delay, Gen2 read sharing) and grasps held by friction (sim/rf, sim/world READMEs).
  world: ideal
  # rf: ideal | independent      # each of the two apart (default: world's)
  # grip: weld | friction
  # sensors: ideal | independent # depth noise and holes, hand-eye/encoder/antenna pose errors
  # Device faults on cue, counted once the cell serves (-1: never), to try fault handling:
  # faults: {camera_after_frames: -1, reader_after_cycles: -1, reader: disconnect,
  #          gripper_after_closes: -1}
