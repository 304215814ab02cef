#include "sim/render/renderer.hpp"

#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>
#include <type_traits>

#include "sim/render/pixel_random.hpp"

namespace rfgrasp::sim {

namespace {

// --- analytic shapes as Embree user geometry ------------------------------------------------

struct UserShape {
  Shape shape;
};

void userBounds(const RTCBoundsFunctionArguments* args) {
  const auto* user = static_cast<const UserShape*>(args->geometryUserPtr);
  const Vec3 h = localHalfExtents(user->shape);
  RTCBounds* b = args->bounds_o;
  b->lower_x = static_cast<float>(-h.x());
  b->lower_y = static_cast<float>(-h.y());
  b->lower_z = static_cast<float>(-h.z());
  b->upper_x = static_cast<float>(h.x());
  b->upper_y = static_cast<float>(h.y());
  b->upper_z = static_cast<float>(h.z());
}

void userIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* user = static_cast<const UserShape*>(args->geometryUserPtr);
  const unsigned n = args->N;
  RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, n);
  RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, n);
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3 o(RTCRayN_org_x(rays, n, i), RTCRayN_org_y(rays, n, i), RTCRayN_org_z(rays, n, i));
    const Vec3 d(RTCRayN_dir_x(rays, n, i), RTCRayN_dir_y(rays, n, i), RTCRayN_dir_z(rays, n, i));
    const auto hit =
        intersectLocal(user->shape, o, d, RTCRayN_tnear(rays, n, i), RTCRayN_tfar(rays, n, i));
    if (!hit) continue;
    RTCRayN_tfar(rays, n, i) = static_cast<float>(hit->t);
    RTCHitN_Ng_x(hits, n, i) = static_cast<float>(hit->n_S.x());
    RTCHitN_Ng_y(hits, n, i) = static_cast<float>(hit->n_S.y());
    RTCHitN_Ng_z(hits, n, i) = static_cast<float>(hit->n_S.z());
    RTCHitN_u(hits, n, i) = 0.0f;
    RTCHitN_v(hits, n, i) = 0.0f;
    RTCHitN_primID(hits, n, i) = args->primID;
    RTCHitN_geomID(hits, n, i) = args->geomID;
    RTCHitN_instID(hits, n, i, 0) = args->context->instID[0];
  }
}

void userOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* user = static_cast<const UserShape*>(args->geometryUserPtr);
  const unsigned n = args->N;
  RTCRayN* rays = args->ray;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3 o(RTCRayN_org_x(rays, n, i), RTCRayN_org_y(rays, n, i), RTCRayN_org_z(rays, n, i));
    const Vec3 d(RTCRayN_dir_x(rays, n, i), RTCRayN_dir_y(rays, n, i), RTCRayN_dir_z(rays, n, i));
    if (intersectLocal(user->shape, o, d, RTCRayN_tnear(rays, n, i), RTCRayN_tfar(rays, n, i))) {
      RTCRayN_tfar(rays, n, i) = -std::numeric_limits<float>::infinity();
    }
  }
}

// --- per-pixel random numbers, independent of the thread schedule ---------------------------

using detail::normalTable;
using detail::NormalTable;
using detail::splitmix64;

// Unit-variance triangular noise for channel k (0..2) from one hash (two 10-bit uniforms each).
float triangular(std::uint64_t h, int k) {
  const auto a = static_cast<float>((h >> (20 * k)) & 0x3FF) / 1023.0f;
  const auto b = static_cast<float>((h >> (20 * k + 10)) & 0x3FF) / 1023.0f;
  return (a + b - 1.0f) * 2.4494897f;  // sqrt(6)
}

// Ray packets of 8 or 16 rays (Embree picks AVX2 / AVX-512 code as the CPU allows).
template <int P>
struct Packet;
template <>
struct Packet<8> {
  using RayHit = RTCRayHit8;
  using Ray = RTCRay8;
  static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RayHit* rh) {
    rtcIntersect8(valid, scene, ctx, rh);
  }
  static void occluded(const int* valid, RTCScene scene, RTCIntersectContext* ctx, Ray* ray) {
    rtcOccluded8(valid, scene, ctx, ray);
  }
};
template <>
struct Packet<16> {
  using RayHit = RTCRayHit16;
  using Ray = RTCRay16;
  static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RayHit* rh) {
    rtcIntersect16(valid, scene, ctx, rh);
  }
  static void occluded(const int* valid, RTCScene scene, RTCIntersectContext* ctx, Ray* ray) {
    rtcOccluded16(valid, scene, ctx, ray);
  }
};

