#pragma once
// Test equipment: the ChArUco board as geometry for the simulated cell's renderer, so that the
// detection and hand-eye tests see the board as the wrist camera would (perspective, shading,
// sensor noise, aliased edges) at an exactly known pose.

#include <cstdint>
#include <random>
#include <vector>

#include "core/calibration/charuco_board.hpp"
#include "core/common/error.hpp"
#include "sim/render/renderer.hpp"

namespace rfgrasp::calibration::testing {

/// A grey table top (z <= 0 in W) and the board on it at T_W_T, in one renderer.
class RenderedBoard {
 public:
  static Expected<RenderedBoard> create(const CharucoBoardSpec& spec, const geometry::Pose& T_W_T);

  /// A frame from T_W_C with the renderer's realistic defaults (noise, shadows, lighting drawn
  /// from `seed`). The renderer casts one ray per pixel; a camera's pixel integrates light over
  /// its area, so each pixel here is the mean of `supersample` x `supersample` rays (without
  /// that, an edge along the pixel grid is only known to a pixel and straight-on views lose
  /// their sub-pixel corners).
  hw::RgbdFrame render(const geometry::Pose& T_W_C, const hw::CameraIntrinsics& K,
                       std::uint64_t seed, int supersample = 3);

  [[nodiscard]] int primitiveCount() const { return primitive_count_; }

 private:
  RenderedBoard(sim::Renderer renderer, int primitive_count)
      : renderer_(std::move(renderer)), primitive_count_(primitive_count) {}
  sim::Renderer renderer_;
  int primitive_count_ = 0;
};

}  // namespace rfgrasp::calibration::testing
