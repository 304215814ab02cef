#include "sim/scene/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <set>

namespace rfgrasp::sim {
namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};

// Keeps the smallest root of a*t^2 + b*t + c = 0 in (t_min, t_max) that passes `accept`.
template <typename Accept>
std::optional<double> quadraticRoot(double a, double b, double c, double t_min, double t_max,
                                    Accept&& accept) {
  if (a <= 0.0) return std::nullopt;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return std::nullopt;
  const double s = std::sqrt(disc);
  // Numerically stable pair of roots.
  const double qq = -0.5 * (b + std::copysign(s, b));
  double t0 = qq / a;
  double t1 = (qq != 0.0) ? c / qq : t0;
  if (t0 > t1) std::swap(t0, t1);
  for (double t : {t0, t1}) {
    if (t > t_min && t < t_max && accept(t)) return t;
  }
  return std::nullopt;
}

void keepNearest(std::optional<LocalHit>& best, double t, const Vec3& n) {
  if (!best || t < best->t) best = LocalHit{t, n};
}

std::optional<LocalHit> hitBox(const Vec3& half, const Vec3& o, const Vec3& d, double t_min,
                               double t_max) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int axis_near = 0, axis_far = 0;
  double sign_near = 1.0, sign_far = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (std::abs(o[i]) > half[i]) return std::nullopt;
      continue;
    }
    const double inv = 1.0 / d[i];
    double t0 = (-half[i] - o[i]) * inv;
    double t1 = (half[i] - o[i]) * inv;
    // Entering through the -half face when d > 0.
    double s0 = -1.0, s1 = 1.0;
    if (t0 > t1) {
      std::swap(t0, t1);
      std::swap(s0, s1);
    }
    if (t0 > t_near) {
      t_near = t0;
      axis_near = i;
      sign_near = s0;
    }
    if (t1 < t_far) {
      t_far = t1;
      axis_far = i;
      sign_far = s1;
    }
  }
  if (t_near > t_far) return std::nullopt;
  if (t_near > t_min && t_near < t_max) {
    Vec3 n = Vec3::Zero();
    n[axis_near] = sign_near;
    return LocalHit{t_near, n};
  }
  if (t_far > t_min && t_far < t_max) {  // the ray starts inside: report the exit
    Vec3 n = Vec3::Zero();
    n[axis_far] = sign_far;
    return LocalHit{t_far, n};
  }
  return std::nullopt;
}

std::optional<LocalHit> hitSphere(const Vec3& center, double r, const Vec3& o, const Vec3& d,
                                  double t_min, double t_max) {
  const Vec3 oc = o - center;
  const auto t = quadraticRoot(d.squaredNorm(), 2.0 * oc.dot(d), oc.squaredNorm() - r * r, t_min,
                               t_max, [](double) { return true; });
  if (!t) return std::nullopt;
  return LocalHit{*t, (oc + *t * d).normalized()};
}

// The side of a z-axis cylinder between z = -h and z = +h (no caps).
std::optional<LocalHit> hitTube(double r, double h, const Vec3& o, const Vec3& d, double t_min,
                                double t_max) {
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = 2.0 * (o.x() * d.x() + o.y() * d.y());
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  const auto t = quadraticRoot(a, b, c, t_min, t_max,
                               [&](double tt) { return std::abs(o.z() + tt * d.z()) <= h; });
  if (!t) return std::nullopt;
  const Vec3 p = o + *t * d;
  return LocalHit{*t, Vec3(p.x(), p.y(), 0.0).normalized()};
}

std::optional<LocalHit> hitCylinder(double r, double h, const Vec3& o, const Vec3& d, double t_min,
                                    double t_max) {
  std::optional<LocalHit> best = hitTube(r, h, o, d, t_min, t_max);
  if (d.z() != 0.0) {
    for (double zc : {-h, h}) {
      const double t = (zc - o.z()) / d.z();
      if (t <= t_min || t >= t_max) continue;
      const Vec3 p = o + t * d;
      if (p.x() * p.x() + p.y() * p.y() <= r * r) keepNearest(best, t, Vec3(0, 0, zc > 0 ? 1 : -1));
    }
  }
  return best;
}

