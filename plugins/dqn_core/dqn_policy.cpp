#include "plugins/dqn_core/dqn_policy.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <unordered_map>

#include "core/config/yaml_reader.hpp"
#include "core/geometry/top_down.hpp"
#include "core/vision/projection.hpp"
#include "plugins/dqn_core/container_check.hpp"
#include "plugins/dqn_core/gripper_clearance.hpp"

namespace rfgrasp::dqn {

namespace {

// The gripper the clearance checks place: the cell's, reached as the params say.
GripperFootprint footprintOf(const PolicyParams& params) {
  GripperFootprint g;
  g.lean_approach_m = params.lean_approach_m;
  return g;
}

constexpr float kColorMean[3] = {0.485f, 0.456f, 0.406f};
constexpr float kColorStd[3] = {0.229f, 0.224f, 0.225f};
constexpr float kDepthMean_m = 0.01f;
constexpr float kDepthStd_m = 0.03f;
constexpr float kMaxHeight_m = 0.3f;
}  // namespace

QInput makeInput(const vision::Heightmaps& crop, const std::vector<float>& kernel,
                 const std::vector<std::uint8_t>& mask, bool mask_inputs) {
  QInput in;
  in.size_px = crop.width_px;
  const std::size_t n = static_cast<std::size_t>(crop.width_px) * crop.height_px;
  RFGRASP_CHECK(crop.width_px == crop.height_px && kernel.size() == n && mask.size() == n,
                "a square crop with kernel and mask of its size");
  in.color.assign(3 * n, 0.0f);
  in.depth.assign(n, 0.0f);
  in.kernel = kernel;
  for (std::size_t i = 0; i < n; ++i) {
    if (mask_inputs && !mask[i]) continue;  // zero: the normalised mean
    for (int k = 0; k < 3; ++k) {
      in.color[k * n + i] = (crop.rgb[3 * i + k] / 255.0f - kColorMean[k]) / kColorStd[k];
    }
    const float h = std::clamp(crop.height_m[i], 0.0f, kMaxHeight_m);
    in.depth[i] = (h - kDepthMean_m) / kDepthStd_m;
  }
  return in;
}

vision::Heightmaps withSurroundings(const vision::Heightmaps& maps,
                                    const vision::Heightmaps* surroundings) {
  vision::Heightmaps out = maps;
  if (surroundings == nullptr || surroundings->empty() || out.known.size() != out.height_m.size() ||
      surroundings->known.size() != surroundings->height_m.size()) {
    return out;
  }
  const vision::Heightmaps& s = *surroundings;
  for (int r = 0; r < out.height_px; ++r) {
    for (int c = 0; c < out.width_px; ++c) {
      const std::size_t i = out.index(r, c);
      if (out.known[i]) continue;
      const geometry::Vec3 q = out.pixelCenter_W(r, c) - s.origin_W;
      const int sc = static_cast<int>(std::floor(q.x() / s.resolution_m));
      const int sr = static_cast<int>(std::floor(q.y() / s.resolution_m));
      if (sc < 0 || sr < 0 || sc >= s.width_px || sr >= s.height_px) continue;
      const std::size_t j = s.index(sr, sc);
      // What a frame saw beats the fill, which is only the mean of the cells around: in a tall
      // wall's shadow it spreads the wall's top over the floor behind it.
      if (s.known[j] == 1) out.height_m[i] = s.height_m[j];
    }
  }
  return out;
}

Expected<PreparedState> prepareState(const vision::Heightmaps& maps, const Focus& focus,
                                     const PolicyParams& params) {
  if (maps.empty() ||
      maps.height_m.size() != static_cast<std::size_t>(maps.width_px) * maps.height_px) {
    return fail(ErrorCode::kInvalidArgument, "the grasp request's heightmaps are empty");
  }
  if (params.crop_px < 16 || params.crop_px % 8 != 0) {
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("crop_px must be a multiple of 8, at least 16; got {}", params.crop_px));
  }
  PreparedState s;
  s.crop = vision::cropHeightmaps(maps, focus.center_W, params.crop_px);
  const std::size_t n = static_cast<std::size_t>(params.crop_px) * params.crop_px;
  std::vector<float> kernel;
  if (focus.attend) {
    s.mask = vision::squareMask(s.crop, focus.center_W, params.mask_side_m);
    kernel = vision::gaussianKernel(s.crop, focus.center_W, focus.Sigma, params.sigma_floor_m);
  } else {
    s.mask.assign(n, 1);
    kernel.assign(n, 1.0f);
  }
  // Never grasp outside the heightmaps given.
  for (int r = 0; r < s.crop.height_px; ++r) {
    for (int c = 0; c < s.crop.width_px; ++c) {
      const geometry::Vec3 q = s.crop.pixelCenter_W(r, c) - maps.origin_W;
      if (q.x() < 0 || q.y() < 0 || q.x() >= maps.width_px * maps.resolution_m ||
          q.y() >= maps.height_px * maps.resolution_m) {
        s.mask[s.crop.index(r, c)] = 0;
      }
    }
  }
  s.input = makeInput(s.crop, kernel, s.mask, params.mask_inputs && focus.attend);
  if (params.collision_check) {
    s.clear = clearGrasps(s.crop, s.mask, params.grasp_depth_m, params.min_tcp_z_m,
                          params.collision_clearance_m, params.min_grip_width_m, params.leans_rad,
                          footprintOf(params));
    if (params.container_check && focus.attend) {
      dropContainerGrasps(maps, s.crop, focus.center_W, s.clear);
    }
  }
  return s;
}

