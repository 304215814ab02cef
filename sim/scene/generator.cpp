#include "sim/scene/generator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "sim/scene/nominal_camera.hpp"
#include "sim/scene/visibility.hpp"

namespace rfgrasp::sim {

const char* toString(ScenarioKind kind) {
  switch (kind) {
    case ScenarioKind::kOcclusion:
      return "occlusion";
    case ScenarioKind::kCover:
      return "cover";
    case ScenarioKind::kTwoBoxes:
      return "two-boxes";
    case ScenarioKind::kSort:
      return "sort";
  }
  return "unknown";
}

std::optional<ScenarioKind> scenarioKindFromString(const std::string& name) {
  for (ScenarioKind k : {ScenarioKind::kOcclusion, ScenarioKind::kCover, ScenarioKind::kTwoBoxes,
                         ScenarioKind::kSort}) {
    if (name == toString(k)) return k;
  }
  return std::nullopt;
}

GeneratorOptions::GeneratorOptions() : initial_q(defaultInitialQ()) {}

int paperObjectCount(int num_occluders) {
  constexpr std::array<int, 6> kN = {5, 1, 5, 10, 13, 15};
  RFGRASP_CHECK(num_occluders >= 0 && num_occluders <= 5, "M must lie in 0..5");
  return kN[static_cast<std::size_t>(num_occluders)];
}

std::string sgtin96EpcHex(std::uint32_t company_prefix, std::uint32_t item_reference,
                          std::uint64_t serial, int filter) {
  RFGRASP_CHECK(company_prefix < (1u << 24) && company_prefix <= 9'999'999u,
                "a 7-digit company prefix fits partition 5");
  RFGRASP_CHECK(item_reference <= 999'999u, "partition 5 leaves 6 digits for the item reference");
  RFGRASP_CHECK(serial < (std::uint64_t{1} << 38), "the SGTIN-96 serial has 38 bits");
  RFGRASP_CHECK(filter >= 0 && filter < 8, "the filter value has 3 bits");
  std::array<std::uint8_t, 12> bytes{};
  int bit = 0;
  auto put = [&](std::uint64_t value, int width) {
    for (int i = width - 1; i >= 0; --i, ++bit) {
      if ((value >> i) & 1u)
        bytes[static_cast<std::size_t>(bit / 8)] |= static_cast<std::uint8_t>(0x80u >> (bit % 8));
    }
  };
  put(0x30, 8);  // SGTIN-96 header
  put(static_cast<std::uint64_t>(filter), 3);
  put(5, 3);  // partition 5: 24-bit company prefix, 20-bit item reference
  put(company_prefix, 24);
  put(item_reference, 20);
  put(serial, 38);
  RFGRASP_CHECK(bit == 96, "SGTIN-96 layout");
  std::string hex;
  for (std::uint8_t b : bytes) hex += fmt::format("{:02X}", b);
  return hex;
}

namespace {

using Vec2 = Eigen::Vector2d;

constexpr std::uint32_t kCompanyPrefix = 614141;  // the GS1 example prefix 0614141
constexpr std::uint32_t kTargetItemReference = 812345;

// A rotated rectangle on the table (xy), for footprint overlap tests.
struct Rect2 {
  Vec2 c = Vec2::Zero();
  Vec2 half = Vec2::Zero();
  double yaw = 0.0;
};

bool rectsOverlap(const Rect2& a, const Rect2& b, double margin) {
  const std::array<Vec2, 4> axes = {
      Vec2(std::cos(a.yaw), std::sin(a.yaw)), Vec2(-std::sin(a.yaw), std::cos(a.yaw)),
      Vec2(std::cos(b.yaw), std::sin(b.yaw)), Vec2(-std::sin(b.yaw), std::cos(b.yaw))};
  auto radius = [](const Rect2& r, const Vec2& axis) {
    const Vec2 ux(std::cos(r.yaw), std::sin(r.yaw));
    const Vec2 uy(-std::sin(r.yaw), std::cos(r.yaw));
    return r.half.x() * std::abs(ux.dot(axis)) + r.half.y() * std::abs(uy.dot(axis));
  };
  for (const Vec2& axis : axes) {
    const double dist = std::abs((b.c - a.c).dot(axis));
    if (dist > radius(a, axis) + radius(b, axis) + margin) return false;
  }
  return true;
}

double yawOf(const Pose& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

Pose planarPose(double x, double y, double z, double yaw) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(x, y, z);
  return T;
}

// Where objects of a pile go: a rectangle (half extents in its frame) on a floor at T_W_R.
struct Region {
  Pose T_W_R = Pose::Identity();
  Vec2 half = Vec2::Zero();
  int occluder = -1;  ///< the occluder that hides it, -1 for an open pile
};

const std::array<Rgb, 9> kDistractorPalette = {{
    {0.75, 0.12, 0.10},  // red
    {0.12, 0.25, 0.70},  // blue
    {0.85, 0.75, 0.10},  // yellow
    {0.90, 0.45, 0.10},  // orange
    {0.50, 0.20, 0.60},  // purple
    {0.85, 0.85, 0.85},  // white
    {0.12, 0.12, 0.12},  // black
    {0.90, 0.50, 0.60},  // pink
    {0.45, 0.30, 0.15},  // brown
}};
constexpr Rgb kTargetGreen{0.12, 0.62, 0.20};

class Builder {
 public:
  Builder(const GeneratorOptions& opt, std::mt19937_64& rng, Pose T_W_C)
      : opt_(opt), rng_(rng), T_W_C_(std::move(T_W_C)) {}

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int uniformInt(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

  Scene& scene() { return scene_; }
  const Pose& camera() const { return T_W_C_; }

  /// Point where the optical axis meets the table top; empty when it looks away.
  std::optional<Vec2> lookAt() const {
    const Vec3 o = T_W_C_.translation();
    const Vec3 d = T_W_C_.linear().col(2);
    if (d.z() >= -1e-6 || o.z() <= 0.0) return std::nullopt;
    const double t = -o.z() / d.z();
    const Vec3 p = o + t * d;
    const Table& tb = scene_.table;
    if (p.x() < tb.x_min_m || p.x() > tb.x_max_m || p.y() < tb.y_min_m || p.y() > tb.y_max_m) {
      return std::nullopt;
    }
    return Vec2(p.x(), p.y());
  }

  Vec2 cameraXy() const { return T_W_C_.translation().head<2>(); }

  /// The initial camera moved sideways so that it looks at `at` as it looks at `focus`: the
  /// first view the arm gets of a region once it has come over it.
  Pose viewOver(const Vec2& at, const Vec2& focus) const {
    Pose T = T_W_C_;
    T.translation().head<2>() += at - focus;
    return T;
  }

  // --- footprints ---
  bool footprintFree(const Rect2& r, double margin) const {
    const Table& tb = scene_.table;
    // Keep the whole footprint on the table and within the arm's comfortable reach.
    const Vec2 ux(std::cos(r.yaw), std::sin(r.yaw)), uy(-std::sin(r.yaw), std::cos(r.yaw));
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Vec2 p = r.c + sx * r.half.x() * ux + sy * r.half.y() * uy;
        if (p.x() < tb.x_min_m + 0.02 || p.x() > tb.x_max_m - 0.02 || p.y() < tb.y_min_m + 0.02 ||
            p.y() > tb.y_max_m - 0.02) {
          return false;
        }
      }
    }
    const double reach = r.c.norm();
    if (reach < 0.33 || reach > 0.82) return false;
    for (const ClearArea& a : opt_.keep_clear) {
      // The distance from the disc's centre to the rectangle, in the rectangle's frame.
      const Vec2 d = Vec2(a.x_m, a.y_m) - r.c;
      const Vec2 local(std::abs(d.dot(ux)), std::abs(d.dot(uy)));
      if ((local - r.half).cwiseMax(Vec2::Zero()).norm() < a.radius_m + margin) return false;
    }
    for (const Rect2& other : reserved_) {
      if (rectsOverlap(r, other, margin)) return false;
    }
    return true;
  }
  void reserve(const Rect2& r) { reserved_.push_back(r); }

  // --- occluders ---
  Rgb occluderColor(Material m) {
    switch (m) {
      case Material::kCardboard:
        return {0.62 + uniform(-0.04, 0.04), 0.47 + uniform(-0.04, 0.04), 0.30};
      case Material::kMetal:
        return {0.60, 0.62, 0.65};
      default:
        return chance(0.5) ? Rgb{0.30, 0.35, 0.55} : Rgb{0.62, 0.16, 0.12};
    }
  }

  /// An occluder of `kind` at `center` with yaw; returns its region or empty when it does not fit.
  std::optional<Region> tryOccluder(OccluderKind kind, const Vec2& center, double yaw, double scale,
                                    int index) {
    Occluder occ;
    occ.kind = kind;
    occ.T_W_O = planarPose(center.x(), center.y(), 0.0, yaw);
    Region region;
    region.occluder = static_cast<int>(scene_.occluders.size());
    Rect2 footprint;
    switch (kind) {
      case OccluderKind::kOpenBox:
        occ.name = fmt::format("box_{}", index);
        occ.size_m =
            Vec3(uniform(0.22, 0.32) * scale, uniform(0.22, 0.32) * scale, uniform(0.15, 0.24));
        occ.wall_thickness_m = 0.006;
        occ.material = Material::kCardboard;
        occ.mass_kg = 0.4;
        occ.fixed = false;
        break;
      case OccluderKind::kBin:
        occ.name = fmt::format("bin_{}", index);
        occ.size_m =
            Vec3(uniform(0.24, 0.34) * scale, uniform(0.22, 0.30) * scale, uniform(0.16, 0.28));
        occ.wall_thickness_m = 0.008;
        occ.material = chance(0.3) ? Material::kMetal : Material::kPlastic;
        occ.mass_kg = occ.material == Material::kMetal ? 2.5 : 1.0;
        occ.fixed = true;
        break;
      case OccluderKind::kWall:
        occ.name = fmt::format("wall_{}", index);
        occ.size_m = Vec3(uniform(0.26, 0.38) * scale, uniform(0.01, 0.02), uniform(0.18, 0.30));
        occ.material = chance(0.6) ? Material::kCardboard
                                   : (chance(0.5) ? Material::kMetal : Material::kPlastic);
        occ.mass_kg = 1.0;
        occ.fixed = true;
        break;
    }
    if (!opt_.metal_occluders && occ.material == Material::kMetal) {
      occ.material = Material::kPlastic;
      occ.mass_kg = 1.0;
    }
    occ.color = occluderColor(occ.material);
    if (kind == OccluderKind::kWall) {
      // The wall's +y side faces away from the camera; the region lies there.
      const double depth = uniform(0.10, 0.14);
      const Vec2 ny(-std::sin(yaw), std::cos(yaw));
      const Vec2 rc = center + ny * (0.5 * occ.size_m.y() + 0.008 + 0.5 * depth);
      region.T_W_R = planarPose(rc.x(), rc.y(), 0.0, yaw);
      region.half = Vec2(0.5 * occ.size_m.x() - 0.02, 0.5 * depth);
      const Vec2 fc = center + ny * (0.5 * (0.008 + depth));
      footprint = {fc, Vec2(0.5 * occ.size_m.x(), 0.5 * (occ.size_m.y() + 0.008 + depth)), yaw};
    } else {
      const geometry::Aabb in = occluderInterior(occ);
      region.T_W_R = occ.T_W_O * planarPose(0, 0, in.min.z(), 0.0);
      region.half = Vec2(in.max.x() - 0.004, in.max.y() - 0.004);
      footprint = {center, 0.5 * occ.size_m.head<2>(), yaw};
    }
    if (!footprintFree(footprint, 0.03)) return std::nullopt;
    reserve(footprint);
    scene_.occluders.push_back(occ);
    return region;
  }

  OccluderKind randomOccluderKind() {
    const double u = uniform(0.0, 1.0);
    return u < 0.45 ? OccluderKind::kOpenBox
                    : (u < 0.75 ? OccluderKind::kWall : OccluderKind::kBin);
  }

  /// The occluder that hides the target's region, near where the camera looks.
  std::optional<Region> focusOccluder(OccluderKind kind, const Vec2& focus) {
    for (int tries = 0; tries < 30; ++tries) {
      const Vec2 toward = (focus - cameraXy()).normalized();
      if (kind == OccluderKind::kWall) {
        // Across the line of sight, a little in front of where the camera looks.
        const double yaw =
            std::atan2(toward.y(), toward.x()) - geometry::kPi / 2 + uniform(-0.25, 0.25);
        const Vec2 c =
            focus - toward * uniform(0.02, 0.08) + Vec2(uniform(-0.04, 0.04), uniform(-0.04, 0.04));
        if (auto r = tryOccluder(kind, c, yaw, 1.0, 0)) return r;
      } else {
        const Vec2 c = focus + Vec2(uniform(-0.06, 0.06), uniform(-0.06, 0.06));
        if (auto r = tryOccluder(kind, c, uniform(-geometry::kPi, geometry::kPi), 1.0, 0)) return r;
      }
    }
    return std::nullopt;
  }

  /// Another occluder anywhere on the table.
  std::optional<Region> otherOccluder(int index, double scale) {
    for (int tries = 0; tries < 80; ++tries) {
      const OccluderKind kind = randomOccluderKind();
      const Table& tb = scene_.table;
      const Vec2 c(uniform(tb.x_min_m + 0.12, tb.x_max_m - 0.12),
                   uniform(tb.y_min_m + 0.12, tb.y_max_m - 0.12));
      double yaw = uniform(-geometry::kPi, geometry::kPi);
      if (kind == OccluderKind::kWall) {
        const Vec2 toward = (c - cameraXy()).normalized();
        yaw = std::atan2(toward.y(), toward.x()) - geometry::kPi / 2 + uniform(-0.3, 0.3);
      }
      if (auto r = tryOccluder(kind, c, yaw, scale, index)) return r;
    }
    return std::nullopt;
  }

  std::optional<Region> openRegion(const Vec2& c, double half, double yaw) {
    Region r;
    r.T_W_R = planarPose(c.x(), c.y(), 0.0, yaw);
    r.half = Vec2(half, half);
    const Rect2 fp{c, r.half, yaw};
    if (!footprintFree(fp, 0.03)) return std::nullopt;
    reserve(fp);
    return r;
  }

  bool placeBin(bool white) {
    Occluder bin;
    bin.name = "place_bin";
    bin.kind = OccluderKind::kBin;
    bin.size_m = Vec3(0.24, 0.30, 0.15);
    bin.wall_thickness_m = 0.006;
    bin.material = Material::kPlastic;
    bin.color = white ? Rgb{0.92, 0.92, 0.92} : Rgb{0.25, 0.28, 0.32};
    bin.mass_kg = 0.8;
    bin.fixed = true;
    for (int tries = 0; tries < 20; ++tries) {
      const Vec2 c(uniform(0.36, 0.42), uniform(-0.46, -0.40));
      bin.T_W_O = planarPose(c.x(), c.y(), 0.0, 0.0);
      const Rect2 fp{c, 0.5 * bin.size_m.head<2>(), 0.0};
      if (!footprintFree(fp, 0.03)) continue;
      reserve(fp);
      scene_.place_bins.push_back(bin);
      return true;
    }
    return false;
  }

  // --- objects ---
  /// A distractor whose largest side is at most max_side_m (<= 0.12).
  Shape randomShape(double max_side_m = 0.09) {
    const double u = uniform(0.0, 1.0);
    if (u < 0.5) {
      return Box{
          Vec3(uniform(0.03, max_side_m), uniform(0.03, max_side_m), uniform(0.03, max_side_m))};
    }
    if (u < 0.8)
      return Cylinder{uniform(0.015, 0.5 * max_side_m),
                      uniform(0.03, std::min(0.11, max_side_m + 0.02))};
    return Sphere{uniform(0.015, std::min(0.04, 0.5 * max_side_m))};
  }
  Shape targetShape() {
    if (chance(0.6))
      return Box{Vec3(uniform(0.04, 0.07), uniform(0.04, 0.07), uniform(0.04, 0.08))};
    return Cylinder{uniform(0.02, 0.035), uniform(0.05, 0.10)};
  }
  double massFor(const Shape& s) {
    return std::clamp(shapeVolume(s) * uniform(250.0, 700.0), 0.02, 0.6);
  }

  std::string epc(std::uint32_t item_reference) {
    const std::uint64_t serial =
        std::uniform_int_distribution<std::uint64_t>(1, (std::uint64_t{1} << 38) - 1)(rng_);
    return sgtin96EpcHex(kCompanyPrefix, item_reference, serial);
  }
  std::uint32_t distractorItemReference() {
    std::uint32_t ref = 0;
    do {
      ref = static_cast<std::uint32_t>(uniformInt(100000, 799999));
    } while (ref == kTargetItemReference);
    return ref;
  }

  /// Drops `shape` into the region at a random spot (near `near_R`, in the region frame, when
  /// given): it rests on the region's floor or on the highest object under it.
  std::optional<std::size_t> drop(const Region& region, const Shape& shape, const std::string& name,
                                  const Rgb& color, std::optional<Vec2> near_R = std::nullopt,
                                  double near_radius = 0.0, int tries = 40) {
    const double region_yaw = yawOf(region.T_W_R);
    const double floor_z = region.T_W_R.translation().z();
    for (int attempt = 0; attempt < tries; ++attempt) {
      const double yaw_local =
          std::holds_alternative<Box>(shape) ? uniform(-geometry::kPi, geometry::kPi) : 0.0;
      const Vec3 h = localHalfExtents(shape);
      const double c = std::abs(std::cos(yaw_local)), s = std::abs(std::sin(yaw_local));
      const Vec2 fh(c * h.x() + s * h.y(), s * h.x() + c * h.y());  // footprint half, region frame
      const Vec2 room = region.half - fh;
      if (room.x() < 0.0 || room.y() < 0.0) return std::nullopt;
      Vec2 p;
      if (near_R) {
        p = *near_R + Vec2(uniform(-near_radius, near_radius), uniform(-near_radius, near_radius));
        p = p.cwiseMax(-room).cwiseMin(room);
      } else {
        p = Vec2(uniform(-room.x(), room.x()), uniform(-room.y(), room.y()));
      }
      Pose T_W_O = region.T_W_R * planarPose(p.x(), p.y(), 0.0, yaw_local);
      T_W_O.translation().z() = 0.0;
      // Rest on the highest object under the footprint.
      geometry::Aabb fb = worldBounds(shape, T_W_O);
      double support_z = floor_z;
      const Object* supporter = nullptr;
      for (const Object& o : scene_.objects) {
        const geometry::Aabb ob = worldBounds(o.shape, o.T_W_O);
        const bool overlap = fb.min.x() < ob.max.x() && fb.max.x() > ob.min.x() &&
                             fb.min.y() < ob.max.y() && fb.max.y() > ob.min.y();
        if (overlap && ob.max.z() > support_z) {
          support_z = ob.max.z();
          supporter = &o;
        }
      }
      if (supporter != nullptr) {
        // Plausible stacks only: on a flat top, centre over the supporter, not too tall.
        if (std::holds_alternative<Sphere>(supporter->shape)) continue;
        const geometry::Aabb sb = worldBounds(supporter->shape, supporter->T_W_O);
        const Vec3 pc = T_W_O.translation();
        if (pc.x() < sb.min.x() || pc.x() > sb.max.x() || pc.y() < sb.min.y() ||
            pc.y() > sb.max.y())
          continue;
        if (support_z - floor_z > 0.16) continue;
      }
      T_W_O.translation().z() = support_z + h.z() + 0.001;
      // Clear of every occluder and bin wall.
      const Rect2 obj_fp{T_W_O.translation().head<2>(), h.head<2>(), yawOf(T_W_O)};
      const geometry::Aabb wb = worldBounds(shape, T_W_O);
      bool clear = true;
      for (const auto* list : {&scene_.occluders, &scene_.place_bins}) {
        for (const Occluder& occ : *list) {
          for (const BoxPart& part : occluderParts(occ)) {
            const Pose T = occ.T_W_O * part.T_O_P;
            const double z0 = T.translation().z() - 0.5 * part.size_m.z();
            const double z1 = T.translation().z() + 0.5 * part.size_m.z();
            if (wb.max.z() <= z0 || wb.min.z() >= z1) continue;
            if (rectsOverlap(
                    obj_fp, Rect2{T.translation().head<2>(), 0.5 * part.size_m.head<2>(), yawOf(T)},
                    0.002)) {
              clear = false;
            }
          }
        }
      }
      if (!clear) continue;
      const Table& tb = scene_.table;
      if (wb.min.x() < tb.x_min_m || wb.max.x() > tb.x_max_m || wb.min.y() < tb.y_min_m ||
          wb.max.y() > tb.y_max_m)
        continue;
      Object o;
      o.name = name;
      o.shape = shape;
      o.T_W_O = T_W_O;
      o.color = color;
      o.mass_kg = massFor(shape);
      scene_.objects.push_back(o);
      (void)region_yaw;
      return scene_.objects.size() - 1;
    }
    return std::nullopt;
  }

  Rgb distractorColor() {
    Rgb c =
        kDistractorPalette[static_cast<std::size_t>(uniformInt(0, kDistractorPalette.size() - 1))];
    auto jitter = [&](double v) { return std::clamp(v + uniform(-0.04, 0.04), 0.0, 1.0); };
    return {jitter(c.r), jitter(c.g), jitter(c.b)};
  }

  void tagTarget(std::size_t index) {
    Object& o = scene_.objects[index];
    o.tag = RfidTag{epc(kTargetItemReference), Vec3(0, 0, localHalfExtents(o.shape).z())};
  }
  void maybeTagDistractor(std::size_t index) {
    if (!chance(0.4)) return;
    Object& o = scene_.objects[index];
    o.tag = RfidTag{epc(distractorItemReference()), Vec3(0, 0, localHalfExtents(o.shape).z())};
  }

  bool inImage(const Vec3& p_W, const Pose& T_W_C) const {
    const Vec3 p = T_W_C.inverse() * p_W;
    if (p.z() <= opt_.intrinsics.depth_min_m) return false;
    const double u = opt_.intrinsics.fx_px * p.x() / p.z() + opt_.intrinsics.cx_px;
    const double v = opt_.intrinsics.fy_px * p.y() / p.z() + opt_.intrinsics.cy_px;
    return u >= 0 && v >= 0 && u < opt_.intrinsics.width_px && v < opt_.intrinsics.height_px;
  }
  bool occlusionHolds(std::size_t index, TargetOcclusion want, double max_fraction) const {
    return occlusionHolds(index, want, max_fraction, T_W_C_);
  }
  /// The same, seen by a camera at T_W_C instead of the initial one.
  bool occlusionHolds(std::size_t index, TargetOcclusion want, double max_fraction,
                      const Pose& T_W_C) const {
    if (!inImage(scene_.objects[index].T_W_O.translation(), T_W_C)) return false;
    const VisibilityEstimate v = estimateVisibility(scene_, index, T_W_C, opt_.intrinsics);
    if (want == TargetOcclusion::kFull) return v.visible == 0;
    return v.candidates >= 10 && v.visible >= 3 && v.fraction() <= max_fraction;
  }

  /// A cover over the given objects (their bounds plus a margin), in the region's frame.
  void coverObjects(const std::vector<std::size_t>& indices, const Pose& T_W_R, double margin,
                    const std::string& name) {
    Vec2 lo = Vec2::Constant(1e9), hi = Vec2::Constant(-1e9);
    const Pose T_R_W = T_W_R.inverse();
    for (std::size_t i : indices) {
      const Object& o = scene_.objects[i];
      const Vec3 h = localHalfExtents(o.shape);
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) {
          const Vec3 p = T_R_W * (o.T_W_O * Vec3(sx * h.x(), sy * h.y(), 0.0));
          lo = lo.cwiseMin(p.head<2>());
          hi = hi.cwiseMax(p.head<2>());
        }
      }
    }
    Cover c;
    c.name = name;
    const Vec3 center = T_W_R * Vec3(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.0);
    c.center_x_m = center.x();
    c.center_y_m = center.y();
    c.yaw_rad = yawOf(T_W_R);
    c.size_x_m = hi.x() - lo.x() + 2 * margin;
    c.size_y_m = hi.y() - lo.y() + 2 * margin;
    c.thickness_m = 0.004;
    c.mass_kg = 0.04 + 0.2 * c.size_x_m * c.size_y_m;
    c.material = chance(0.7) ? Material::kPaper : Material::kCloth;
    c.color = c.material == Material::kPaper ? Rgb{0.92, 0.91, 0.88} : Rgb{0.55, 0.57, 0.62};
    c.cells_x = std::clamp(static_cast<int>(std::ceil(c.size_x_m / 0.02)), 4, 32);
    c.cells_y = std::clamp(static_cast<int>(std::ceil(c.size_y_m / 0.02)), 4, 32);
    scene_.covers.push_back(c);
    drapeCovers(scene_);
  }