std::optional<LocalHit> hitCapsule(double r, double half_len, const Vec3& o, const Vec3& d,
                                   double t_min, double t_max) {
  std::optional<LocalHit> best = hitTube(r, half_len, o, d, t_min, t_max);
  for (double zc : {-half_len, half_len}) {
    if (auto h = hitSphere(Vec3(0, 0, zc), r, o, d, t_min, t_max)) keepNearest(best, h->t, h->n_S);
  }
  return best;
}

}  // namespace

Vec3 localHalfExtents(const Shape& shape) {
  return std::visit(Overloaded{[](const Box& b) -> Vec3 { return 0.5 * b.size_m; },
                               [](const Cylinder& c) -> Vec3 {
                                 return Vec3(c.radius_m, c.radius_m, 0.5 * c.height_m);
                               },
                               [](const Sphere& s) -> Vec3 { return Vec3::Constant(s.radius_m); },
                               [](const Capsule& c) -> Vec3 {
                                 return Vec3(c.radius_m, c.radius_m, 0.5 * c.length_m + c.radius_m);
                               }},
                    shape);
}

double shapeVolume(const Shape& shape) {
  using geometry::kPi;
  return std::visit(
      Overloaded{[](const Box& b) { return b.size_m.prod(); },
                 [](const Cylinder& c) { return kPi * c.radius_m * c.radius_m * c.height_m; },
                 [](const Sphere& s) { return 4.0 / 3.0 * kPi * std::pow(s.radius_m, 3); },
                 [](const Capsule& c) {
                   return kPi * c.radius_m * c.radius_m * c.length_m +
                          4.0 / 3.0 * kPi * std::pow(c.radius_m, 3);
                 }},
      shape);
}

geometry::Aabb worldBounds(const Shape& shape, const Pose& T_W_S) {
  const Vec3 half = localHalfExtents(shape);
  // The bounds of a rotated box: |R| * half.
  const Vec3 half_W = T_W_S.linear().cwiseAbs() * half;
  if (std::holds_alternative<Sphere>(shape)) {
    return {T_W_S.translation() - half, T_W_S.translation() + half};
  }
  return {T_W_S.translation() - half_W, T_W_S.translation() + half_W};
}

const char* shapeName(const Shape& shape) {
  return std::visit(
      Overloaded{[](const Box&) { return "box"; }, [](const Cylinder&) { return "cylinder"; },
                 [](const Sphere&) { return "sphere"; }, [](const Capsule&) { return "capsule"; }},
      shape);
}

std::optional<LocalHit> intersectLocal(const Shape& shape, const Vec3& o_S, const Vec3& d_S,
                                       double t_min, double t_max) {
  return std::visit(
      Overloaded{[&](const Box& b) { return hitBox(0.5 * b.size_m, o_S, d_S, t_min, t_max); },
                 [&](const Cylinder& c) {
                   return hitCylinder(c.radius_m, 0.5 * c.height_m, o_S, d_S, t_min, t_max);
                 },
                 [&](const Sphere& s) {
                   return hitSphere(Vec3::Zero(), s.radius_m, o_S, d_S, t_min, t_max);
                 },
                 [&](const Capsule& c) {
                   return hitCapsule(c.radius_m, 0.5 * c.length_m, o_S, d_S, t_min, t_max);
                 }},
      shape);
}

std::optional<double> intersectRay(const Shape& shape, const Pose& T_W_S, const Vec3& o_W,
                                   const Vec3& d_W, double t_max) {
  const Pose T_S_W = T_W_S.inverse();
  const auto hit = intersectLocal(shape, T_S_W * o_W, T_S_W.linear() * d_W, 0.0, t_max);
  if (!hit) return std::nullopt;
  return hit->t;
}

