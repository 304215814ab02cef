#include "core/calibration/test/rendered_board.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

namespace rfgrasp::calibration::testing {
namespace {

using geometry::Pose;
using geometry::Vec3;

// Black rectangles [c0, c1) x [r0, r1) in pixels.
struct Rect {
  int c0, c1, r0, r1;
};

// Runs of black pixels per row, merged downwards while a run of the same columns continues:
// a few hundred rectangles for a board instead of one box per pixel.
std::vector<Rect> blackRectangles(const BoardImage& img) {
  std::vector<Rect> done;
  std::map<std::pair<int, int>, int> open;  // (c0, c1) -> first row
  for (int r = 0; r <= img.height_px; ++r) {
    std::map<std::pair<int, int>, int> next;
    if (r < img.height_px) {
      const std::uint8_t* row = &img.gray[static_cast<std::size_t>(r) * img.width_px];
      for (int c = 0; c < img.width_px;) {
        if (row[c] >= 128) {
          ++c;
          continue;
        }
        const int c0 = c;
        while (c < img.width_px && row[c] < 128) ++c;
        const auto key = std::make_pair(c0, c);
        const auto it = open.find(key);
        next[key] = it == open.end() ? r : it->second;
      }
    }
    for (const auto& [key, r0] : open) {
      if (!next.contains(key)) done.push_back({key.first, key.second, r0, r});
    }
    open = std::move(next);
  }
  return done;
}

Pose placed(const Pose& T_W_T, const Vec3& center_T) {
  Pose T_T_P = Pose::Identity();
  T_T_P.translation() = center_T;
  return T_W_T * T_T_P;
}

}  // namespace

Expected<std::vector<sim::RenderPrimitive>> boardPrimitives(const CharucoBoardSpec& spec,
                                                            const Pose& T_W_T,
                                                            std::int32_t first_label) {
  auto dict = parseDictionary(spec.dictionary);
  if (!dict) return std::unexpected(dict.error());
  // About 20 px per marker bit, so the drawn marker cells are whole pixels to within rounding.
  const int px_per_square =
      static_cast<int>(std::lround(20.0 * (dict->marker_bits + 2) * spec.square_m / spec.marker_m));
  auto img = drawBoard(spec, px_per_square);
  if (!img) return std::unexpected(img.error());
  const double mpp = img->metres_per_px;

  // The black boxes span z in [0, 0.1 mm] (their visible face is the board plane z = 0); the
  // plate's face is 0.15 mm behind, at +z. Less than the renderer's 0.2 mm shadow-ray offset,
  // so the boxes cast no shadow fringe on the plate that would shift the corners.
  constexpr double kInkThickness_m = 1e-4;
  constexpr double kPlateGap_m = 1.5e-4;
  constexpr double kPlateThickness_m = 0.003;
  const double margin_m = 0.5 * spec.square_m;
  std::vector<sim::RenderPrimitive> prims;
  sim::RenderPrimitive plate;
  const Vec3 size_T(spec.squares_x * spec.square_m, spec.squares_y * spec.square_m, 0.0);
  plate.shape =
      sim::Box{Vec3(size_T.x() + 2 * margin_m, size_T.y() + 2 * margin_m, kPlateThickness_m)};
  plate.T_W_P = placed(
      T_W_T, Vec3(0.5 * size_T.x(), 0.5 * size_T.y(), kPlateGap_m + 0.5 * kPlateThickness_m));
  plate.color = {0.85, 0.85, 0.85};
  plate.label = first_label;
  prims.push_back(plate);
  for (const Rect& r : blackRectangles(*img)) {
    sim::RenderPrimitive ink;
    ink.shape = sim::Box{Vec3((r.c1 - r.c0) * mpp, (r.r1 - r.r0) * mpp, kInkThickness_m)};
    ink.T_W_P = placed(
        T_W_T, Vec3(0.5 * (r.c0 + r.c1) * mpp, 0.5 * (r.r0 + r.r1) * mpp, 0.5 * kInkThickness_m));
    ink.color = {0.03, 0.03, 0.03};
    ink.label = first_label + static_cast<std::int32_t>(prims.size());
    prims.push_back(ink);
  }
  return prims;
}

Expected<RenderedBoard> RenderedBoard::create(const CharucoBoardSpec& spec, const Pose& T_W_T) {
  auto prims = boardPrimitives(spec, T_W_T, sim::labels::kExtraBase);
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