struct InstInfo {
  std::array<float, 3> albedo{};
  std::int32_t label = labels::kNothing;
  std::array<float, 9> R{};  // R_W_P, row-major
  bool specular = false;     // metal, for the depth holes
};

}  // namespace

// --- the renderer -------------------------------------------------------------------------------

struct Renderer::Impl {
  struct SharedGeometry {
    Shape shape;
    RTCScene scene = nullptr;
    std::unique_ptr<UserShape> user;
    int refs = 0;
  };
  struct Slot {
    SharedGeometry* geom = nullptr;
    RTCGeometry inst = nullptr;
    unsigned id = 0;
    Pose T_W_P = Pose::Identity();
  };

  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  bool dirty = true;
  std::vector<std::unique_ptr<SharedGeometry>> cache;
  std::array<std::vector<Slot>, 2> layers;
  std::vector<InstInfo> info;  // by instance id
  std::unique_ptr<tbb::task_arena> arena;
  int packet = 16;
  std::array<std::uint8_t, 4096> gamma_lut{};
  // Scratch buffers reused across frames.
  std::vector<float> z_true;
  std::vector<std::int32_t> label_buf;
  std::vector<SurfaceSample> surface;  // only while depth holes are on

  ~Impl() {
    for (auto& layer : layers) {
      for (Slot& s : layer) rtcReleaseGeometry(s.inst);
    }
    for (auto& g : cache) rtcReleaseScene(g->scene);
    if (top != nullptr) rtcReleaseScene(top);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  SharedGeometry* acquire(const Shape& shape, UpdateStats& stats) {
    for (auto& g : cache) {
      if (g->shape == shape) {
        ++g->refs;
        return g.get();
      }
    }
    auto g = std::make_unique<SharedGeometry>();
    g->shape = shape;
    g->scene = rtcNewScene(device);
    // Watertight triangle tests: without it, rays through a box face's diagonal can slip
    // between its two triangles and report the far side.
    rtcSetSceneFlags(g->scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry geom = nullptr;
    if (const auto* box = std::get_if<Box>(&shape)) {
      geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 8));
      const Vec3 h = 0.5 * box->size_m;
      for (int i = 0; i < 8; ++i) {
        v[3 * i + 0] = static_cast<float>((i & 1) ? h.x() : -h.x());
        v[3 * i + 1] = static_cast<float>((i & 2) ? h.y() : -h.y());
        v[3 * i + 2] = static_cast<float>((i & 4) ? h.z() : -h.z());
      }
      constexpr std::array<unsigned, 36> kTris = {
          0, 2, 1, 1, 2, 3,  // -z
          4, 5, 6, 5, 7, 6,  // +z
          0, 1, 4, 1, 5, 4,  // -y
          2, 6, 3, 3, 6, 7,  // +y
          0, 4, 2, 2, 4, 6,  // -x
          1, 3, 5, 3, 7, 5,  // +x
      };
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 12));
      std::copy(kTris.begin(), kTris.end(), idx);
    } else {
      g->user = std::make_unique<UserShape>(UserShape{shape});
      geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(geom, 1);
      rtcSetGeometryUserData(geom, g->user.get());
      rtcSetGeometryBoundsFunction(geom, userBounds, nullptr);
      rtcSetGeometryIntersectFunction(geom, userIntersect);
      rtcSetGeometryOccludedFunction(geom, userOccluded);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(g->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(g->scene);
    g->refs = 1;
    ++stats.geometries_built;
    cache.push_back(std::move(g));
    return cache.back().get();
  }

  void release(SharedGeometry* g) {
    if (--g->refs > 0) return;
    for (auto it = cache.begin(); it != cache.end(); ++it) {
      if (it->get() == g) {
        rtcReleaseScene(g->scene);
        cache.erase(it);
        return;
      }
    }
  }

  static void setTransform(RTCGeometry inst, const Pose& T) {
    std::array<float, 12> m{};  // column-major 3x4
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 3; ++r)
        m[static_cast<std::size_t>(3 * c + r)] = static_cast<float>(T.matrix()(r, c));
    }
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m.data());
  }

  void setInfo(unsigned id, const RenderPrimitive& p) {
    if (info.size() <= id) info.resize(id + 1);
    InstInfo& in = info[id];
    in.albedo = {static_cast<float>(p.color.r), static_cast<float>(p.color.g),
                 static_cast<float>(p.color.b)};
    in.label = p.label;
    in.specular = p.material == Material::kMetal;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        in.R[static_cast<std::size_t>(3 * r + c)] = static_cast<float>(p.T_W_P.linear()(r, c));
    }
  }

  UpdateStats setLayer(int layer_index, std::span<const RenderPrimitive> prims) {
    UpdateStats stats;
    auto& slots = layers[static_cast<std::size_t>(layer_index)];
    for (std::size_t i = 0; i < prims.size(); ++i) {
      const RenderPrimitive& p = prims[i];
      RFGRASP_CHECK(p.T_W_P.matrix().allFinite(), "render primitive pose must be finite");
      if (i >= slots.size()) {
        Slot s;
        s.geom = acquire(p.shape, stats);
        s.inst = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(s.inst, s.geom->scene);
        setTransform(s.inst, p.T_W_P);
        rtcCommitGeometry(s.inst);
        s.id = rtcAttachGeometry(top, s.inst);
        s.T_W_P = p.T_W_P;
        slots.push_back(s);
        ++stats.added;
      } else {
        Slot& s = slots[i];
        bool changed = false;
        if (!(s.geom->shape == p.shape)) {
          SharedGeometry* g = acquire(p.shape, stats);
          rtcSetGeometryInstancedScene(s.inst, g->scene);
          release(s.geom);
          s.geom = g;
          changed = true;
          ++stats.reshaped;
        }
        if (s.T_W_P.matrix() != p.T_W_P.matrix()) {
          setTransform(s.inst, p.T_W_P);
          s.T_W_P = p.T_W_P;
          changed = true;
          ++stats.moved;
        }
        if (changed) rtcCommitGeometry(s.inst);
      }
      setInfo(slots[i].id, p);
    }
    while (slots.size() > prims.size()) {
      Slot& s = slots.back();
      rtcDetachGeometry(top, s.id);
      rtcReleaseGeometry(s.inst);
      release(s.geom);
      info[s.id].label = labels::kNothing;
      slots.pop_back();
      ++stats.removed;
    }
    if (stats.added + stats.reshaped + stats.moved + stats.removed > 0) dirty = true;
    return stats;
  }
};

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