Expected<Focus> focusFor(AttentionKind kind, const plugin::GraspRequest& request,
                         const PolicyParams& params) {
  if (request.maps == nullptr || request.maps->empty()) {
    return fail(ErrorCode::kInvalidArgument, "the grasp request carries no heightmaps");
  }
  Focus f;
  if (kind == AttentionKind::kRf) {
    if (!request.tag.seen || !request.tag.p_W.allFinite()) {
      return fail(ErrorCode::kInvalidArgument,
                  "grasp_rf_dqn needs the target's RF location (request.tag.seen is false)");
    }
    f.center_W = request.tag.p_W;
    f.Sigma = request.tag.Sigma_p;
    return f;
  }
  if (!request.target_color) {
    return fail(ErrorCode::kInvalidArgument,
                "grasp_color_dqn needs the target's colour (request.target_color is empty)");
  }
  const vision::ColorAttention a =
      vision::colorAttention(*request.maps, *request.target_color, params.color);
  if (a.found) {
    f.center_W = a.centroid_W;
    f.Sigma = a.Sigma;
  } else {
    const auto& m = *request.maps;
    f.center_W = m.origin_W + geometry::Vec3(0.5 * m.width_px * m.resolution_m,
                                             0.5 * m.height_px * m.resolution_m, 0.0);
    f.attend = false;
  }
  return f;
}