 private:
  const GeneratorOptions& opt_;
  std::mt19937_64& rng_;
  Pose T_W_C_;
  Scene scene_;
  std::vector<Rect2> reserved_;
};

std::string itemName(int i) { return fmt::format("item_{:02d}", i); }

// Paper Table I: M occluders, N objects, the target partly or fully hidden.
std::optional<Scene> attemptOcclusion(Builder& b, const GeneratorOptions& opt, const Vec2& focus,
                                      int n) {
  const int m = opt.num_occluders;
  if (!b.placeBin(false)) return std::nullopt;
  std::vector<Region> regions;
  if (m > 0) {
    auto r0 = b.focusOccluder(b.randomOccluderKind(), focus);
    if (!r0) return std::nullopt;
    regions.push_back(*r0);
    const double scale = m >= 4 ? 0.8 : 1.0;
    for (int i = 1; i < m; ++i) {
      auto r = b.otherOccluder(i, scale);
      if (!r) return std::nullopt;
      regions.push_back(*r);
    }
  } else {
    auto r = b.openRegion(focus + Vec2(b.uniform(-0.05, 0.05), b.uniform(-0.05, 0.05)), 0.11,
                          b.uniform(-1.0, 1.0));
    if (!r) return std::nullopt;
    regions.push_back(*r);
  }

  // The target's region: the one the camera looks at, or any of them. It goes first.
  std::size_t target_region = 0;
  if (opt.target_region == TargetRegion::kAnyOccluded && m > 1) {
    target_region = static_cast<std::size_t>(b.uniformInt(0, m - 1));
  }
  std::swap(regions[0], regions[target_region]);
  // Its occlusion is judged from the first view of its region: the initial camera's, or that
  // camera moved over the region.
  const Pose T_W_judge =
      target_region == 0 ? b.camera() : b.viewOver(regions[0].T_W_R.translation().head<2>(), focus);

  // The target first, where its region hides it as asked.
  const Shape target_shape = b.targetShape();
  std::optional<std::size_t> target;
  for (int tries = 0; tries < 40 && !target; ++tries) {
    auto idx = b.drop(regions[0], target_shape, "target", kTargetGreen, std::nullopt, 0.0, 5);
    if (!idx) continue;
    // With an occluder, the occluder alone must already hide part (or all) of the target; and
    // the arm must reach it.
    const Object& o = b.scene().objects[*idx];
    const bool ok = (m == 0 || b.occlusionHolds(*idx, opt.occlusion, 0.8, T_W_judge)) &&
                    (!opt.reachable ||
                     opt.reachable(o.T_W_O * Vec3(0, 0, localHalfExtents(o.shape).z()), b.scene()));
    if (ok) {
      target = idx;
    } else {
      b.scene().objects.pop_back();
    }
  }
  if (!target) return std::nullopt;
  b.tagTarget(*target);

  // Distractors: one on top of the target (it is "under others") when there are any and the
  // target needs it or by chance; the rest spread over the regions, the target's first.
  int next = 1;
  const Object target_obj = b.scene().objects[*target];
  const Vec2 target_R = (regions[0].T_W_R.inverse() * target_obj.T_W_O.translation()).head<2>();
  const int on_top = (n > 1 && (m == 0 || b.chance(0.5))) ? std::min(n - 1, m == 0 ? 2 : 1) : 0;
  for (int k = 0; k < on_top; ++k) {
    Shape s = Box{Vec3(b.uniform(0.05, 0.09), b.uniform(0.05, 0.09), b.uniform(0.03, 0.06))};
    auto idx = b.drop(regions[0], s, itemName(next), b.distractorColor(), target_R, 0.015, 30);
    if (!idx) return std::nullopt;
    b.maybeTagDistractor(*idx);
    ++next;
  }
  int region_index = 0;
  while (next < n) {
    bool placed = false;
    for (std::size_t k = 0; k < regions.size() && !placed; ++k) {
      const Region& region = regions[(static_cast<std::size_t>(region_index) + k) % regions.size()];
      if (auto idx = b.drop(region, b.randomShape(), itemName(next), b.distractorColor())) {
        b.maybeTagDistractor(*idx);
        placed = true;
      }
    }
    if (!placed) return std::nullopt;
    ++next;
    region_index = (region_index + 1) % static_cast<int>(regions.size());
  }
  // Unoccludable: a lone object on an open table.
  if (!(m == 0 && n == 1) && !b.occlusionHolds(*target, opt.occlusion, 0.85, T_W_judge))
    return std::nullopt;
  Scene s = b.scene();
  s.targets = {"target"};
  s.task = TaskKind::kRetrieve;
  return s;
}