Expected<Renderer> Renderer::create(const RendererConfig& config) {
  if (config.num_threads < 0) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("num_threads must be >= 0, got {}", config.num_threads));
  }
  if (config.packet_size != 8 && config.packet_size != 16) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("packet_size must be 8 or 16, got {}", config.packet_size));
  }
  auto impl = std::make_unique<Impl>();
  impl->packet = config.packet_size;
  impl->device = rtcNewDevice(nullptr);
  if (impl->device == nullptr) {
    return fail(ErrorCode::kInternal, fmt::format("Embree device creation failed (error {})",
                                                  static_cast<int>(rtcGetDeviceError(nullptr))));
  }
  impl->top = rtcNewScene(impl->device);
  rtcSetSceneFlags(impl->top, RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl->top, RTC_BUILD_QUALITY_LOW);
  const int threads = config.num_threads > 0
                          ? config.num_threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  impl->arena = std::make_unique<tbb::task_arena>(threads);
  for (std::size_t i = 0; i < impl->gamma_lut.size(); ++i) {
    const double linear = static_cast<double>(i) / (impl->gamma_lut.size() - 1);
    impl->gamma_lut[i] =
        static_cast<std::uint8_t>(std::lround(255.0 * std::pow(linear, 1.0 / 2.2)));
  }
  return Renderer(std::move(impl));
}

UpdateStats Renderer::setScene(std::span<const RenderPrimitive> primitives) {
  return impl_->setLayer(0, primitives);
}
UpdateStats Renderer::setExtras(std::span<const RenderPrimitive> primitives) {
  return impl_->setLayer(1, primitives);
}

int Renderer::instanceCount() const {
  return static_cast<int>(impl_->layers[0].size() + impl_->layers[1].size());
}