namespace {

// Takes pixel i of the crop out of the state's choices: the mask and every rotation's
// clearance bits.
void dropPixel(PreparedState& state, std::size_t i) {
  state.mask[i] = 0;
  const std::size_t plane = state.mask.size();
  for (std::size_t k = i; k < state.clear.size(); k += plane) state.clear[k] = 0;
}

// After a grasp at `t` held something that would not come up: that is the tallest thing
// between its open fingers (a wall they closed on, alone or with an item leaning on it), and
// with it the ridge it belongs to: the cells within `tol` of its height, connected across gaps
// of up to two cells (depth noise breaks a thin rim's cells apart). No grasp is taken on the
// ridge or beside it (a grasp takes its height from its 3 x 3 neighbourhood), and every
// candidate whose open fingers would straddle a cell of it would close on it again: its
// clearance bits go, rotation by rotation. Nothing goes where nothing rose between the fingers.
void dropImmovable(PreparedState& state, const plugin::TriedGrasp& t, float tol) {
  const vision::Heightmaps& m = state.crop;
  const double res = m.resolution_m;
  const GripperFootprint g;
  const int ns = static_cast<int>(std::floor(0.5 * g.open_width_m / res)),
            nw = static_cast<int>(std::floor(0.5 * g.finger_width_m / res));
  const std::size_t plane = state.mask.size();
  const int rotations = static_cast<int>(state.clear.size() / plane);
  // The cells between the fingers of the grasp at (cx, cy) (pixel coordinates) closing along
  // u, until `visit` returns true; true when it did.
  const auto between = [&](double cx, double cy, double ux, double uy, auto&& visit) {
    for (int a = -ns; a <= ns; ++a) {
      for (int b = -nw; b <= nw; ++b) {
        const int x = static_cast<int>(std::lround(cx + a * ux - b * uy));
        const int y = static_cast<int>(std::lround(cy + a * uy + b * ux));
        if (x >= 0 && y >= 0 && x < m.width_px && y < m.height_px && visit(y, x)) return true;
      }
    }
    return false;
  };
  const double gx = (t.p_W.x() - m.origin_W.x()) / res - 0.5,
               gy = (t.p_W.y() - m.origin_W.y()) / res - 0.5;
  const double close = t.yaw_rad + M_PI / 2;  // the fingers close along the tcp's y axis
  const double ux = std::cos(close), uy = std::sin(close);
  float tallest = -std::numeric_limits<float>::infinity();
  between(gx, gy, ux, uy, [&](int r, int c) {
    tallest = std::max(tallest, m.height_m[m.index(r, c)]);
    return false;
  });
  const float grasp_z = static_cast<float>(t.p_W.z() - m.origin_W.z() + kGripRise_m);
  if (!(tallest > grasp_z)) return;
  // The ridge: grown from the cells at the tallest height between the fingers.
  std::vector<std::uint8_t> ridge(plane, 0);
  std::vector<std::pair<int, int>> stack;
  const auto grow = [&](int r, int c) {
    const std::size_t i = m.index(r, c);
    if (!ridge[i] && std::abs(m.height_m[i] - tallest) <= tol) {
      ridge[i] = 1;
      stack.emplace_back(r, c);
    }
    return false;
  };
  between(gx, gy, ux, uy, grow);
  while (!stack.empty()) {
    const auto [r, c] = stack.back();
    stack.pop_back();
    for (int rr = std::max(0, r - 3); rr <= std::min(m.height_px - 1, r + 3); ++rr) {
      for (int cc = std::max(0, c - 3); cc <= std::min(m.width_px - 1, c + 3); ++cc) grow(rr, cc);
    }
  }
  for (int r = 0; r < m.height_px; ++r) {
    for (int c = 0; c < m.width_px; ++c) {
      if (!ridge[m.index(r, c)]) continue;
      for (int rr = std::max(0, r - 1); rr <= std::min(m.height_px - 1, r + 1); ++rr) {
        for (int cc = std::max(0, c - 1); cc <= std::min(m.width_px - 1, c + 1); ++cc) {
          dropPixel(state, m.index(rr, cc));
        }
      }
    }
  }
  for (int k = 0; k < rotations; ++k) {
    const double a = rotationAngle(k);
    for (int r = 0; r < m.height_px; ++r) {
      for (int c = 0; c < m.width_px; ++c) {
        std::uint8_t& bits = state.clear[k * plane + m.index(r, c)];
        if (bits == 0) continue;
        if (between(c, r, std::cos(a), std::sin(a),
                    [&](int rr, int cc) { return ridge[m.index(rr, cc)] != 0; })) {
          bits = 0;
        }
      }
    }
  }
}

}  // namespace

