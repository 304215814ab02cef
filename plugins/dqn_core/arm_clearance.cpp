#include "plugins/dqn_core/arm_clearance.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/geometry/top_down.hpp"

namespace rfgrasp::dqn {

using geometry::Pose;
using geometry::Vec3;

bool sphereHitsHeightmap(const vision::Heightmaps& maps, const Vec3& center_W, double radius_m) {
  const double res = maps.resolution_m;
  const Vec3 c = center_W - maps.origin_W;  // z: above the table
  const int c0 = std::max(0, static_cast<int>(std::floor((c.x() - radius_m) / res)));
  const int c1 =
      std::min(maps.width_px - 1, static_cast<int>(std::floor((c.x() + radius_m) / res)));
  const int r0 = std::max(0, static_cast<int>(std::floor((c.y() - radius_m) / res)));
  const int r1 =
      std::min(maps.height_px - 1, static_cast<int>(std::floor((c.y() + radius_m) / res)));
  const double r2 = radius_m * radius_m;
  for (int r = r0; r <= r1; ++r) {
    // The cell's point nearest the centre decides whether it lies under the sphere.
    const double y = std::clamp(c.y(), r * res, (r + 1) * res) - c.y();
    for (int col = c0; col <= c1; ++col) {
      const double x = std::clamp(c.x(), col * res, (col + 1) * res) - c.x();
      const double d2 = x * x + y * y;
      if (d2 >= r2) continue;
      // The column of the cell rises into the sphere when it reaches its lowest point there.
      if (maps.height_m[maps.index(r, col)] >= c.z() - std::sqrt(r2 - d2)) return true;
    }
  }
  return false;
}

namespace {

constexpr int kBlock = 8;

// The lowest world z of the cylinder (axis from a along unit u, length L, radius R) on the
// vertical line through (x, y); none where the line misses it. The line meets the infinite
// cylinder where its distance to the axis is at most R (a quadratic in z) and the finite one
// where, in addition, its place along the axis lies in [0, L].
std::optional<double> lowestOnLine(double x, double y, const Vec3& a, const Vec3& u, double L,
                                   double R) {
  const double dx = x - a.x(), dy = y - a.y();
  const double t0 = dx * u.x() + dy * u.y();                       // along the axis at z = a.z
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;  // of z - a.z
  const double A = 1.0 - u.z() * u.z();
  const double C = dx * dx + dy * dy - t0 * t0 - R * R;
  if (A < 1e-12) {
    if (C > 0.0) return std::nullopt;  // a vertical axis: the line is within R of it or not
  } else {
    const double B = -2.0 * t0 * u.z();
    const double disc = B * B - 4.0 * A * C;
    if (disc < 0.0) return std::nullopt;
    const double root = std::sqrt(disc);
    lo = (-B - root) / (2.0 * A);
    hi = (-B + root) / (2.0 * A);
  }
  if (std::abs(u.z()) < 1e-12) {
    if (t0 < 0.0 || t0 > L) return std::nullopt;
  } else {
    double t_lo = -t0 / u.z(), t_hi = (L - t0) / u.z();
    if (t_lo > t_hi) std::swap(t_lo, t_hi);
    lo = std::max(lo, t_lo);
    hi = std::min(hi, t_hi);
  }
  if (lo > hi) return std::nullopt;
  return a.z() + lo;
}

// cylinderHitsHeightmap, with the maps' highest cell (`top_m`) to pass over a cylinder that
// stays above everything, and the highest cell of each kBlock x kBlock block (block_top over
// block_cols columns of blocks) to pass over the blocks that stay below it; none: every cell
// is looked at.
bool cylinderHits(const vision::Heightmaps& maps, double top_m, const std::vector<float>* block_top,
                  int block_cols, const Vec3& a, const Vec3& u, double L, double R) {
  const double res = maps.resolution_m;
  // Tested at each cell's centre, the cylinder grown by the cell's half diagonal at its sides
  // and ends holds every point of it within that of the cylinder: the whole cell is covered.
  const double grow = res * std::sqrt(0.5);
  const Vec3 a_g = a - grow * u;
  const double L_g = L + 2.0 * grow, R_g = R + grow;
  const Vec3 b_g = a_g + L_g * u;
  const auto reach = [&](int k) { return R_g * std::sqrt(std::max(0.0, 1.0 - u[k] * u[k])); };
  const double z_low = std::min(a_g.z(), b_g.z()) - reach(2) - maps.origin_W.z();
  if (z_low > top_m) return false;
  const Vec3 lo = a_g.cwiseMin(b_g) - maps.origin_W, hi = a_g.cwiseMax(b_g) - maps.origin_W;
  const int c0 = std::max(0, static_cast<int>(std::floor((lo.x() - reach(0)) / res)));
  const int c1 =
      std::min(maps.width_px - 1, static_cast<int>(std::floor((hi.x() + reach(0)) / res)));
  const int r0 = std::max(0, static_cast<int>(std::floor((lo.y() - reach(1)) / res)));
  const int r1 =
      std::min(maps.height_px - 1, static_cast<int>(std::floor((hi.y() + reach(1)) / res)));
  for (int br = r0 / kBlock; br <= r1 / kBlock; ++br) {
    for (int bc = c0 / kBlock; bc <= c1 / kBlock; ++bc) {
      if (block_top != nullptr && (*block_top)[br * block_cols + bc] < z_low) continue;
      for (int r = std::max(r0, br * kBlock); r <= std::min(r1, br * kBlock + kBlock - 1); ++r) {
        for (int c = std::max(c0, bc * kBlock); c <= std::min(c1, bc * kBlock + kBlock - 1); ++c) {
          const double h = maps.height_m[maps.index(r, c)];
          if (h < z_low) continue;
          const Vec3 p = maps.pixelCenter_W(r, c);
          const auto z = lowestOnLine(p.x(), p.y(), a_g, u, L_g, R_g);
          if (z && *z - maps.origin_W.z() <= h) return true;
        }
      }
    }
  }
  return false;
}

}  // namespace

bool cylinderHitsHeightmap(const vision::Heightmaps& maps, const Vec3& a_W, const Vec3& u,
                           double length_m, double radius_m) {
  return cylinderHits(maps, std::numeric_limits<double>::infinity(), nullptr, 0, a_W,
                      u.normalized(), length_m, radius_m);
}

ArmClearance::ArmClearance(const robot::RobotModel& robot, const vision::Heightmaps& maps,
                           ArmCheckOptions options)
    : robot_(robot), maps_(maps), options_(std::move(options)) {
  for (float h : maps.height_m) top_m_ = std::max(top_m_, static_cast<double>(h));
  block_cols_ = (maps.width_px + kBlock - 1) / kBlock;
  const int block_rows = (maps.height_px + kBlock - 1) / kBlock;
  block_top_m_.assign(static_cast<std::size_t>(block_cols_) * block_rows, 0.0f);
  for (int r = 0; r < maps.height_px; ++r) {
    for (int c = 0; c < maps.width_px; ++c) {
      float& top = block_top_m_[(r / kBlock) * block_cols_ + c / kBlock];
      top = std::max(top, maps.height_m[maps.index(r, c)]);
    }
  }
  const auto skipped = [&](const std::string& link) {
    return std::find(options_.skip_links.begin(), options_.skip_links.end(), link) !=
           options_.skip_links.end();
  };
  for (const robot::CollisionShape& shape : robot.collisionShapes()) {
    if (skipped(shape.link)) continue;
    if (shape.kind == robot::CollisionShape::Kind::kCylinder) {
      cylinders_.push_back({shape.link, shape.T_L_S, shape.size_m.x(), shape.size_m.z()});
    } else if (std::find(sphere_links_.begin(), sphere_links_.end(), shape.link) ==
               sphere_links_.end()) {
      sphere_links_.push_back(shape.link);
    }
  }
}

Expected<void> ArmClearance::check(const plugin::GraspDecision& grasp) const {
  const int steps =
      std::max(0, static_cast<int>(std::floor(options_.column_height_m / options_.step_m + 1e-9)));
  // From the top of the column down, each IK solution seeded by the one above it.
  JointVector q = options_.seed_q;
  const Pose at = geometry::graspPose(grasp.p_W, grasp.yaw_rad, {grasp.tilt_rad, grasp.pitch_rad});
  for (int k = steps; k >= 0; --k) {
    const double dz = k * options_.step_m;
    const Pose T = geometry::backAlongTool(at, dz);
    auto next = robot_.inverseKinematicsNearest(T, q);
    if (!next) {
      return fail(ErrorCode::kUnreachable,
                  fmt::format("the arm cannot reach the grasp's column {:.2f} m above it: {}", dz,
                              next.error().message));
    }
    q = *next;
    const auto meets = [&](const std::string& link) {
      return fail(ErrorCode::kUnreachable,
                  fmt::format("the arm's {} would meet what the camera sees with the tcp "
                              "{:.2f} m above the grasp at ({:.3f}, {:.3f}, {:.3f})",
                              link, dz, grasp.p_W.x(), grasp.p_W.y(), grasp.p_W.z()));
    };
    const double m = options_.margin_m;
    for (const Cylinder& cyl : cylinders_) {
      auto T_W_L = robot_.linkPose(q, cyl.link);
      if (!T_W_L) return std::unexpected(T_W_L.error());
      const Pose T_W_S = *T_W_L * cyl.T_L_S;
      const Vec3 u = T_W_S.linear().col(2);
      const double R = cyl.radius_m + m, L = cyl.length_m + 2.0 * m;
      const Vec3 a = T_W_S.translation() - 0.5 * L * u;
      if (cylinderHits(maps_, top_m_, &block_top_m_, block_cols_, a, u, L, R)) {
        return meets(cyl.link);
      }
    }
    if (sphere_links_.empty()) continue;
    for (const robot::PlacedSphere& s : robot_.placedSpheres(q)) {
      const double R = s.radius_m + m;
      if (s.center_W.z() - maps_.origin_W.z() - R > top_m_) continue;
      if (std::find(sphere_links_.begin(), sphere_links_.end(), s.link) == sphere_links_.end()) {
        continue;
      }
      if (sphereHitsHeightmap(maps_, s.center_W, R)) return meets(s.link);
    }
  }
  return {};
}

}  // namespace rfgrasp::dqn
