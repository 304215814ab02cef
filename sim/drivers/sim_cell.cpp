#include "sim/drivers/sim_cell.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <mutex>

#include "core/rf/epc.hpp"
#include "sim/rf/rf_channel.hpp"

namespace rfgrasp::sim {

config::CellConfig withSceneBins(config::CellConfig cell, const Scene& scene) {
  if (!cell.workspace.bins.empty()) return cell;
  for (const auto& bin : scene.place_bins) {
    cell.workspace.bins.push_back(
        {bin.name, bin.T_W_O * geometry::Vec3(0, 0, bin.size_m.z() + 0.12)});
  }
  if (!cell.workspace.bins.empty()) cell.workspace.default_bin = cell.workspace.bins.front().name;
  return cell;
}

SimCellOptions simCellOptions(const config::CellConfig& cell) {
  SimCellOptions o;
  o.intrinsics = cell.camera.intrinsics;
  o.seed = cell.sim_seed;
  o.faults = cell.sim_faults;
  o.rf.seed = cell.sim_seed;
  o.rf.first_channel_hz = cell.rf.first_channel_hz;
  o.rf.channel_spacing_hz = cell.rf.channel_spacing_hz;
  o.rf.channel_count = cell.rf.channel_count;
  for (const auto& r : cell.rf.reference_tags) o.reference_tags.emplace_back(r.epc_hex, r.p_W);
  o.rf.antennas.clear();
  for (const auto& a : cell.rf.antennas) {
    SimAntenna sa;
    sa.port = a.port;
    sa.T_W_A = a.T_W_A;
    // Cable and port phases of a real installation: unknown to the localizer until calibrated.
    sa.phase_offset_rad = std::fmod(1.37 * a.port + 0.41 * static_cast<double>(cell.sim_seed % 97),
                                    2.0 * geometry::kPi);
    o.rf.antennas.push_back(sa);
  }
  o.world.friction_grip = cell.sim_friction_grip;
  if (cell.sim_independent_rf) {
    o.independent_rf_world = true;
    IndependentRfConfig& ind = o.independent_rf;
    ind.seed = cell.sim_seed;
    ind.first_channel_hz = cell.rf.first_channel_hz;
    ind.channel_spacing_hz = cell.rf.channel_spacing_hz;
    ind.channel_count = cell.rf.channel_count;
    ind.antennas.clear();
    std::mt19937_64 rng(cell.sim_seed * 7919 + 17);
    std::uniform_real_distribution<double> cable_m(2.0, 6.0), phase(0.0, 2.0 * geometry::kPi);
    for (const auto& a : cell.rf.antennas) {
      // An installation's cables and ports, unknown to the localizer until calibrated.
      IndependentAntenna ia;
      ia.port = a.port;
      ia.T_W_A = a.T_W_A;
      ia.cable_length_m = cable_m(rng);
      ia.port_phase_rad = phase(rng);
      ind.antennas.push_back(ia);
    }
  }
  if (cell.sim_independent_sensors) {
    o.render.stereo_noise.enabled = true;
    o.render.depth_holes.enabled = true;
    std::vector<int> ports;
    for (const auto& a : cell.rf.antennas) ports.push_back(a.port);
    o.calibration_errors = drawCalibrationErrors(cell.sim_seed, ports);
  }
  return o;
}

namespace {

std::map<std::string, std::int32_t> labelMap(const Scene& scene) {
  std::map<std::string, std::int32_t> m;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    m[scene.objects[i].name] = labels::kObjectBase + static_cast<std::int32_t>(i);
  }
  for (std::size_t i = 0; i < scene.occluders.size(); ++i) {
    m[scene.occluders[i].name] = labels::kOccluderBase + static_cast<std::int32_t>(i);
  }
  for (std::size_t i = 0; i < scene.place_bins.size(); ++i) {
    m[scene.place_bins[i].name] = labels::kPlaceBinBase + static_cast<std::int32_t>(i);
  }
  for (std::size_t i = 0; i < scene.covers.size(); ++i) {
    m[scene.covers[i].name] = labels::kCoverBase + static_cast<std::int32_t>(i);
  }
  return m;
}

// Corners of a shape's local bounding box placed at T.
std::array<Vec3, 8> corners(const Shape& shape, const Pose& T) {
  const Vec3 h = localHalfExtents(shape);
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i) {
    c[i] = T * Vec3((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
  }
  return c;
}

}  // namespace

std::vector<RenderPrimitive> worldPrimitives(const World& world) {
  const auto labels_by_group = labelMap(world.scene());
  std::vector<RenderPrimitive> out;
  int finger = 0;
  for (const auto& b : world.bodies()) {
    std::int32_t label = labels::kNothing;
    switch (b.kind) {
      case BodyKind::kArmLink:
        continue;
      case BodyKind::kFinger:
        label = labels::kExtraBase + finger++;
        break;
      case BodyKind::kTable:
        label = b.name == "floor" ? labels::kFloor : labels::kTable;
        break;
      default: {
        auto it = labels_by_group.find(b.group);
        label = it == labels_by_group.end() ? labels::kNothing : it->second;
      }
    }
    out.push_back({b.shape, b.T_W_B, b.color, label, b.material});
  }
  return out;
}

std::vector<RfOccluder> worldRfOccluders(const World& world) {
  struct Group {
    std::vector<std::array<Vec3, 8>> boxes;
    double yaw = 0.0;
    Material material = Material::kCardboard;
    bool cover = false;
  };
  std::map<std::string, Group> groups;
  for (const auto& b : world.bodies()) {
    if (b.kind != BodyKind::kOccluder && b.kind != BodyKind::kBin &&
        b.kind != BodyKind::kCoverTile) {
      continue;
    }
    auto [it, fresh] = groups.try_emplace(b.group);
    if (fresh) {
      const Vec3 x = b.T_W_B.linear().col(0);
      it->second.yaw = std::atan2(x.y(), x.x());
      it->second.material = b.material;
      it->second.cover = b.kind == BodyKind::kCoverTile;
    }
    it->second.boxes.push_back(corners(b.shape, b.T_W_B));
  }
  std::vector<RfOccluder> out;
  const double table_z = 0.0;
  for (const auto& [name, g] : groups) {
    // One shell per group, in the group's yaw frame: a tag inside an open box or under a cover
    // is behind exactly one of its surfaces.
    const Eigen::Matrix3d R = Eigen::AngleAxisd(g.yaw, Vec3::UnitZ()).toRotationMatrix();
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (const auto& box : g.boxes) {
      for (const Vec3& c : box) {
        const Vec3 l = R.transpose() * c;
        lo = lo.cwiseMin(l);
        hi = hi.cwiseMax(l);
      }
    }
    if (g.cover) lo.z() = std::min(lo.z(), table_z);
    RfOccluder o;
    o.T_W_O = Pose::Identity();
    o.T_W_O.linear() = R;
    o.T_W_O.translation() = R * (0.5 * (lo + hi));
    o.half_extents_m = 0.5 * (hi - lo);
    o.material = g.material;
    out.push_back(o);
  }
  return out;
}

// The arm's links and the gripper as the independent RF world sees them: metal boxes, and
// capsules for the round links.
std::vector<RfBody> robotRfBodies(const World& world) {
  std::vector<RfBody> out;
  for (const auto& b : world.bodies()) {
    if (b.kind != BodyKind::kArmLink && b.kind != BodyKind::kFinger) continue;
    RfBody r;
    r.name = b.name;
    r.T_W_B = b.T_W_B;
    if (const auto* box = std::get_if<Box>(&b.shape)) {
      r.shape = RfBody::Shape::kBox;
      r.half_extents_m = 0.5 * box->size_m;
    } else if (const auto* cyl = std::get_if<Cylinder>(&b.shape)) {
      r.shape = RfBody::Shape::kCapsule;
      r.radius_m = cyl->radius_m;
      r.half_length_m = 0.5 * cyl->height_m;
    } else if (const auto* cap = std::get_if<Capsule>(&b.shape)) {
      r.shape = RfBody::Shape::kCapsule;
      r.radius_m = cap->radius_m;
      r.half_length_m = 0.5 * cap->length_m;
    } else if (const auto* sph = std::get_if<Sphere>(&b.shape)) {
      r.shape = RfBody::Shape::kCapsule;
      r.radius_m = sph->radius_m;
      r.half_length_m = 0.0;
    }
    out.push_back(r);
  }
  return out;
}

struct SimCell::State {
  mutable std::mutex mutex;
  std::unique_ptr<World> world;
  std::optional<Renderer> renderer;
  std::unique_ptr<SimRfWorld> rf;
  SimCellOptions options;
  std::mt19937_64 rng;
  std::atomic<bool> halt{false};
  bool camera_failed = false;
  bool reader_failed = false;
  std::optional<std::string> gripper_fault;
  bool reader_silent = false;
  // Uses counted toward options.faults since startFaultPlan(); empty: not counting.
  std::optional<int> frames, cycles, closes;
  // One more use of a device: whether its planned fault starts now.
  static bool due(std::optional<int>& used, int after) {
    if (!used || after < 0) return false;
    return (*used)++ >= after;
  }
  std::unique_ptr<hw::Arm> arm;
  std::unique_ptr<hw::Gripper> gripper;
  std::unique_ptr<hw::Camera> camera;
  std::unique_ptr<hw::RfReader> reader;
  // With calibration errors: the antennas as configured, which the reader reports while the
  // channel has them at their true poses. Empty: the channel's own.
  std::vector<hw::AntennaInfo> reported_antennas;