// §VII-B scenario 1: the target and 20+ distractors in one pile under a soft cover.
std::optional<Scene> attemptCover(Builder& b, const Vec2& focus, int n) {
  if (!b.placeBin(false)) return std::nullopt;
  auto pile = b.openRegion(focus + Vec2(b.uniform(-0.04, 0.04), b.uniform(-0.04, 0.04)), 0.16,
                           b.uniform(-0.5, 0.5));
  if (!pile) return std::nullopt;
  auto target = b.drop(*pile, b.targetShape(), "target", kTargetGreen, Vec2::Zero(), 0.05, 30);
  if (!target) return std::nullopt;
  b.tagTarget(*target);
  std::vector<std::size_t> pile_items = {*target};
  for (int i = 1; i < n; ++i) {
    auto idx = b.drop(*pile, b.randomShape(0.065), itemName(i), b.distractorColor(), std::nullopt,
                      0.0, 80);
    if (!idx) return std::nullopt;
    b.maybeTagDistractor(*idx);
    pile_items.push_back(*idx);
  }
  b.coverObjects(pile_items, pile->T_W_R, 0.06, "cover_0");
  if (!b.occlusionHolds(*target, TargetOcclusion::kFull, 0.0)) return std::nullopt;
  Scene s = b.scene();
  s.targets = {"target"};
  return s;
}