hw::RgbdFrame Renderer::render(const Pose& T_W_C, const hw::CameraIntrinsics& K,
                               const RenderOptions& options, std::mt19937_64& rng,
                               std::vector<std::int32_t>* labels_out, Lighting* lighting_used) {
  RFGRASP_CHECK(K.width_px > 0 && K.height_px > 0 && K.fx_px > 0 && K.fy_px > 0,
                "intrinsics must be positive");
  Impl& im = *impl_;
  if (im.dirty) {
    rtcCommitScene(im.top);
    im.dirty = false;
  }
  // Everything random in this frame derives from two draws, so the result does not depend on
  // how rows are split between threads.
  const std::uint64_t frame_seed = rng();
  Lighting light;
  if (options.lighting_variation) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double elevation = geometry::degToRad(35.0 + 50.0 * u(rng));
    const double azimuth = 2.0 * geometry::kPi * u(rng);
    light.to_light_W = Vec3(std::cos(elevation) * std::cos(azimuth),
                            std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    light.intensity = 0.55 + 0.65 * u(rng);
    light.ambient = 0.15 + 0.25 * u(rng);
    const double warm = 0.3 * (u(rng) - 0.5);  // white-balance error
    light.tint = {1.0 + warm, 1.0 + 0.1 * (u(rng) - 0.5), 1.0 - warm};
  }
  if (lighting_used != nullptr) *lighting_used = light;

  const int W = K.width_px, H = K.height_px;
  const std::size_t N = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  // Every pixel is written by the trace pass.
  im.z_true.resize(N);
  im.label_buf.resize(N);
  // The independent world's stereo artefacts, from the frame's seed alone.
  std::optional<DepthArtifacts> artifacts;
  if (options.stereo_noise.enabled || options.depth_holes.enabled) {
    artifacts.emplace(options.stereo_noise, options.depth_holes, K, frame_seed);
  }
  const bool want_surface = artifacts && artifacts->holesOn();
  if (want_surface) im.surface.resize(N);

  const Eigen::Matrix3f R_WC = T_W_C.linear().cast<float>();
  const Eigen::Vector3f o_W = T_W_C.translation().cast<float>();
  const Eigen::Vector3f L = light.to_light_W.cast<float>();
  const std::array<float, 3> tint = {static_cast<float>(light.tint.r),
                                     static_cast<float>(light.tint.g),
                                     static_cast<float>(light.tint.b)};
  const auto ambient = static_cast<float>(light.ambient);
  const auto intensity = static_cast<float>(light.intensity);
  hw::RgbdFrame frame;
  frame.intrinsics = K;
  frame.T_W_C = T_W_C;
  frame.rgb.resize(N * 3);
  frame.depth_m.assign(N, 0.0f);
  const std::array<float, 3> background = {0.05f, 0.05f, 0.06f};
  const auto color_sigma = static_cast<float>(options.color_noise_levels);
  const float lut_scale = static_cast<float>(im.gamma_lut.size() - 1);
  // Gamma-encodes a linear colour into pixel px, with sensor noise.
  auto writeColor = [&](std::size_t px, const std::array<float, 3>& lin) {
    std::uint8_t* out = &frame.rgb[3 * px];
    const std::uint64_t h =
        color_sigma > 0.0f ? splitmix64(frame_seed ^ (px * 0xD1B54A32D192ED03ull)) : 0;
    for (int c = 0; c < 3; ++c) {
      const float x = std::clamp(lin[static_cast<std::size_t>(c)], 0.0f, 1.0f);
      const std::uint8_t level = im.gamma_lut[static_cast<std::size_t>(x * lut_scale + 0.5f)];
      if (color_sigma > 0.0f) {
        const float noisy =
            std::clamp(static_cast<float>(level) + color_sigma * triangular(h, c), 0.0f, 255.0f);
        out[c] = static_cast<std::uint8_t>(noisy + 0.5f);
      } else {
        out[c] = level;
      }
    }
  };
  const InstInfo* info = im.info.data();
  RTCScene scene = im.top;

  auto traceRows = [&]<int kPacket>(const tbb::blocked_range<int>& rows,
                                    std::integral_constant<int, kPacket>) {
    using P = Packet<kPacket>;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) int valid[kPacket];
    alignas(64) typename P::RayHit rh;
    alignas(64) typename P::Ray shadow;
    alignas(64) int shadow_valid[kPacket];
    std::array<std::array<float, 3>, kPacket> lin{};
    // d_C = ((u - cx) / fx, (v - cy) / fy, 1): with d_C.z = 1 the hit distance t is z-depth.
    const Eigen::Vector3f du = R_WC.col(0) / static_cast<float>(K.fx_px);
    for (int v = rows.begin(); v != rows.end(); ++v) {
      const float yc =
          (static_cast<float>(v) - static_cast<float>(K.cy_px)) / static_cast<float>(K.fy_px);
      const Eigen::Vector3f d_row =
          R_WC * Eigen::Vector3f(-static_cast<float>(K.cx_px / K.fx_px), yc, 1.0f);
      for (int u0 = 0; u0 < W; u0 += kPacket) {
        const int lanes = std::min(kPacket, W - u0);
        for (int k = 0; k < kPacket; ++k) {
          const Eigen::Vector3f d = d_row + static_cast<float>(u0 + k) * du;
          valid[k] = k < lanes ? -1 : 0;
          rh.ray.org_x[k] = o_W.x();
          rh.ray.org_y[k] = o_W.y();
          rh.ray.org_z[k] = o_W.z();
          rh.ray.dir_x[k] = d.x();
          rh.ray.dir_y[k] = d.y();
          rh.ray.dir_z[k] = d.z();
          rh.ray.tnear[k] = 0.0f;
          rh.ray.tfar[k] = std::numeric_limits<float>::infinity();
          rh.ray.time[k] = 0.0f;
          rh.ray.mask[k] = 0xFFFFFFFFu;
          rh.ray.id[k] = 0;
          rh.ray.flags[k] = 0;
          rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        P::intersect(valid, scene, &ctx, &rh);
        bool any_shadow = false;
        for (int k = 0; k < kPacket; ++k) {
          // Inactive lanes still hold finite values: Embree's packet code may read them.
          shadow_valid[k] = 0;
          shadow.org_x[k] = o_W.x();
          shadow.org_y[k] = o_W.y();
          shadow.org_z[k] = o_W.z();
          shadow.dir_x[k] = L.x();
          shadow.dir_y[k] = L.y();
          shadow.dir_z[k] = L.z();
          shadow.tnear[k] = 0.0f;
          shadow.tfar[k] = 0.0f;
          shadow.time[k] = 0.0f;
          shadow.mask[k] = 0xFFFFFFFFu;
          shadow.id[k] = 0;
          shadow.flags[k] = 0;
          if (k >= lanes) continue;
          const std::size_t px = static_cast<std::size_t>(v) * W + static_cast<std::size_t>(u0 + k);
          const unsigned inst = rh.hit.instID[0][k];
          if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID || inst == RTC_INVALID_GEOMETRY_ID) {
            lin[static_cast<std::size_t>(k)] = background;
            im.z_true[px] = 0.0f;
            im.label_buf[px] = labels::kNothing;
            continue;
          }
          const InstInfo& in = info[inst];
          const float t = rh.ray.tfar[k];
          im.z_true[px] = t;
          im.label_buf[px] = in.label;
          const Eigen::Vector3f ng(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]);
          Eigen::Vector3f n(in.R[0] * ng.x() + in.R[1] * ng.y() + in.R[2] * ng.z(),
                            in.R[3] * ng.x() + in.R[4] * ng.y() + in.R[5] * ng.z(),
                            in.R[6] * ng.x() + in.R[7] * ng.y() + in.R[8] * ng.z());
          n.normalize();
          const Eigen::Vector3f d(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
          if (n.dot(d) > 0.0f) n = -n;  // thin walls are seen from both sides
          if (want_surface) {
            im.surface[px] = {(in.albedo[0] + in.albedo[1] + in.albedo[2]) / 3.0f,
                              -n.dot(d) / d.norm(), in.specular};
          }
          const float lambert = std::max(0.0f, n.dot(L));
          for (int c = 0; c < 3; ++c) {
            lin[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)] =
                in.albedo[static_cast<std::size_t>(c)] * tint[static_cast<std::size_t>(c)] *
                (ambient + intensity * lambert);
          }
          if (options.shadows && lambert > 0.0f) {
            const Eigen::Vector3f p = o_W + t * d + 2e-4f * n;
            shadow.org_x[k] = p.x();
            shadow.org_y[k] = p.y();
            shadow.org_z[k] = p.z();
            shadow.dir_x[k] = L.x();
            shadow.dir_y[k] = L.y();
            shadow.dir_z[k] = L.z();
            shadow.tnear[k] = 0.0f;
            shadow.tfar[k] = std::numeric_limits<float>::infinity();
            shadow.time[k] = 0.0f;
            shadow.mask[k] = 0xFFFFFFFFu;
            shadow.id[k] = 0;
            shadow.flags[k] = 0;
            shadow_valid[k] = -1;
            any_shadow = true;
          }
        }
        if (any_shadow) {
          RTCIntersectContext sctx;
          rtcInitIntersectContext(&sctx);
          // (No coherent flag here: Embree 3.13's coherent occlusion path hung on these packets.)
          P::occluded(shadow_valid, scene, &sctx, &shadow);
          for (int k = 0; k < kPacket; ++k) {
            if (shadow_valid[k] != -1 || shadow.tfar[k] >= 0.0f) continue;
            const InstInfo& in = info[rh.hit.instID[0][k]];
            for (int c = 0; c < 3; ++c) {
              lin[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)] =
                  in.albedo[static_cast<std::size_t>(c)] * tint[static_cast<std::size_t>(c)] *
                  ambient;
            }
          }
        }
        const std::size_t px0 = static_cast<std::size_t>(v) * W + static_cast<std::size_t>(u0);
        for (int k = 0; k < lanes; ++k)
          writeColor(px0 + static_cast<std::size_t>(k), lin[static_cast<std::size_t>(k)]);
      }
    }
  };

  const auto zmin = static_cast<float>(K.depth_min_m);
  const auto zmax = static_cast<float>(K.depth_max_m);
  const auto jump = static_cast<float>(options.edge_jump_m);
  const int band = std::max(1, options.edge_width_px);
  const auto noise_c = static_cast<float>(options.depth_noise_c_per_m);

  const NormalTable& normal = normalTable();
  auto finishRows = [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v != rows.end(); ++v) {
      const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
      for (int u = 0; u < W; ++u) {
        const std::size_t px = row + static_cast<std::size_t>(u);
        // Depth.
        const float z = im.z_true[px];
        if (z <= 0.0f || z < zmin || z > zmax) continue;
        if (options.invalidate_edges) {
          // This pixel lies on the far side of a discontinuity when a neighbour within `band`
          // pixels (left, right, up, down) is nearer by more than `jump`.
          const float limit = z - jump;
          bool edge = false;
          for (int s = 1; s <= band && !edge; ++s) {
            const float left = u - s >= 0 ? im.z_true[px - static_cast<std::size_t>(s)] : 0.0f;
            const float right = u + s < W ? im.z_true[px + static_cast<std::size_t>(s)] : 0.0f;
            const float up = v - s >= 0 ? im.z_true[px - static_cast<std::size_t>(s) * W] : 0.0f;
            const float down = v + s < H ? im.z_true[px + static_cast<std::size_t>(s) * W] : 0.0f;
            edge = (left > 0.0f && left < limit) || (right > 0.0f && right < limit) ||
                   (up > 0.0f && up < limit) || (down > 0.0f && down < limit);
          }
          if (edge) continue;
        }
        if (want_surface && artifacts->hole(u, v, im.surface[px])) continue;
        float zn = z;
        if (artifacts && artifacts->noiseOn()) {
          zn = artifacts->noisy(u, v, z);
        } else if (options.depth_noise && noise_c > 0.0f) {
          zn += noise_c * z * z *
                normal.sample(splitmix64(~frame_seed ^ (px * 0x9E3779B97F4A7C15ull)));
        }
        frame.depth_m[px] = zn > 0.0f ? zn : 0.0f;
      }
    }
  };

  im.arena->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, H, 8), [&](const tbb::blocked_range<int>& rows) {
      if (im.packet == 16) {
        traceRows(rows, std::integral_constant<int, 16>{});
      } else {
        traceRows(rows, std::integral_constant<int, 8>{});
      }
    });
    tbb::parallel_for(tbb::blocked_range<int>(0, H, 8), finishRows);
  });
  if (labels_out != nullptr) *labels_out = im.label_buf;
  return frame;
}