  // The joint state the encoders report for the arm's true one.
  [[nodiscard]] hw::JointState reported(hw::JointState st) const {
    if (options.calibration_errors) st.q += options.calibration_errors->encoder_offset_rad;
    return st;
  }
  // Where the arm stands when commanded to q.
  [[nodiscard]] JointVector standing(const JointVector& q_commanded) const {
    if (!options.calibration_errors) return q_commanded;
    return q_commanded - options.calibration_errors->encoder_offset_rad;
  }

  // Moves the channel's tags to where the world has them and refreshes the occluders.
  Expected<void> syncRf() {
    for (const auto& t : world->tags()) {
      auto epc = rf::parseEpcHex(t.epc_hex);
      if (!epc) return std::unexpected(epc.error());
      SimTag tag;
      tag.epc = *epc;
      tag.T_W_T = t.T_W_T;
      rf->setTag(tag);
    }
    rf->setOccluders(worldRfOccluders(*world));
    rf->setRobotGeometry(robotRfBodies(*world));
    return {};
  }
};

class SimCell::SimArm final : public hw::Arm {
 public:
  explicit SimArm(State& s) : s_(s) {}
  Expected<hw::JointState> jointState() override {
    std::lock_guard lock(s_.mutex);
    return s_.reported(s_.world->armState());
  }
  Expected<hw::ExecutionResult> execute(const hw::JointTrajectory& trajectory,
                                        const std::atomic<bool>* cancel) override {
    std::lock_guard lock(s_.mutex);
    s_.halt = false;
    hw::JointTrajectory standing = trajectory;
    for (auto& p : standing.points) p.q = s_.standing(p.q);
    auto result = s_.world->followTrajectory(standing, cancel, &s_.halt);
    if (result) result->final_state = s_.reported(result->final_state);
    return result;
  }
  void stop() override { s_.halt = true; }
  [[nodiscard]] hw::Fault fault() const override {
    std::lock_guard lock(s_.mutex);
    return s_.world->armFault();
  }
  Expected<void> resetFault() override {
    std::lock_guard lock(s_.mutex);
    s_.world->clearArmFault();
    return {};
  }