// §VII-B scenario 2: two open boxes with half the items each, the target in one under a cover.
std::optional<Scene> attemptTwoBoxes(Builder& b, const Vec2& focus, int n) {
  if (!b.placeBin(false)) return std::nullopt;
  auto box_a = b.focusOccluder(OccluderKind::kOpenBox, focus);
  if (!box_a) return std::nullopt;
  auto box_b = b.otherOccluder(1, 1.0);
  if (!box_b || b.scene().occluders.back().kind != OccluderKind::kOpenBox) return std::nullopt;
  auto target = b.drop(*box_a, b.targetShape(), "target", kTargetGreen);
  if (!target) return std::nullopt;
  b.tagTarget(*target);
  std::vector<std::size_t> in_a = {*target};
  const int n_a = (n + 1) / 2;
  for (int i = 1; i < n; ++i) {
    const Region& region = i < n_a ? *box_a : *box_b;
    auto idx =
        b.drop(region, b.randomShape(), itemName(i), b.distractorColor(), std::nullopt, 0.0, 60);
    if (!idx) return std::nullopt;
    b.maybeTagDistractor(*idx);
    if (i < n_a) in_a.push_back(*idx);
  }
  // The sheet spans the whole box, so it rests on the rim and sags onto the contents.
  const Occluder& occ = b.scene().occluders[static_cast<std::size_t>(box_a->occluder)];
  Cover c;
  c.name = "cover_0";
  c.center_x_m = occ.T_W_O.translation().x();
  c.center_y_m = occ.T_W_O.translation().y();
  c.yaw_rad = yawOf(occ.T_W_O);
  c.size_x_m = occ.size_m.x() + 0.04;
  c.size_y_m = occ.size_m.y() + 0.04;
  c.mass_kg = 0.06;
  c.material = Material::kPaper;
  c.color = {0.92, 0.91, 0.88};
  c.cells_x = std::clamp(static_cast<int>(std::ceil(c.size_x_m / 0.02)), 4, 32);
  c.cells_y = std::clamp(static_cast<int>(std::ceil(c.size_y_m / 0.02)), 4, 32);
  b.scene().covers.push_back(c);
  drapeCovers(b.scene());
  if (!b.occlusionHolds(*target, TargetOcclusion::kFull, 0.0)) return std::nullopt;
  Scene s = b.scene();
  s.targets = {"target"};
  return s;
}