const char* toString(Material material) {
  switch (material) {
    case Material::kCardboard:
      return "cardboard";
    case Material::kMetal:
      return "metal";
    case Material::kPlastic:
      return "plastic";
    case Material::kPaper:
      return "paper";
    case Material::kCloth:
      return "cloth";
  }
  return "unknown";
}

std::optional<Material> materialFromString(const std::string& name) {
  for (Material m : {Material::kCardboard, Material::kMetal, Material::kPlastic, Material::kPaper,
                     Material::kCloth}) {
    if (name == toString(m)) return m;
  }
  return std::nullopt;
}

const char* toString(OccluderKind kind) {
  switch (kind) {
    case OccluderKind::kOpenBox:
      return "open_box";
    case OccluderKind::kWall:
      return "wall";
    case OccluderKind::kBin:
      return "bin";
  }
  return "unknown";
}

std::optional<OccluderKind> occluderKindFromString(const std::string& name) {
  for (OccluderKind k : {OccluderKind::kOpenBox, OccluderKind::kWall, OccluderKind::kBin}) {
    if (name == toString(k)) return k;
  }
  return std::nullopt;
}

const char* toString(TaskKind kind) {
  switch (kind) {
    case TaskKind::kRetrieve:
      return "retrieve";
    case TaskKind::kSort:
      return "sort";
  }
  return "unknown";
}

std::optional<TaskKind> taskKindFromString(const std::string& name) {
  for (TaskKind k : {TaskKind::kRetrieve, TaskKind::kSort}) {
    if (name == toString(k)) return k;
  }
  return std::nullopt;
}

bool isValidEpcHex(const std::string& epc_hex) {
  return epc_hex.size() == 24 && std::all_of(epc_hex.begin(), epc_hex.end(), [](char c) {
           return std::isxdigit(static_cast<unsigned char>(c)) != 0;
         });
}

std::vector<BoxPart> occluderParts(const Occluder& occ) {
  const Vec3& s = occ.size_m;
  auto part = [](const Vec3& center, const Vec3& size) {
    BoxPart p;
    p.T_O_P = Pose::Identity();
    p.T_O_P.translation() = center;
    p.size_m = size;
    return p;
  };
  if (occ.kind == OccluderKind::kWall) return {part(Vec3(0, 0, 0.5 * s.z()), s)};
  const double t = occ.wall_thickness_m;
  const double wall_h = s.z() - t;  // the walls stand on the floor panel
  const double wz = t + 0.5 * wall_h;
  return {
      part(Vec3(0, 0, 0.5 * t), Vec3(s.x(), s.y(), t)),
      part(Vec3(-0.5 * (s.x() - t), 0, wz), Vec3(t, s.y(), wall_h)),
      part(Vec3(0.5 * (s.x() - t), 0, wz), Vec3(t, s.y(), wall_h)),
      part(Vec3(0, -0.5 * (s.y() - t), wz), Vec3(s.x() - 2 * t, t, wall_h)),
      part(Vec3(0, 0.5 * (s.y() - t), wz), Vec3(s.x() - 2 * t, t, wall_h)),
  };
}

geometry::Aabb occluderInterior(const Occluder& occ) {
  const double t = occ.wall_thickness_m;
  const Vec3 half(0.5 * occ.size_m.x() - t, 0.5 * occ.size_m.y() - t, 0.0);
  return {Vec3(-half.x(), -half.y(), t), Vec3(half.x(), half.y(), occ.size_m.z())};
}

namespace {
Pose coverFrame(const Cover& c) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(c.yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(c.center_x_m, c.center_y_m, 0.0);
  return T;
}
}  // namespace