int excludeTried(PreparedState& state, const std::vector<plugin::TriedGrasp>& tried,
                 const PolicyParams& params) {
  if (params.tried_radius_m <= 0.0) return 0;  // the record is not used
  const vision::Heightmaps& m = state.crop;
  const double res = m.resolution_m;
  const int reach = static_cast<int>(std::ceil(params.tried_radius_m / res));
  int applied = 0;
  for (const plugin::TriedGrasp& t : tried) {
    const int col = static_cast<int>(std::floor((t.p_W.x() - m.origin_W.x()) / res));
    const int row = static_cast<int>(std::floor((t.p_W.y() - m.origin_W.y()) / res));
    if (row < 0 || col < 0 || row >= m.height_px || col >= m.width_px) continue;
    const double now =
        m.origin_W.z() + graspHeight(m, row, col, params.grasp_depth_m, params.min_tcp_z_m);
    if (std::abs(now - t.p_W.z()) > params.tried_change_m) continue;  // the scene moved there
    ++applied;
    if (t.immovable) dropImmovable(state, t, static_cast<float>(params.tried_change_m));
    for (int r = std::max(0, row - reach); r <= std::min(m.height_px - 1, row + reach); ++r) {
      for (int c = std::max(0, col - reach); c <= std::min(m.width_px - 1, col + reach); ++c) {
        const geometry::Vec3 d = m.pixelCenter_W(r, c) - t.p_W;
        if (std::hypot(d.x(), d.y()) > params.tried_radius_m) continue;
        dropPixel(state, m.index(r, c));
      }
    }
  }
  return applied;
}

Action bestAction(const QMaps& maps, const std::vector<std::uint8_t>& mask) {
  Action best;
  best.q = -std::numeric_limits<float>::infinity();
  const int S = maps.size_px;
  for (int rot = 0; rot < kRotations; ++rot) {
    for (int r = 0; r < S; ++r) {
      for (int c = 0; c < S; ++c) {
        if (!mask[static_cast<std::size_t>(r) * S + c]) continue;
        const float q = maps.at(rot, r, c);
        if (q > best.q) best = Action{rot, r, c, q};
      }
    }
  }
  return best;
}

Action bestAction(const QMaps& maps, const PreparedState& state) {
  if (state.clear.size() != maps.q.size()) return bestAction(maps, state.mask);
  Action best;
  best.q = -std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < maps.q.size(); ++i) {
    if (state.clear[i] && maps.q[i] > best.q) {
      const int S = maps.size_px;
      const int pixel = static_cast<int>(i % (static_cast<std::size_t>(S) * S));
      best = Action{static_cast<int>(i / (static_cast<std::size_t>(S) * S)), pixel / S, pixel % S,
                    maps.q[i]};
    }
  }
  return best;
}