// §VII-B scenario 3: three targets of one class (same GTIN, different serials) across three
// piles, some behind occluders, to be sorted into a white bin.
std::optional<Scene> attemptSort(Builder& b, const GeneratorOptions& opt, const Vec2& focus,
                                 int n) {
  if (!b.placeBin(true)) return std::nullopt;
  const int m = std::clamp(opt.num_occluders, 0, 2);
  std::vector<Region> regions;
  if (m > 0) {
    auto r0 = b.focusOccluder(b.randomOccluderKind(), focus);
    if (!r0) return std::nullopt;
    regions.push_back(*r0);
    for (int i = 1; i < m; ++i) {
      auto r = b.otherOccluder(i, 1.0);
      if (!r) return std::nullopt;
      regions.push_back(*r);
    }
  }
  while (regions.size() < 3) {
    std::optional<Region> r;
    for (int tries = 0; tries < 60 && !r; ++tries) {
      const Table& tb = b.scene().table;
      r = b.openRegion(Vec2(b.uniform(tb.x_min_m + 0.1, tb.x_max_m - 0.15),
                            b.uniform(tb.y_min_m + 0.1, tb.y_max_m - 0.1)),
                       0.09, b.uniform(-1.0, 1.0));
    }
    if (!r) return std::nullopt;
    regions.push_back(*r);
  }
  // One class: the same product in the same size and colour.
  const Shape product =
      Box{Vec3(b.uniform(0.05, 0.07), b.uniform(0.04, 0.05), b.uniform(0.06, 0.09))};
  const Rgb product_color{0.85, 0.75, 0.10};
  std::vector<std::string> targets;
  for (int k = 0; k < 3; ++k) {
    const std::string name = fmt::format("target_{}", k);
    auto idx = b.drop(regions[static_cast<std::size_t>(k)], product, name, product_color);
    if (!idx) return std::nullopt;
    b.tagTarget(*idx);
    targets.push_back(name);
  }
  for (int i = 3; i < n; ++i) {
    bool placed = false;
    for (std::size_t k = 0; k < regions.size() && !placed; ++k) {
      const Region& region = regions[(static_cast<std::size_t>(i) + k) % regions.size()];
      Rgb color = b.distractorColor();
      if (color == product_color) color = kDistractorPalette[0];
      if (auto idx = b.drop(region, b.randomShape(), itemName(i - 2), color)) {
        b.maybeTagDistractor(*idx);
        placed = true;
      }
    }
    if (!placed) return std::nullopt;
  }
  Scene s = b.scene();
  s.task = TaskKind::kSort;
  s.targets = targets;
  return s;
}

}  // namespace