std::vector<CoverCell> coverCells(const Cover& c) {
  RFGRASP_CHECK(c.cells_x > 0 && c.cells_y > 0, "cover grid must be at least 1x1");
  RFGRASP_CHECK(c.cell_bottom_z_m.size() == static_cast<std::size_t>(c.cells_x * c.cells_y),
                "cover cells are not draped (call drapeCovers)");
  const Pose T_W_K = coverFrame(c);
  const double dx = c.size_x_m / c.cells_x;
  const double dy = c.size_y_m / c.cells_y;
  std::vector<CoverCell> cells;
  cells.reserve(c.cell_bottom_z_m.size());
  for (int iy = 0; iy < c.cells_y; ++iy) {
    for (int ix = 0; ix < c.cells_x; ++ix) {
      CoverCell cell;
      cell.size_m = Vec3(dx, dy, c.thickness_m);
      const Vec3 p_K(-0.5 * c.size_x_m + (ix + 0.5) * dx, -0.5 * c.size_y_m + (iy + 0.5) * dy, 0.0);
      cell.T_W_P = T_W_K;
      cell.T_W_P.translation() = T_W_K * p_K;
      cell.T_W_P.translation().z() =
          c.cell_bottom_z_m[static_cast<std::size_t>(iy * c.cells_x + ix)] + 0.5 * c.thickness_m;
      cells.push_back(cell);
    }
  }
  return cells;
}