 private:
  State& s_;
};

class SimCell::SimGripper final : public hw::Gripper {
 public:
  explicit SimGripper(State& s) : s_(s) {}
  Expected<hw::GripperState> open(double speed_m_s) override {
    std::lock_guard lock(s_.mutex);
    if (auto ok = check(40.0, speed_m_s); !ok) return std::unexpected(ok.error());
    return s_.world->openGripper(speed_m_s).state;
  }
  Expected<hw::GripperState> close(double force_n, double speed_m_s) override {
    std::lock_guard lock(s_.mutex);
    if (State::due(s_.closes, s_.options.faults.gripper_after_closes)) {
      s_.gripper_fault = "injected by sim.faults: the fingers stopped responding";
    }
    if (auto ok = check(force_n, speed_m_s); !ok) return std::unexpected(ok.error());
    return s_.world->closeGripper(force_n, speed_m_s).state;
  }
  Expected<hw::GripperState> state() override {
    std::lock_guard lock(s_.mutex);
    hw::GripperState st = s_.world->gripperState();
    if (s_.gripper_fault) st.fault = {hw::FaultKind::kDevice, *s_.gripper_fault};
    return st;
  }
  [[nodiscard]] double maxWidth_m() const override {
    return 2.0 * s_.options.world.finger_max_travel_m;
  }

