#pragma once
// RGB-D rendering of the simulated cell by ray casting (Embree 3), at a D415's intrinsics and
// with its depth artefacts: z-depth noise that grows with the square of the distance (stereo),
// invalid (0) pixels at depth discontinuities and outside [depth_min, depth_max]; colour with
// Lambert shading, optional cast shadows and per-frame lighting variation (so colour-based
// detection suffers as in the paper's baseline). The independent world's stereo artefacts
// (correlated noise, holes on dark and metal surfaces) are in depth_artifacts.hpp, switched
// on by RenderOptions::stereo_noise and depth_holes.
//
// The renderer keeps one Embree scene. Each primitive is an instance of a small geometry
// (boxes as triangles, spheres, cylinders and capsules as exact analytic surfaces); identical
// shapes share their geometry. Calling setScene/setExtras again with the same shapes in the
// same order only updates instance transforms; a changed shape rebuilds that one geometry.
// Embree stays inside renderer.cpp.

#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"
#include "sim/render/depth_artifacts.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim {

/// Per-pixel labels: what the pixel shows. Scene primitives carry the labels below (see
/// scenePrimitives); callers choose their own non-negative labels for extra geometry.
namespace labels {
constexpr std::int32_t kNothing = -1;
constexpr std::int32_t kFloor = -2;
constexpr std::int32_t kTable = -3;
constexpr std::int32_t kObjectBase = 0;        ///< objects[i] -> i
constexpr std::int32_t kOccluderBase = 10000;  ///< occluders[j] -> 10000 + j
constexpr std::int32_t kPlaceBinBase = 20000;  ///< place_bins[k] -> 20000 + k
constexpr std::int32_t kCoverBase = 30000;     ///< covers[c] -> 30000 + c
constexpr std::int32_t kExtraBase = 40000;     ///< suggested start for arm/gripper bodies
}  // namespace labels

/// One rigid primitive placed in the world.
struct RenderPrimitive {
  Shape shape = Box{};
  Pose T_W_P = Pose::Identity();
  Rgb color;
  std::int32_t label = 0;
  /// Only metal matters to the renderer: it is specular for RenderOptions::depth_holes.
  Material material = Material::kPlastic;
};

/// The floor, the table top, every object, occluder wall, place-bin wall and draped cover cell
/// of the scene, labelled as in `labels`, occluders, bins and covers with their material. Covers
/// must be draped (parseScenario and the generator do it).
std::vector<RenderPrimitive> scenePrimitives(const Scene& scene);

/// The floor, the table top and scene.objects[object_index] alone (for "seen alone" counts).
std::vector<RenderPrimitive> isolatedObjectPrimitives(const Scene& scene, std::size_t object_index);

struct RenderOptions {
  bool depth_noise = true;
  /// D415-like stereo noise: sigma_z = c * z^2 (c in 1/m; ~0.001-0.002 for a D415 at 640x480).
  double depth_noise_c_per_m = 0.0015;
  /// Invalidate the far side of depth discontinuities (where stereo matching fails).
  bool invalidate_edges = true;
  double edge_jump_m = 0.02;  ///< neighbour depth difference that counts as a discontinuity
  int edge_width_px = 1;      ///< invalid band width on the far side
  /// Random light direction, intensity, ambient level and colour cast per frame.
  bool lighting_variation = true;
  bool shadows = true;              ///< cast shadows from the (directional) light
  double color_noise_levels = 2.0;  ///< sensor noise std-dev in 8-bit levels; 0 = off
  /// Stereo depth noise, correlated between neighbours (depth_artifacts.hpp); when enabled it
  /// replaces the white noise of depth_noise / depth_noise_c_per_m.
  StereoNoiseOptions stereo_noise;
  /// Holes on dark surfaces and on metal at mirror or grazing angles (depth_artifacts.hpp).
  DepthHoleOptions depth_holes;
};

/// The lighting a frame was rendered with (drawn per frame when lighting_variation is on).
struct Lighting {
  Vec3 to_light_W = Vec3(0.3, 0.2, 0.93).normalized();  ///< unit vector towards the light
  double intensity = 0.8;
  double ambient = 0.3;
  Rgb tint{1.0, 1.0, 1.0};  ///< colour cast (white balance error)
};

/// What setScene / setExtras did.
struct UpdateStats {
  int added = 0;     ///< new instances
  int reshaped = 0;  ///< instances whose geometry changed
  int moved = 0;     ///< instances whose transform changed
  int removed = 0;
  int geometries_built = 0;  ///< Embree geometries created (shared shapes are built once)
};

struct RendererConfig {
  int num_threads = 0;   ///< render threads; 0 = all hardware threads
  int packet_size = 16;  ///< rays per Embree packet: 8 or 16
};

/// A camera pose and intrinsics.
struct View {
  Pose T_W_C = Pose::Identity();
  hw::CameraIntrinsics K;
};

/// A high pinhole camera straight above the table's centre that sees the whole table plus
/// `margin_m` on each side; image up = +x (away from the arm), image right = -y.
View topDownView(const Table& table, int width_px = 960, double margin_m = 0.1);

/// Not thread-safe: one thread at a time calls setScene/setExtras/render (render itself uses
/// RendererConfig::num_threads threads inside).
class Renderer {
 public:
  static Expected<Renderer> create(const RendererConfig& config = {});
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  ~Renderer();

  /// Sets the world's primitives (usually scenePrimitives(scene), or the physics world's
  /// bodies). Same shape at the same index: the transform is updated in place.
  UpdateStats setScene(std::span<const RenderPrimitive> primitives);
  /// Sets extra geometry drawn with the scene (the arm and gripper bodies, per frame).
  UpdateStats setExtras(std::span<const RenderPrimitive> primitives);

  /// Renders colour, depth (and optionally per-pixel labels, noise-free) from T_W_C.
  /// Deterministic for a given rng state, whatever the thread count.
  hw::RgbdFrame render(const Pose& T_W_C, const hw::CameraIntrinsics& K,
                       const RenderOptions& options, std::mt19937_64& rng,
                       std::vector<std::int32_t>* labels = nullptr,
                       Lighting* lighting_used = nullptr);

  /// Number of instances currently in the scene (both layers).
  [[nodiscard]] int instanceCount() const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Convenience: a renderer for one frame of a scene (creates the Embree device each call).
Expected<hw::RgbdFrame> renderScene(const Scene& scene, const Pose& T_W_C,
                                    const hw::CameraIntrinsics& K, const RenderOptions& options,
                                    std::mt19937_64& rng);

/// Pixels showing `label` in a label image.
int countLabel(const std::vector<std::int32_t>& labels, std::int32_t label);

}  // namespace rfgrasp::sim