Action chooseAction(const QMaps& maps, const PreparedState& state, const PolicyParams& params,
                    const ArmClearance* arm, std::string* why) {
  if (arm == nullptr) return bestAction(maps, state);
  const bool checked = state.clear.size() == maps.q.size();
  const std::size_t plane = static_cast<std::size_t>(maps.size_px) * maps.size_px;
  std::vector<std::pair<float, std::size_t>> order;
  for (std::size_t i = 0; i < maps.q.size(); ++i) {
    const bool allowed = checked ? state.clear[i] != 0 : state.mask[i % plane] != 0;
    if (allowed && std::isfinite(maps.q[i])) order.emplace_back(maps.q[i], i);
  }
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  // The arm's links but the last are placed by the tcp and the tool's axis alone (a turn about
  // the axis is the last joint's, and that link is round about it): one verdict per pixel and
  // way the axis leans, the axis's horizontal part to 0.01. Straight down, per pixel.
  std::unordered_map<std::uint64_t, bool> verdict;
  const auto wayOf = [&](std::size_t pixel, const plugin::GraspDecision& d) {
    const geometry::Pose T = geometry::graspPose(d.p_W, d.yaw_rad, {d.tilt_rad, d.pitch_rad});
    const geometry::Vec3 up = -T.linear().col(2);
    const auto bin = [](double v) {
      return static_cast<std::uint64_t>(std::lround(100.0 * v) + 128);
    };
    return (static_cast<std::uint64_t>(pixel) << 16) | (bin(up.x()) << 8) | bin(up.y());
  };
  int checks = 0, leaning_checks = 0;
  // 1: the action clears the arm; 0: it does not; -1: the budget of its kind is spent.
  const auto clears = [&](const Action& a) -> int {
    const plugin::GraspDecision d = toDecision(state, a, params);
    const std::uint64_t way = wayOf(static_cast<std::size_t>(a.row) * maps.size_px + a.col, d);
    if (const auto known = verdict.find(way); known != verdict.end()) return known->second;
    // Each kind has its budget: the leaning grasps at a wall's foot are many, and where they
    // all hit they are not to crowd out the pixels straight down (nor those the others).
    int& used = d.tilt_rad != 0.0 || d.pitch_rad != 0.0 ? leaning_checks : checks;
    if (used == params.arm_check_pixels) return -1;
    ++used;
    auto ok = arm->check(d);
    verdict.emplace(way, ok.has_value());
    if (!ok && why != nullptr) *why = ok.error().message;
    return ok ? 1 : 0;
  };
  std::optional<LeaningClearance> leaning;
  Action none;
  none.q = -std::numeric_limits<float>::infinity();
  for (const auto& [q, i] : order) {
    const std::size_t pixel = i % plane;
    const Action a{static_cast<int>(i / plane), static_cast<int>(pixel / maps.size_px),
                   static_cast<int>(pixel % maps.size_px), q};
    const int verdict_a = clears(a);
    if (verdict_a == 1) return a;
    // Straight down the gripper clears and the arm does not: the leans the gripper clears too.
    if (verdict_a == 0 && checked && (state.clear[i] >> 2) == 0 && !params.leans_rad.empty()) {
      if (!leaning) {
        leaning.emplace(state.crop, params.grasp_depth_m, params.min_tcp_z_m,
                        params.collision_clearance_m, params.leans_rad, footprintOf(params));
      }
      for (const std::uint8_t bits : leaning->leans(a.rotation, a.row, a.col)) {
        Action leant = a;
        leant.lean_bits = bits;
        if (clears(leant) == 1) return leant;
      }
    }
    if (checks + leaning_checks == 2 * params.arm_check_pixels) {
      if (why != nullptr) {
        *why = fmt::format("{} grasps checked, none clears the arm; the last: {}",
                           checks + leaning_checks, *why);
      }
      return none;
    }
  }
  return none;
}

float maxQ(const QMaps& maps, const PreparedState& state) {
  const Action a = bestAction(maps, state);
  return std::isfinite(a.q) ? a.q : 0.0f;
}

plugin::GraspDecision toDecision(const PreparedState& state, const Action& action,
                                 const PolicyParams& params) {
  const auto& m = state.crop;
  plugin::GraspDecision d;
  d.p_W = m.pixelCenter_W(action.row, action.col);
  d.p_W.z() = m.origin_W.z() +
              graspHeight(m, action.row, action.col, params.grasp_depth_m, params.min_tcp_z_m);
  d.yaw_rad = graspYaw(action.rotation);
  const std::size_t i =
      (static_cast<std::size_t>(action.rotation) * m.height_px + action.row) * m.width_px +
      action.col;
  const std::uint8_t bits =
      action.lean_bits != 0 ? action.lean_bits : (i < state.clear.size() ? state.clear[i] : 0);
  const bool camera_plus = (bits & kClearCameraPlus) || !(bits & kClearCameraMinus);
  if (!camera_plus) d.yaw_rad += M_PI;  // the other wrist turn: the camera on the other side
  d.tilt_rad = tiltOf(leanOf(bits, params.leans_rad), camera_plus);
  d.pitch_rad = pitchRadOf(pitchOf(bits, params.leans_rad), camera_plus);
  d.q_value = action.q;
  d.rotation_index = action.rotation;
  d.row = action.row;
  d.col = action.col;
  return d;
}

