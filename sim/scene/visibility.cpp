#include "sim/scene/visibility.hpp"

#include <cmath>
#include <vector>

namespace rfgrasp::sim {
namespace {

struct Sample {
  Vec3 p_O;
  Vec3 n_O;
};

// Roughly uniform samples over the shape's surface, in its frame.
std::vector<Sample> surfaceSamples(const Shape& shape) {
  std::vector<Sample> out;
  constexpr int kGrid = 5;
  if (const auto* b = std::get_if<Box>(&shape)) {
    const Vec3 h = 0.5 * b->size_m;
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (double sign : {-1.0, 1.0}) {
        for (int i = 0; i < kGrid; ++i) {
          for (int j = 0; j < kGrid; ++j) {
            Vec3 p = Vec3::Zero();
            p[axis] = sign * h[axis];
            p[u] = h[u] * (2.0 * (i + 0.5) / kGrid - 1.0);
            p[v] = h[v] * (2.0 * (j + 0.5) / kGrid - 1.0);
            Vec3 n = Vec3::Zero();
            n[axis] = sign;
            out.push_back({p, n});
          }
        }
      }
    }
  } else if (const auto* c = std::get_if<Cylinder>(&shape)) {
    const double h = 0.5 * c->height_m;
    constexpr int kAround = 16;
    for (int k = 0; k < kAround; ++k) {
      const double a = 2.0 * geometry::kPi * (k + 0.5) / kAround;
      const Vec3 n(std::cos(a), std::sin(a), 0.0);
      for (int i = 0; i < kGrid; ++i) {
        out.push_back({c->radius_m * n + Vec3(0, 0, h * (2.0 * (i + 0.5) / kGrid - 1.0)), n});
      }
    }
    for (double sign : {-1.0, 1.0}) {
      for (int ring = 0; ring < 3; ++ring) {
        const double rr = c->radius_m * (ring + 0.5) / 3.0;
        const int count = 4 + 6 * ring;
        for (int k = 0; k < count; ++k) {
          const double a = 2.0 * geometry::kPi * (k + 0.5) / count;
          out.push_back({Vec3(rr * std::cos(a), rr * std::sin(a), sign * h), Vec3(0, 0, sign)});
        }
      }
    }
  } else {
    // Sphere (and capsule, approximated by its radius): a Fibonacci sphere.
    const double r = std::holds_alternative<Sphere>(shape) ? std::get<Sphere>(shape).radius_m
                                                           : std::get<Capsule>(shape).radius_m;
    constexpr int kCount = 150;
    const double golden = geometry::kPi * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < kCount; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / kCount;
      const double rho = std::sqrt(1.0 - z * z);
      const Vec3 n(rho * std::cos(golden * k), rho * std::sin(golden * k), z);
      out.push_back({r * n, n});
    }
  }
  return out;
}

struct Blocker {
  Shape shape;
  Pose T_W_S;
  Pose T_S_W;
  geometry::Aabb bounds;
};

}  // namespace

VisibilityEstimate estimateVisibility(const Scene& scene, std::size_t object_index,
                                      const Pose& T_W_C, const hw::CameraIntrinsics& K) {
  RFGRASP_CHECK(object_index < scene.objects.size(), "object index out of range");
  std::vector<Blocker> blockers;
  auto add = [&](const Shape& shape, const Pose& T) {
    blockers.push_back({shape, T, T.inverse(), worldBounds(shape, T)});
  };
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (i != object_index) add(scene.objects[i].shape, scene.objects[i].T_W_O);
  }
  for (const auto* list : {&scene.occluders, &scene.place_bins}) {
    for (const Occluder& occ : *list) {
      for (const BoxPart& part : occluderParts(occ)) add(Box{part.size_m}, occ.T_W_O * part.T_O_P);
    }
  }
  for (const Cover& c : scene.covers) {
    if (c.cell_bottom_z_m.size() != static_cast<std::size_t>(c.cells_x * c.cells_y)) continue;
    for (const CoverCell& cell : coverCells(c)) add(Box{cell.size_m}, cell.T_W_P);
  }

  const Object& target = scene.objects[object_index];
  const Pose T_C_W = T_W_C.inverse();
  const Vec3 c_W = T_W_C.translation();
  VisibilityEstimate est;
  for (const Sample& s : surfaceSamples(target.shape)) {
    const Vec3 n_W = target.T_W_O.linear() * s.n_O;
    const Vec3 p_W = target.T_W_O * s.p_O + 1e-4 * n_W;
    if (n_W.dot(c_W - p_W) <= 0.0) continue;        // faces away
    if (p_W.z() < 1e-4 && n_W.z() < 0.5) continue;  // against the table top
    const Vec3 p_C = T_C_W * p_W;
    if (p_C.z() < K.depth_min_m || p_C.z() > K.depth_max_m) continue;
    const double u = K.fx_px * p_C.x() / p_C.z() + K.cx_px;
    const double v = K.fy_px * p_C.y() / p_C.z() + K.cy_px;
    if (u < 0 || v < 0 || u >= K.width_px || v >= K.height_px) continue;
    ++est.candidates;
    const Vec3 d_W = p_W - c_W;  // t in (0, 1) spans the segment
    bool blocked = false;
    for (const Blocker& b : blockers) {
      // Quick reject with the slab test on the world bounds.
      double t0 = 0.0, t1 = 1.0;
      bool miss = false;
      for (int k = 0; k < 3 && !miss; ++k) {
        if (std::abs(d_W[k]) < 1e-15) {
          miss = c_W[k] < b.bounds.min[k] || c_W[k] > b.bounds.max[k];
          continue;
        }
        double ta = (b.bounds.min[k] - c_W[k]) / d_W[k];
        double tb = (b.bounds.max[k] - c_W[k]) / d_W[k];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        miss = t0 > t1;
      }
      if (miss) continue;
      if (intersectLocal(b.shape, b.T_S_W * c_W, b.T_S_W.linear() * d_W, 0.0, 1.0 - 1e-6)) {
        blocked = true;
        break;
      }
    }
    if (!blocked) ++est.visible;
  }
  return est;
}

}  // namespace rfgrasp::sim