void drapeCovers(Scene& scene) {
  // Everything a cover can rest on, as world bounds.
  std::vector<geometry::Aabb> supports;
  for (const Object& o : scene.objects) supports.push_back(worldBounds(o.shape, o.T_W_O));
  auto addOccluder = [&](const Occluder& occ) {
    for (const BoxPart& p : occluderParts(occ)) {
      supports.push_back(worldBounds(Box{p.size_m}, occ.T_W_O * p.T_O_P));
    }
  };
  for (const Occluder& occ : scene.occluders) addOccluder(occ);
  for (const Occluder& bin : scene.place_bins) addOccluder(bin);

  for (Cover& c : scene.covers) {
    c.cell_bottom_z_m.assign(static_cast<std::size_t>(c.cells_x * c.cells_y), 0.0);
    const auto flat = coverCells(c);
    constexpr double kShrink_m = 0.001;  // cells touching a neighbour's side do not rest on it
    // Only what lies under the sheet holds it up.
    geometry::Aabb sheet{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
    for (const CoverCell& cell : flat) {
      const geometry::Aabb b = worldBounds(Box{cell.size_m}, cell.T_W_P);
      sheet.min = sheet.min.cwiseMin(b.min);
      sheet.max = sheet.max.cwiseMax(b.max);
    }
    std::vector<geometry::Aabb> under;
    for (const geometry::Aabb& s : supports) {
      if (s.min.x() < sheet.max.x() && s.max.x() > sheet.min.x() && s.min.y() < sheet.max.y() &&
          s.max.y() > sheet.min.y()) {
        under.push_back(s);
      }
    }
    for (std::size_t i = 0; i < flat.size(); ++i) {
      geometry::Aabb cb = worldBounds(Box{flat[i].size_m}, flat[i].T_W_P);
      double z = 0.0;
      for (const geometry::Aabb& s : under) {
        // Horizontal gap between the cell's footprint and the support's (0 when they overlap);
        // the sheet falls off a support's top at kCoverDrapeSlope, like cloth over a pile.
        const double gx = std::max(
            {0.0, s.min.x() - (cb.max.x() - kShrink_m), (cb.min.x() + kShrink_m) - s.max.x()});
        const double gy = std::max(
            {0.0, s.min.y() - (cb.max.y() - kShrink_m), (cb.min.y() + kShrink_m) - s.max.y()});
        const double gap = std::hypot(gx, gy);
        const bool overlap = gx == 0.0 && gy == 0.0 && cb.min.x() + kShrink_m < s.max.x() &&
                             cb.max.x() - kShrink_m > s.min.x() &&
                             cb.min.y() + kShrink_m < s.max.y() &&
                             cb.max.y() - kShrink_m > s.min.y();
        z = std::max(z, overlap ? s.max.z() : s.max.z() - kCoverDrapeSlope * gap);
      }
      c.cell_bottom_z_m[i] = z;
    }
    // Later covers rest on earlier ones.
    for (const CoverCell& cell : coverCells(c)) {
      supports.push_back(worldBounds(Box{cell.size_m}, cell.T_W_P));
    }
  }
}

const Object* Scene::findObject(const std::string& object_name) const {
  for (const Object& o : objects) {
    if (o.name == object_name) return &o;
  }
  return nullptr;
}

namespace {

std::unexpected<Error> invalid(const std::string& entry, const std::string& what) {
  return fail(ErrorCode::kInvalidArgument, fmt::format("{}: {}", entry, what));
}

bool finite(const Vec3& v) { return v.allFinite(); }

Expected<void> checkColor(const std::string& entry, const Rgb& c) {
  for (double v : {c.r, c.g, c.b}) {
    if (!std::isfinite(v) || v < 0.0 || v > 1.0) {
      return invalid(entry, fmt::format("colour channels must lie in [0, 1], got [{}, {}, {}]", c.r,
                                        c.g, c.b));
    }
  }
  return {};
}

Expected<void> checkPose(const std::string& entry, const Pose& T) {
  if (!T.matrix().allFinite()) return invalid(entry, "pose has non-finite values");
  const double ortho = (T.linear() * T.linear().transpose() - geometry::Mat3::Identity()).norm();
  if (ortho > 1e-6) return invalid(entry, "rotation is not orthonormal");
  return {};
}

Expected<void> checkObjectShape(const std::string& entry, const Shape& shape) {
  constexpr double lo = SceneLimits::kObjectMinSize_m - 1e-9;
  constexpr double hi = SceneLimits::kObjectMaxSize_m + 1e-9;
  const auto range =
      fmt::format("[{}, {}] m", SceneLimits::kObjectMinSize_m, SceneLimits::kObjectMaxSize_m);
  if (const auto* b = std::get_if<Box>(&shape)) {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(b->size_m[i]) || b->size_m[i] < lo || b->size_m[i] > hi) {
        return invalid(entry + ".size",
                       fmt::format("each side must lie in {}, got [{}, {}, {}]", range,
                                   b->size_m.x(), b->size_m.y(), b->size_m.z()));
      }
    }
  } else if (const auto* c = std::get_if<Cylinder>(&shape)) {
    if (!(2 * c->radius_m >= lo && 2 * c->radius_m <= hi)) {
      return invalid(entry + ".radius",
                     fmt::format("the diameter must lie in {}, got radius {}", range, c->radius_m));
    }
    if (!(c->height_m >= lo && c->height_m <= hi)) {
      return invalid(entry + ".height", fmt::format("must lie in {}, got {}", range, c->height_m));
    }
  } else if (const auto* s = std::get_if<Sphere>(&shape)) {
    if (!(2 * s->radius_m >= lo && 2 * s->radius_m <= hi)) {
      return invalid(entry + ".radius",
                     fmt::format("the diameter must lie in {}, got radius {}", range, s->radius_m));
    }
  } else {
    return invalid(entry + ".shape", "objects are boxes, cylinders or spheres");
  }
  return {};
}