vision::Heightmaps cannedBlockMaps(const geometry::Vec3& block_center_W,
                                   const geometry::Vec3& block_size_m) {
  vision::Heightmaps m;
  m.origin_W = geometry::Vec3(0.35, -0.3, 0.0);
  m.width_px = 300;
  m.height_px = 300;
  const std::size_t n = 300 * 300;
  m.height_m.assign(n, 0.0f);
  m.rgb.assign(3 * n, 110);
  m.known.assign(n, 1);
  const auto green = vision::encodeLinearRgb(geometry::Vec3(0.1, 0.6, 0.15));
  for (int r = 0; r < m.height_px; ++r) {
    for (int c = 0; c < m.width_px; ++c) {
      const geometry::Vec3 q = m.pixelCenter_W(r, c) - block_center_W;
      if (std::abs(q.x()) < 0.5 * block_size_m.x() && std::abs(q.y()) < 0.5 * block_size_m.y()) {
        const std::size_t i = m.index(r, c);
        m.height_m[i] = static_cast<float>(block_size_m.z());
        for (int k = 0; k < 3; ++k) m.rgb[3 * i + k] = green[k];
      }
    }
  }
  return m;
}

DqnGraspPolicy::DqnGraspPolicy(AttentionKind kind, std::string default_weights)
    : kind_(kind), default_weights_(std::move(default_weights)) {}
DqnGraspPolicy::~DqnGraspPolicy() = default;

Expected<void> DqnGraspPolicy::configure(const plugin::GraspContext& context,
                                         const std::string& params_yaml) {
  auto doc = config::parseYaml(params_yaml.empty() ? "{}" : params_yaml, "params");
  if (!doc) return std::unexpected(doc.error());
  config::ErrorSink sink("params");
  config::MapReader r(sink, *doc, "");
  PolicyParams p;
  const std::string weights = r.string("weights", default_weights_);
  p.crop_px = r.integer("crop_px", p.crop_px, config::inRange(16, 1024));
  p.mask_side_m = r.number("mask_side_m", p.mask_side_m, config::inRange(0.01, 1.0));
  p.declutter_mask_side_m =
      r.number("declutter_mask_side_m", p.declutter_mask_side_m, config::inRange(0.0, 0.5));
  p.sigma_floor_m = r.number("sigma_floor_m", p.sigma_floor_m, config::inRange(0.001, 0.5));
  p.mask_inputs = r.boolean("mask_inputs", p.mask_inputs);
  p.attention = r.boolean("attention", p.attention);
  p.grasp_depth_m = r.number("grasp_depth_m", p.grasp_depth_m, config::inRange(0.0, 0.1));
  p.min_tcp_z_m = r.number("min_tcp_z_m", p.min_tcp_z_m, config::inRange(0.0, 0.2));
  p.collision_check = r.boolean("collision_check", p.collision_check);
  p.collision_clearance_m =
      r.number("collision_clearance_m", p.collision_clearance_m, config::inRange(0.0, 0.05));
  p.min_grip_width_m =
      r.number("min_grip_width_m", p.min_grip_width_m, config::inRange(0.0, 0.085));
  p.leans_rad = r.numbers("leans_rad", p.leans_rad, 0);
  p.lean_approach_m = r.number("lean_approach_m", p.lean_approach_m, config::inRange(0.0, 0.5));
  p.container_check = r.boolean("container_check", p.container_check);
  p.arm_check = r.boolean("arm_check", p.arm_check);
  p.arm.margin_m = r.number("arm_clearance_m", p.arm.margin_m, config::inRange(0.0, 0.1));
  p.arm.column_height_m =
      r.number("arm_column_m", p.arm.column_height_m, config::inRange(0.0, 0.5));
  const std::vector<double> seed(p.arm.seed_q.data(), p.arm.seed_q.data() + p.arm.seed_q.size());
  const std::vector<double> s = r.numbers("arm_seed_q", seed, 6);
  if (s.size() == 6) p.arm.seed_q = Eigen::Map<const JointVector>(s.data());
  p.arm_check_pixels =
      r.integer("arm_check_pixels", p.arm_check_pixels, config::inRange(1, 100000));
  p.tried_radius_m = r.number("tried_radius_m", p.tried_radius_m, config::inRange(0.0, 0.2));
  p.tried_change_m = r.number("tried_change_m", p.tried_change_m, config::inRange(0.0, 0.2));
  p.threads = r.integer("threads", p.threads, config::inRange(1, 64));
  p.color.min_pixels = r.integer("color_min_pixels", p.color.min_pixels, config::inRange(1, 1e6));
  p.color.match.max_chroma_distance = r.number(
      "color_max_chroma_distance", p.color.match.max_chroma_distance, config::inRange(0.0, 1.0));
  r.finish();
  if (sink.error) return std::unexpected(*sink.error);
  for (std::size_t k = 0; k < p.leans_rad.size(); ++k) {
    if (!(p.leans_rad[k] > 0.0 && p.leans_rad[k] <= plugin::kMaxGraspTilt_rad)) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("params: leans_rad[{}]: must be in (0, {}] (the engine's largest "
                              "lean), got {}",
                              k, plugin::kMaxGraspTilt_rad, p.leans_rad[k]));
    }
  }
  // clearGrasps keeps the lean in three bits of its result.
  if (p.leans_rad.size() > 3) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("params: leans_rad: at most 3 leans, got {}", p.leans_rad.size()));
  }
  std::ranges::sort(p.leans_rad);
  if (p.crop_px % 8 != 0) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("params: crop_px: must be a multiple of 8, got {}", p.crop_px));
  }
  std::filesystem::path path(weights);
  if (path.is_relative() && !context.data_dir.empty())
    path = std::filesystem::path(context.data_dir) / path;
  QNetwork::setThreads(p.threads);
  auto net = QNetwork::load(path.string());
  if (!net) return std::unexpected(net.error().withContext("params: weights"));
  net_ = std::move(*net);
  params_ = p;
  robot_ = context.robot;
  return {};
}