Expected<Scene> generateScenario(const GeneratorOptions& opt) {
  int n = opt.num_objects;
  switch (opt.kind) {
    case ScenarioKind::kOcclusion:
      if (opt.num_occluders < 0 || opt.num_occluders > 5) {
        return fail(
            ErrorCode::kInvalidArgument,
            fmt::format("the number of occluders M must lie in 0..5, got {}", opt.num_occluders));
      }
      if (n == 0) n = paperObjectCount(opt.num_occluders);
      if (n < 1 || n > 30)
        return fail(ErrorCode::kInvalidArgument, fmt::format("N must lie in 1..30, got {}", n));
      break;
    case ScenarioKind::kCover:
      if (n == 0) n = 23;
      if (n < 2 || n > 40)
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("a cover pile needs 2..40 objects, got {}", n));
      break;
    case ScenarioKind::kTwoBoxes:
      if (n == 0) n = 10;
      if (n < 2 || n > 20)
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("two boxes need 2..20 objects, got {}", n));
      break;
    case ScenarioKind::kSort:
      if (n == 0) n = 12;
      if (n < 3 || n > 30)
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("sorting needs 3..30 objects (3 targets), got {}", n));
      if (opt.num_occluders < 0 || opt.num_occluders > 2) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("a sort scene has 0..2 occluders, got {}", opt.num_occluders));
      }
      break;
  }

  std::mt19937_64 rng(opt.seed);
  JointVector q = opt.initial_q;
  q[0] += std::uniform_real_distribution<double>(-opt.initial_q_jitter_rad,
                                                 opt.initial_q_jitter_rad)(rng);
  const Pose T_W_C = opt.camera_pose ? opt.camera_pose(q) : nominalCameraPose(q);

  for (int attempt = 0; attempt < opt.max_attempts; ++attempt) {
    Builder b(opt, rng, T_W_C);
    const auto focus = b.lookAt();
    if (!focus) {
      return fail(ErrorCode::kInvalidArgument,
                  "the initial camera does not look at the table (check initial_q)");
    }
    std::optional<Scene> s;
    switch (opt.kind) {
      case ScenarioKind::kOcclusion:
        s = attemptOcclusion(b, opt, *focus, n);
        break;
      case ScenarioKind::kCover:
        s = attemptCover(b, *focus, n);
        break;
      case ScenarioKind::kTwoBoxes:
        s = attemptTwoBoxes(b, *focus, n);
        break;
      case ScenarioKind::kSort:
        s = attemptSort(b, opt, *focus, n);
        break;
    }
    if (!s) continue;
    s->seed = opt.seed;
    s->initial_q = q;
    s->name = opt.kind == ScenarioKind::kOcclusion
                  ? fmt::format("occlusion-m{}-n{}-seed{}", opt.num_occluders, n, opt.seed)
                  : fmt::format("{}-n{}-seed{}", toString(opt.kind), n, opt.seed);
    const char* hidden =
        opt.kind == ScenarioKind::kSort ? "targets across piles"
        : (opt.kind != ScenarioKind::kOcclusion || opt.occlusion == TargetOcclusion::kFull)
            ? "target fully hidden"
            : "target partly hidden";
    s->description =
        fmt::format("generated: kind {}, M {}, N {}, {}, layout attempt {}", toString(opt.kind),
                    s->occluders.size(), s->objects.size(), hidden, attempt + 1);
    if (auto valid = validateScene(*s); !valid) {
      return fail(ErrorCode::kInternal, "generated scene is invalid: " + valid.error().message);
    }
    return *s;
  }
  return fail(ErrorCode::kInternal,
              fmt::format("no layout satisfied the occlusion requirement in {} attempts (seed {})",
                          opt.max_attempts, opt.seed));
}

}  // namespace rfgrasp::sim