Expected<void> checkOccluder(const std::string& entry, const Occluder& occ) {
  if (auto r = checkPose(entry + ".pose", occ.T_W_O); !r) return r;
  const Vec3& s = occ.size_m;
  if (!finite(s) || (s.array() <= 0.0).any()) {
    return invalid(entry + ".size", "all three extents must be positive");
  }
  if (s.z() < SceneLimits::kOccluderMinHeight_m - 1e-9 ||
      s.z() > SceneLimits::kOccluderMaxHeight_m + 1e-9) {
    return invalid(entry + ".size", fmt::format("height must lie in [{}, {}] m, got {}",
                                                SceneLimits::kOccluderMinHeight_m,
                                                SceneLimits::kOccluderMaxHeight_m, s.z()));
  }
  if (s.x() > SceneLimits::kOccluderMaxFootprint_m + 1e-9 ||
      s.y() > SceneLimits::kOccluderMaxFootprint_m + 1e-9) {
    return invalid(entry + ".size", fmt::format("footprint sides must be at most {} m",
                                                SceneLimits::kOccluderMaxFootprint_m));
  }
  const double thick = occ.kind == OccluderKind::kWall ? s.y() : occ.wall_thickness_m;
  if (thick < SceneLimits::kWallMinThickness_m - 1e-9 ||
      thick > SceneLimits::kWallMaxThickness_m + 1e-9) {
    return invalid(
        entry + (occ.kind == OccluderKind::kWall ? ".size" : ".wall_thickness"),
        fmt::format("wall thickness must lie in [{}, {}] m, got {}",
                    SceneLimits::kWallMinThickness_m, SceneLimits::kWallMaxThickness_m, thick));
  }
  if (occ.kind != OccluderKind::kWall && (2 * thick >= s.x() || 2 * thick >= s.y())) {
    return invalid(entry + ".wall_thickness", "walls leave no interior");
  }
  if (!(occ.mass_kg > 0.0) || !std::isfinite(occ.mass_kg)) {
    return invalid(entry + ".mass", "must be positive");
  }
  return checkColor(entry + ".color", occ.color);
}

}  // namespace