void DqnGraspPolicy::configure(const plugin::GraspContext& context, const PolicyParams& params,
                               QNetwork network) {
  net_ = std::move(network);
  params_ = params;
  robot_ = context.robot;
}

namespace {

// One decision within the attention mask that `params` sets; `nothing_clears`: refused because
// no candidate in the mask clears the gripper (what stands around the target is in the way).
struct Within {
  Expected<plugin::GraspDecision> decision;
  bool nothing_clears = false;
};

Within decideWithin(QNetwork& net, const plugin::GraspRequest& request, const Focus& focus,
                    const PolicyParams& params, const ArmClearance* arm) {
  auto state = prepareState(*request.maps, focus, params);
  if (!state) return {std::unexpected(state.error())};
  const bool open_before = std::ranges::any_of(state->mask, [](std::uint8_t v) { return v != 0; });
  const int tried = excludeTried(*state, request.failed, params);
  if (open_before && std::ranges::none_of(state->mask, [](std::uint8_t v) { return v != 0; })) {
    return {fail(ErrorCode::kUnreachable,
                 fmt::format("every grasp near the target was tried in this task and lifted "
                             "nothing ({} tried grasps cover the attention mask, and the scene "
                             "did not change there)",
                             tried))};
  }
  auto q = net.predict(state->input);
  if (!q) return {std::unexpected(q.error())};
  std::string why;
  const Action a = chooseAction(*q, *state, params, arm, &why);
  if (std::isfinite(a.q)) return {toDecision(*state, a, params)};
  const std::string excluded =
      tried > 0 ? fmt::format("; {} tried grasps that lifted nothing are excluded", tried) : "";
  if (!why.empty()) {
    return {fail(ErrorCode::kUnreachable,
                 fmt::format("no grasp near the target keeps the arm clear of what the camera "
                             "sees: {}{}",
                             why, excluded))};
  }
  if (!state->clear.empty() && std::isfinite(bestAction(*q, state->mask).q)) {
    return {fail(ErrorCode::kUnreachable,
                 "no grasp near the target clears what the camera sees (every candidate in the "
                 "attention mask would drive a finger, the gripper or the camera into "
                 "something, or close the fingers on air or a thin rim)" +
                     excluded),
            true};
  }
  // The attention mask lies outside what the camera has seen (an RF fix off the table's views):
  // a refusal, so that the engine looks again and locates the tag again, not the end of the task.
  return {fail(ErrorCode::kUnreachable,
               "no pixel of the heightmaps lies inside the attention mask: the target's region "
               "is outside what the camera has seen")};
}

}  // namespace