// --- scenes as primitives -------------------------------------------------------------------

namespace {
void addTableAndFloor(const Table& t, std::vector<RenderPrimitive>& out) {
  RenderPrimitive floor;
  floor.shape = Box{Vec3(10.0, 10.0, 0.02)};
  floor.T_W_P.translation() = Vec3(t.centerX(), t.centerY(), t.floor_z_m - 0.01);
  floor.color = t.floor_color;
  floor.label = labels::kFloor;
  out.push_back(floor);
  RenderPrimitive top;
  top.shape = Box{Vec3(t.x_max_m - t.x_min_m, t.y_max_m - t.y_min_m, t.thickness_m)};
  top.T_W_P.translation() = Vec3(t.centerX(), t.centerY(), -0.5 * t.thickness_m);
  top.color = t.color;
  top.label = labels::kTable;
  out.push_back(top);
}
}  // namespace

std::vector<RenderPrimitive> scenePrimitives(const Scene& scene) {
  std::vector<RenderPrimitive> out;
  addTableAndFloor(scene.table, out);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& o = scene.objects[i];
    out.push_back({o.shape, o.T_W_O, o.color, labels::kObjectBase + static_cast<std::int32_t>(i)});
  }
  auto addParts = [&](const Occluder& occ, std::int32_t label) {
    for (const BoxPart& p : occluderParts(occ))
      out.push_back({Box{p.size_m}, occ.T_W_O * p.T_O_P, occ.color, label, occ.material});
  };
  for (std::size_t j = 0; j < scene.occluders.size(); ++j) {
    addParts(scene.occluders[j], labels::kOccluderBase + static_cast<std::int32_t>(j));
  }
  for (std::size_t k = 0; k < scene.place_bins.size(); ++k) {
    addParts(scene.place_bins[k], labels::kPlaceBinBase + static_cast<std::int32_t>(k));
  }
  for (std::size_t c = 0; c < scene.covers.size(); ++c) {
    for (const CoverCell& cell : coverCells(scene.covers[c])) {
      out.push_back({Box{cell.size_m}, cell.T_W_P, scene.covers[c].color,
                     labels::kCoverBase + static_cast<std::int32_t>(c), scene.covers[c].material});
    }
  }
  return out;
}