Expected<void> validateScene(const Scene& scene) {
  const Table& t = scene.table;
  if (!(t.x_min_m < t.x_max_m) || !(t.y_min_m < t.y_max_m)) {
    return invalid("table", "x_min < x_max and y_min < y_max must hold");
  }
  if (!(t.thickness_m > 0.0) || !(t.floor_z_m < -t.thickness_m)) {
    return invalid("table", "thickness must be positive and the floor below the table's underside");
  }
  if (auto r = checkColor("table.color", t.color); !r) return r;
  if (auto r = checkColor("table.floor_color", t.floor_color); !r) return r;
  if (!scene.initial_q.allFinite()) return invalid("initial_q", "joint values must be finite");

  std::set<std::string> names;
  auto checkName = [&](const std::string& entry, const std::string& name) -> Expected<void> {
    if (name.empty()) return invalid(entry + ".name", "must not be empty");
    if (!names.insert(name).second) {
      return invalid(entry + ".name", fmt::format("'{}' is used twice", name));
    }
    return {};
  };
  auto onTable = [&](double x, double y) {
    return x >= t.x_min_m - 1e-9 && x <= t.x_max_m + 1e-9 && y >= t.y_min_m - 1e-9 &&
           y <= t.y_max_m + 1e-9;
  };

  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& o = scene.objects[i];
    const std::string entry = fmt::format("objects[{}]", i);
    if (auto r = checkName(entry, o.name); !r) return r;
    if (auto r = checkObjectShape(entry, o.shape); !r) return r;
    if (auto r = checkPose(entry + ".pose", o.T_W_O); !r) return r;
    const Vec3& p = o.T_W_O.translation();
    if (!onTable(p.x(), p.y())) {
      return invalid(entry + ".pose",
                     fmt::format("centre ({:.3f}, {:.3f}) is off the table", p.x(), p.y()));
    }
    if (worldBounds(o.shape, o.T_W_O).min.z() < -1e-4) {
      return invalid(entry + ".pose", "the object reaches below the table top (z = 0)");
    }
    if (auto r = checkColor(entry + ".color", o.color); !r) return r;
    if (!(o.mass_kg > 0.0) || !std::isfinite(o.mass_kg))
      return invalid(entry + ".mass", "must be positive");
    if (o.tag) {
      if (!isValidEpcHex(o.tag->epc_hex)) {
        return invalid(
            entry + ".tag.epc",
            fmt::format("must be 24 hexadecimal digits (96 bits), got '{}'", o.tag->epc_hex));
      }
      if (!finite(o.tag->p_O)) return invalid(entry + ".tag.offset", "must be finite");
    }
  }
  std::set<std::string> epcs;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& tag = scene.objects[i].tag;
    if (!tag) continue;
    std::string upper = tag->epc_hex;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (!epcs.insert(upper).second) {
      return invalid(fmt::format("objects[{}].tag.epc", i),
                     fmt::format("EPC {} is used twice", upper));
    }
  }
  for (std::size_t i = 0; i < scene.occluders.size(); ++i) {
    const std::string entry = fmt::format("occluders[{}]", i);
    if (auto r = checkName(entry, scene.occluders[i].name); !r) return r;
    if (auto r = checkOccluder(entry, scene.occluders[i]); !r) return r;
  }
  for (std::size_t i = 0; i < scene.place_bins.size(); ++i) {
    const std::string entry = fmt::format("place_bins[{}]", i);
    if (auto r = checkName(entry, scene.place_bins[i].name); !r) return r;
    if (scene.place_bins[i].kind == OccluderKind::kWall) {
      return invalid(entry + ".kind", "a place bin must be a bin or an open box");
    }
    if (auto r = checkOccluder(entry, scene.place_bins[i]); !r) return r;
  }
  for (std::size_t i = 0; i < scene.covers.size(); ++i) {
    const Cover& c = scene.covers[i];
    const std::string entry = fmt::format("covers[{}]", i);
    if (auto r = checkName(entry, c.name); !r) return r;
    if (!(c.size_x_m > 0.0 && c.size_y_m > 0.0 && c.size_x_m <= 1.5 && c.size_y_m <= 1.5)) {
      return invalid(entry + ".size", "both sides must lie in (0, 1.5] m");
    }
    if (!(c.thickness_m > 0.0 && c.thickness_m <= 0.05)) {
      return invalid(entry + ".thickness", "must lie in (0, 0.05] m");
    }
    if (c.cells_x < 1 || c.cells_y < 1 || c.cells_x > 64 || c.cells_y > 64) {
      return invalid(entry + ".cells", fmt::format("grid must be 1..64 cells per side, got {}x{}",
                                                   c.cells_x, c.cells_y));
    }
    if (!c.cell_bottom_z_m.empty() &&
        c.cell_bottom_z_m.size() != static_cast<std::size_t>(c.cells_x * c.cells_y)) {
      return invalid(entry + ".heights",
                     fmt::format("expected {} heights (cells_x * cells_y), got {}",
                                 c.cells_x * c.cells_y, c.cell_bottom_z_m.size()));
    }
    for (double z : c.cell_bottom_z_m) {
      if (!std::isfinite(z) || z < -1e-6)
        return invalid(entry + ".heights", "heights must be >= 0");
    }
    if (!std::isfinite(c.center_x_m + c.center_y_m + c.yaw_rad) ||
        !onTable(c.center_x_m, c.center_y_m)) {
      return invalid(entry + ".center", "must be finite and on the table");
    }
    if (!(c.mass_kg > 0.0) || !std::isfinite(c.mass_kg))
      return invalid(entry + ".mass", "must be positive");
    if (auto r = checkColor(entry + ".color", c.color); !r) return r;
  }

  if (scene.targets.empty()) return invalid("targets", "name at least one tagged object");
  if (scene.task == TaskKind::kRetrieve && scene.targets.size() != 1) {
    return invalid("targets", fmt::format("a retrieve task has exactly one target, got {}",
                                          scene.targets.size()));
  }
  if (scene.task == TaskKind::kSort && scene.place_bins.empty()) {
    return invalid("place_bins", "a sort task needs at least one place bin");
  }
  std::set<std::string> seen_targets;
  for (std::size_t i = 0; i < scene.targets.size(); ++i) {
    const std::string entry = fmt::format("targets[{}]", i);
    const Object* o = scene.findObject(scene.targets[i]);
    if (o == nullptr) return invalid(entry, fmt::format("no object named '{}'", scene.targets[i]));
    if (!o->tag) return invalid(entry, fmt::format("object '{}' carries no RFID tag", o->name));
    if (!seen_targets.insert(o->name).second)
      return invalid(entry, fmt::format("'{}' is listed twice", o->name));
  }
  return {};
}

}  // namespace rfgrasp::sim