Expected<plugin::GraspDecision> DqnGraspPolicy::decide(const plugin::GraspRequest& request) {
  if (!net_) return fail(ErrorCode::kFailedPrecondition, "the grasp policy is not configured");
  auto focus = focusFor(kind_, request, params_);
  if (!focus) return std::unexpected(focus.error());
  if (!params_.attention) focus->attend = false;
  if (request.cancel != nullptr && request.cancel->load()) {
    return fail(ErrorCode::kFailedPrecondition, "grasp decision canceled");
  }
  std::optional<ArmClearance> arm;
  // The arm's links reach beyond the latest views: they are checked against what the task
  // saw there too.
  const vision::Heightmaps arm_maps = params_.arm_check && robot_
                                          ? withSurroundings(*request.maps, request.surroundings)
                                          : vision::Heightmaps{};
  if (params_.arm_check && robot_) arm.emplace(*robot_, arm_maps, params_.arm);
  Within near = decideWithin(*net_, request, *focus, params_, arm ? &*arm : nullptr);
  if (!near.nothing_clears || !focus->attend ||
      params_.declutter_mask_side_m <= params_.mask_side_m) {
    return std::move(near.decision);
  }
  // Nothing near the target clears the gripper: what stands around it is in the way (a
  // neighbour the body or the camera meets). A grasp within the wider square takes that away,
  // and the next decision looks again; where none clears there either, the refusal near the
  // target says why. The crop grows with the square, so that the clearance check sees as far
  // as the camera reaches from its corners (beyond the crop it would take the table).
  PolicyParams wide = params_;
  wide.mask_side_m = params_.declutter_mask_side_m;
  const GripperFootprint g;
  const double reach_m = g.camera_offset_m + 0.5 * g.camera_along_m + g.lateral_margin_m;
  const double half_m = 0.5 * wide.mask_side_m * std::sqrt(2.0) + reach_m;
  const int needed_px = static_cast<int>(std::ceil(2.0 * half_m / request.maps->resolution_m));
  wide.crop_px = std::max(params_.crop_px, (needed_px + 7) / 8 * 8);
  Within around = decideWithin(*net_, request, *focus, wide, arm ? &*arm : nullptr);
  if (around.decision) return std::move(around.decision);
  return std::move(near.decision);
}

Expected<void> DqnGraspPolicy::selfTest() {
  if (!net_) return fail(ErrorCode::kFailedPrecondition, "self-test before configure");
  // One 4 x 4 x 4 cm green block; the RF location 2 cm off its centre with a 2 cm spread, so
  // the network (not the kernel alone) has to find the block.
  const geometry::Vec3 block(0.62, 0.03, 0.02);
  const geometry::Vec3 size(0.04, 0.04, 0.04);
  const vision::Heightmaps maps = cannedBlockMaps(block, size);
  plugin::GraspRequest req;
  req.maps = &maps;
  req.tag.seen = true;
  req.tag.p_W = block + geometry::Vec3(0.02, 0.0, 0.0);
  req.tag.Sigma_p = geometry::Mat3::Identity() * 0.02 * 0.02;
  req.target_color = geometry::Vec3(0.1, 0.6, 0.15);
  auto d = decide(req);
  if (!d) return std::unexpected(d.error().withContext("self-test"));
  const geometry::Vec3 e = d->p_W - block;
  if (std::abs(e.x()) > 0.5 * size.x() || std::abs(e.y()) > 0.5 * size.y()) {
    return fail(ErrorCode::kInternal,
                fmt::format("self-test: the grasp at ({:.3f}, {:.3f}) misses the block at "
                            "({:.3f}, {:.3f}) (wrong or untrained weights?)",
                            d->p_W.x(), d->p_W.y(), block.x(), block.y()));
  }
  if (d->p_W.z() < params_.min_tcp_z_m - 1e-9 || d->p_W.z() > size.z()) {
    return fail(
        ErrorCode::kInternal,
        fmt::format("self-test: grasp height {:.3f} m is not within the block", d->p_W.z()));
  }
  return {};
}

}  // namespace rfgrasp::dqn