std::vector<RenderPrimitive> isolatedObjectPrimitives(const Scene& scene,
                                                      std::size_t object_index) {
  RFGRASP_CHECK(object_index < scene.objects.size(), "object index out of range");
  std::vector<RenderPrimitive> out;
  addTableAndFloor(scene.table, out);
  const Object& o = scene.objects[object_index];
  out.push_back(
      {o.shape, o.T_W_O, o.color, labels::kObjectBase + static_cast<std::int32_t>(object_index)});
  return out;
}

View topDownView(const Table& table, int width_px, double margin_m) {
  RFGRASP_CHECK(width_px >= 64 && width_px % 8 == 0,
                "top-down width must be a multiple of 8, >= 64");
  const double span_y = (table.y_max_m - table.y_min_m) + 2 * margin_m;  // image width
  const double span_x = (table.x_max_m - table.x_min_m) + 2 * margin_m;  // image height
  constexpr double kHeight_m = 1.6;
  View view;
  // Optical axes: x = -y_W (right), y = -x_W (down), z = -z_W (looking down).
  geometry::Mat3 R;
  R.col(0) = -Vec3::UnitY();
  R.col(1) = -Vec3::UnitX();
  R.col(2) = -Vec3::UnitZ();
  view.T_W_C.linear() = R;
  view.T_W_C.translation() = Vec3(table.centerX(), table.centerY(), kHeight_m);
  const double f = 0.5 * width_px / (0.5 * span_y / kHeight_m);
  view.K.width_px = width_px;
  view.K.height_px = 2 * static_cast<int>(std::ceil(0.5 * span_x * f / kHeight_m));
  view.K.fx_px = f;
  view.K.fy_px = f;
  view.K.cx_px = 0.5 * (width_px - 1);
  view.K.cy_px = 0.5 * (view.K.height_px - 1);
  view.K.depth_min_m = 0.1;
  view.K.depth_max_m = kHeight_m - table.floor_z_m + 0.5;
  return view;
}

Expected<hw::RgbdFrame> renderScene(const Scene& scene, const Pose& T_W_C,
                                    const hw::CameraIntrinsics& K, const RenderOptions& options,
                                    std::mt19937_64& rng) {
  auto renderer = Renderer::create();
  if (!renderer) return std::unexpected(renderer.error());
  const auto prims = scenePrimitives(scene);
  renderer->setScene(prims);
  return renderer->render(T_W_C, K, options, rng);
}

int countLabel(const std::vector<std::int32_t>& label_image, std::int32_t label) {
  return static_cast<int>(std::count(label_image.begin(), label_image.end(), label));
}

}  // namespace rfgrasp::sim