 private:
  Expected<void> check(double force_n, double speed_m_s) const {
    const auto& o = s_.options;
    if (s_.gripper_fault) {
      return fail(ErrorCode::kFailedPrecondition, "gripper fault: " + *s_.gripper_fault);
    }
    if (!(force_n >= o.gripper_min_force_n && force_n <= o.gripper_max_force_n)) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("grip force {} N is outside the gripper's range [{}, {}] N", force_n,
                              o.gripper_min_force_n, o.gripper_max_force_n));
    }
    if (!(speed_m_s >= o.gripper_min_speed_m_s && speed_m_s <= o.gripper_max_speed_m_s)) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("finger speed {} m/s is outside the gripper's range [{}, {}] m/s",
                              speed_m_s, o.gripper_min_speed_m_s, o.gripper_max_speed_m_s));
    }
    return {};
  }
  State& s_;
};

class SimCell::SimCamera final : public hw::Camera {
 public:
  explicit SimCamera(State& s) : s_(s) {}
  [[nodiscard]] hw::CameraIntrinsics intrinsics() const override { return s_.options.intrinsics; }
  Expected<hw::RgbdFrame> capture() override {
    std::lock_guard lock(s_.mutex);
    if (State::due(s_.frames, s_.options.faults.camera_after_frames)) s_.camera_failed = true;
    if (s_.camera_failed) {
      return fail(ErrorCode::kUnavailable, "camera delivered no frame (stream stopped)");
    }
    auto prims = worldPrimitives(*s_.world);
    prims.insert(prims.end(), s_.options.decals.begin(), s_.options.decals.end());
    s_.renderer->setScene(prims);
    const hw::JointState js = s_.world->armState();
    const Pose T_W_C = s_.world->robot().cameraPose(js.q);
    // With calibration errors: rendered from where the camera is, stamped with where the
    // configured model at the reported joint state says it is (as a driver that knows its pose
    // would).
    const auto& errors = s_.options.calibration_errors;
    hw::RgbdFrame frame = s_.renderer->render(errors ? T_W_C * errors->T_Cc_Ct : T_W_C,
                                              s_.options.intrinsics, s_.options.render, s_.rng);
    frame.T_W_C = errors ? s_.world->robot().cameraPose(s_.reported(js).q) : T_W_C;
    frame.stamp_s = s_.world->time_s();
    return frame;
  }

 private:
  State& s_;
};

class SimCell::SimRfReader final : public hw::RfReader {
 public:
  explicit SimRfReader(State& s) : s_(s) {}
  [[nodiscard]] std::vector<hw::AntennaInfo> antennas() const override {
    std::lock_guard lock(s_.mutex);
    if (!s_.reported_antennas.empty()) return s_.reported_antennas;
    return s_.rf->antennas();
  }
  Expected<std::vector<hw::TagRead>> readCycle(double duration_s) override {
    std::lock_guard lock(s_.mutex);
    if (State::due(s_.cycles, s_.options.faults.reader_after_cycles)) {
      (s_.options.faults.reader_silent ? s_.reader_silent : s_.reader_failed) = true;
    }
    if (s_.reader_failed) return fail(ErrorCode::kUnavailable, "RF reader did not answer");
    if (s_.reader_silent) return std::vector<hw::TagRead>{};  // connected, hearing no tag
    if (auto ok = s_.syncRf(); !ok) return std::unexpected(ok.error());
    return s_.rf->readCycle(duration_s);
  }

 private:
  State& s_;
};

SimCell::SimCell(std::unique_ptr<State> state) : state_(std::move(state)) {}
SimCell::~SimCell() = default;

