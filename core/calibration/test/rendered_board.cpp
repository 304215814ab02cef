#include "core/calibration/test/rendered_board.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "sim/render/charuco_print.hpp"

namespace rfgrasp::calibration::testing {

using geometry::Pose;
using geometry::Vec3;

Expected<RenderedBoard> RenderedBoard::create(const CharucoBoardSpec& spec, const Pose& T_W_T) {
  auto prims = sim::charucoBoardPrimitives(spec, T_W_T, sim::labels::kExtraBase);
  if (!prims) return std::unexpected(prims.error());
  sim::RenderPrimitive table;
  table.shape = sim::Box{Vec3(1.6, 1.6, 0.04)};
  table.T_W_P.translation() = Vec3(0.6, 0.0, -0.02);
  table.color = {0.45, 0.42, 0.38};
  table.label = sim::labels::kTable;
  prims->push_back(table);
  auto renderer = sim::Renderer::create();
  if (!renderer) return std::unexpected(renderer.error());
  renderer->setScene(*prims);
  return RenderedBoard(std::move(*renderer), static_cast<int>(prims->size()));
}

hw::RgbdFrame RenderedBoard::render(const Pose& T_W_C, const hw::CameraIntrinsics& K,
                                    std::uint64_t seed, int supersample) {
  std::mt19937_64 rng(seed);
  const int s = std::max(supersample, 1);
  // Ray (U, V) of the fine image sits at (U - (s - 1) / 2) / s in the coarse one, so that the
  // mean of each s x s block is centred on its coarse pixel.
  hw::CameraIntrinsics fine = K;
  fine.width_px = K.width_px * s;
  fine.height_px = K.height_px * s;
  fine.fx_px = K.fx_px * s;
  fine.fy_px = K.fy_px * s;
  fine.cx_px = K.cx_px * s + 0.5 * (s - 1);
  fine.cy_px = K.cy_px * s + 0.5 * (s - 1);
  const hw::RgbdFrame hi = renderer_.render(T_W_C, fine, sim::RenderOptions{}, rng);
  if (s == 1) return hi;
  hw::RgbdFrame out;
  out.intrinsics = K;
  out.T_W_C = T_W_C;
  out.stamp_s = hi.stamp_s;
  const auto W = static_cast<std::size_t>(K.width_px), H = static_cast<std::size_t>(K.height_px);
  const auto S = static_cast<std::size_t>(s), FW = W * S;
  out.rgb.resize(W * H * 3);
  out.depth_m.assign(W * H, 0.0f);
  for (std::size_t v = 0; v < H; ++v) {
    for (std::size_t u = 0; u < W; ++u) {
      std::array<unsigned, 3> sum{};
      float depth_sum = 0.0f;
      int valid = 0;
      for (std::size_t dv = 0; dv < S; ++dv) {
        for (std::size_t du = 0; du < S; ++du) {
          const std::size_t p = (v * S + dv) * FW + u * S + du;
          for (std::size_t c = 0; c < 3; ++c) sum[c] += hi.rgb[3 * p + c];
          if (hi.depth_m[p] > 0.0f) {
            depth_sum += hi.depth_m[p];
            ++valid;
          }
        }
      }
      for (std::size_t c = 0; c < 3; ++c) {
        out.rgb[3 * (v * W + u) + c] = static_cast<std::uint8_t>((sum[c] + S * S / 2) / (S * S));
      }
      if (valid > 0) out.depth_m[v * W + u] = depth_sum / static_cast<float>(valid);
    }
  }
  return out;
}

}  // namespace rfgrasp::calibration::testing