Expected<std::unique_ptr<SimCell>> SimCell::create(const Scene& scene,
                                                   const robot::RobotModel& robot,
                                                   const SimCellOptions& options) {
  auto state = std::make_unique<State>();
  state->options = options;
  state->rng.seed(options.seed);
  auto world = World::create(scene, robot, options.world);
  if (!world) return std::unexpected(world.error());
  state->world = std::move(*world);
  auto renderer = Renderer::create();
  if (!renderer) return std::unexpected(renderer.error());
  state->renderer.emplace(std::move(*renderer));
  if (const auto& errors = options.calibration_errors) {
    // The antennas stand off their configured poses; the reader reports the configured ones.
    state->reported_antennas =
        options.independent_rf_world
            ? moveToTruePoses(*errors, state->options.independent_rf.antennas)
            : moveToTruePoses(*errors, state->options.rf.antennas);
  }
  if (options.independent_rf_world) {
    auto channel = IndependentRfChannel::create(state->options.independent_rf);
    if (!channel) return std::unexpected(channel.error().withContext("independent RF world"));
    state->rf = std::make_unique<IndependentRfChannel>(std::move(*channel));
  } else {
    auto channel = RfChannel::create(state->options.rf);
    if (!channel) return std::unexpected(channel.error());
    state->rf = std::make_unique<RfChannel>(std::move(*channel));
  }
  for (const auto& [hex, p_W] : options.reference_tags) {
    auto epc = rf::parseEpcHex(hex);
    if (!epc) return std::unexpected(epc.error().withContext("reference tag"));
    SimTag ref;
    ref.epc = *epc;
    ref.T_W_T = geometry::poseFromXyzRpy(p_W, {0.0, 0.0, geometry::kPi / 4});
    state->rf->setTag(ref);
  }
  if (auto ok = state->syncRf(); !ok) return std::unexpected(ok.error().withContext("scene tags"));
  state->arm = std::make_unique<SimArm>(*state);
  state->gripper = std::make_unique<SimGripper>(*state);
  state->camera = std::make_unique<SimCamera>(*state);
  state->reader = std::make_unique<SimRfReader>(*state);
  return std::unique_ptr<SimCell>(new SimCell(std::move(state)));
}

hw::Arm& SimCell::arm() { return *state_->arm; }
hw::Gripper& SimCell::gripper() { return *state_->gripper; }
hw::Camera& SimCell::camera() { return *state_->camera; }
hw::RfReader& SimCell::rfReader() { return *state_->reader; }

Expected<hw::JointState> SimCell::servoArm(const JointVector& q_target, double period_s) {
  std::lock_guard lock(state_->mutex);
  auto st = state_->world->servoArm(state_->standing(q_target), period_s);
  if (!st) return st;
  return state_->reported(*st);
}
void SimCell::emergencyStop(const std::string& reason) {
  std::lock_guard lock(state_->mutex);
  state_->world->emergencyStop(reason);
}
const robot::RobotModel& SimCell::robot() const { return state_->world->robot(); }

void SimCell::setCameraFailed(bool failed) {
  std::lock_guard lock(state_->mutex);
  state_->camera_failed = failed;
}
void SimCell::startFaultPlan() {
  std::lock_guard lock(state_->mutex);
  state_->frames = state_->cycles = state_->closes = 0;
}

void SimCell::setReaderFailed(bool failed) {
  std::lock_guard lock(state_->mutex);
  state_->reader_failed = failed;
}
void SimCell::setGripperFault(std::optional<std::string> message) {
  std::lock_guard lock(state_->mutex);
  state_->gripper_fault = std::move(message);
}

void SimCell::removeReferenceTags() {
  std::lock_guard lock(state_->mutex);
  for (const auto& [hex, p_W] : state_->options.reference_tags) {
    if (auto epc = rf::parseEpcHex(hex)) (void)state_->rf->removeTag(*epc);
  }
}

const std::optional<CalibrationErrors>& SimCell::calibrationErrors() const {
  return state_->options.calibration_errors;
}

GroundTruth SimCell::groundTruth() const {
  std::lock_guard lock(state_->mutex);
  return {state_->world->tags(), state_->world->heldGroup(), state_->world->bodies()};
}

hw::RgbdFrame SimCell::renderTopDown(int width_px) {
  std::lock_guard lock(state_->mutex);
  const View view = topDownView(state_->world->scene().table, width_px);
  state_->renderer->setScene(worldPrimitives(*state_->world));
  RenderOptions clean;
  clean.depth_noise = false;
  clean.lighting_variation = false;
  clean.invalidate_edges = false;
  clean.color_noise_levels = 0.0;
  std::mt19937_64 rng(0);
  hw::RgbdFrame f = state_->renderer->render(view.T_W_C, view.K, clean, rng);
  f.T_W_C = view.T_W_C;
  return f;
}

const Scene& SimCell::scene() const { return state_->world->scene(); }

}  // namespace rfgrasp::sim
