#include "core/vision/projection.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace rfgrasp::vision {

HeightmapSpec HeightmapSpec::tableWorkspace(double resolution_m) {
  HeightmapSpec s;
  s.origin_W = geometry::Vec3(0.25, -0.6, 0.0);
  s.resolution_m = resolution_m;
  s.width_px = static_cast<int>(std::lround(0.8 / resolution_m));
  s.height_px = static_cast<int>(std::lround(1.2 / resolution_m));
  return s;
}

HeightmapSpec HeightmapSpec::square(const geometry::Vec3& center_W, int size_px,
                                    double resolution_m, double table_z_m) {
  HeightmapSpec s;
  s.resolution_m = resolution_m;
  s.width_px = size_px;
  s.height_px = size_px;
  const double half = 0.5 * size_px * resolution_m;
  // Snap the origin to the resolution grid so that squares around nearby centres share pixels.
  s.origin_W =
      geometry::Vec3(std::round((center_W.x() - half) / resolution_m) * resolution_m,
                     std::round((center_W.y() - half) / resolution_m) * resolution_m, table_z_m);
  return s;
}

Expected<void> checkHeightmapSpec(const HeightmapSpec& spec) {
  if (!(spec.resolution_m > 0.0) || !std::isfinite(spec.resolution_m)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("heightmap resolution_m must be positive, got {}", spec.resolution_m));
  }
  if (spec.width_px <= 0 || spec.height_px <= 0 || spec.width_px > 20000 ||
      spec.height_px > 20000) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("heightmap size must be 1..20000 pixels a side, got {} x {}",
                            spec.width_px, spec.height_px));
  }
  if (!spec.origin_W.allFinite()) {
    return fail(ErrorCode::kInvalidArgument, "heightmap origin_W must be finite");
  }
  return {};
}

Expected<void> checkRgbdFrame(const hw::RgbdFrame& f, std::size_t index) {
  const auto& K = f.intrinsics;
  if (K.width_px <= 0 || K.height_px <= 0 || !(K.fx_px > 0) || !(K.fy_px > 0)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("frame {}: intrinsics need positive size and focal lengths", index));
  }
  const std::size_t n = static_cast<std::size_t>(K.width_px) * K.height_px;
  if (f.depth_m.size() != n || f.rgb.size() != 3 * n) {
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("frame {}: {} x {} intrinsics need {} depth and {} rgb values, got "
                    "{} and {}",
                    index, K.width_px, K.height_px, n, 3 * n, f.depth_m.size(), f.rgb.size()));
  }
  return {};
}

Expected<Heightmaps> buildHeightmaps(std::span<const hw::RgbdFrame> frames,
                                     const HeightmapSpec& spec) {
  if (auto ok = checkHeightmapSpec(spec); !ok) return std::unexpected(ok.error());
  if (frames.empty()) return fail(ErrorCode::kInvalidArgument, "no RGB-D frames to project");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (auto ok = checkRgbdFrame(frames[i], i); !ok) return std::unexpected(ok.error());
  }

  Heightmaps maps;
  maps.origin_W = spec.origin_W;
  maps.resolution_m = spec.resolution_m;
  maps.width_px = spec.width_px;
  maps.height_px = spec.height_px;
  const std::size_t cells = static_cast<std::size_t>(spec.width_px) * spec.height_px;
  maps.height_m.assign(cells, -std::numeric_limits<float>::infinity());
  maps.rgb.assign(3 * cells, 0);
  maps.known.assign(cells, 0);

  const double inv_res = 1.0 / spec.resolution_m;
  std::size_t landed = 0;
  for (const hw::RgbdFrame& f : frames) {
    const auto& K = f.intrinsics;
    const Eigen::Matrix3d R = f.T_W_C.linear();
    const Eigen::Vector3d t = f.T_W_C.translation();
    for (int v = 0; v < K.height_px; ++v) {
      const double yc = (v - K.cy_px) / K.fy_px;
      for (int u = 0; u < K.width_px; ++u) {
        const std::size_t pi = static_cast<std::size_t>(v) * K.width_px + u;
        const double d = f.depth_m[pi];
        if (!(d > 0.0) || !std::isfinite(d)) continue;
        const Eigen::Vector3d p_C((u - K.cx_px) / K.fx_px * d, yc * d, d);
        const Eigen::Vector3d p_W = R * p_C + t;
        const double z = p_W.z() - spec.origin_W.z();
        if (z > spec.max_height_m) continue;
        const double fc = std::floor((p_W.x() - spec.origin_W.x()) * inv_res);
        const double fr = std::floor((p_W.y() - spec.origin_W.y()) * inv_res);
        if (fc < 0 || fr < 0 || fc >= spec.width_px || fr >= spec.height_px) continue;
        const std::size_t ci = maps.index(static_cast<int>(fr), static_cast<int>(fc));
        const float h = static_cast<float>(std::max(z, 0.0));  // noise below the table: table
        ++landed;
        if (maps.known[ci] && h <= maps.height_m[ci]) continue;
        maps.known[ci] = 1;
        maps.height_m[ci] = h;
        for (int k = 0; k < 3; ++k) maps.rgb[3 * ci + k] = f.rgb[3 * pi + k];
      }
    }
  }
  if (landed == 0) {
    return fail(ErrorCode::kInvalidArgument,
                "no valid depth point of the frames falls inside the heightmap's area (check "
                "T_W_C and the workspace)");
  }
  fillMissing(maps, spec.max_fill_passes, spec.fill_rgb);
  return maps;
}

double connectedReach(const Heightmaps& maps, const geometry::Vec3& p_W, double drop_m,
                      double max_radius_m) {
  if (maps.empty()) return 0.0;
  const double res = maps.resolution_m;
  const int c0 = static_cast<int>(std::floor((p_W.x() - maps.origin_W.x()) / res));
  const int r0 = static_cast<int>(std::floor((p_W.y() - maps.origin_W.y()) / res));
  if (c0 < 0 || r0 < 0 || c0 >= maps.width_px || r0 >= maps.height_px) return 0.0;
  // The seed: the highest cell within 1 cm (the surface the fingers close on).
  const int near = std::max(1, static_cast<int>(std::lround(0.01 / res)));
  int seed_r = r0, seed_c = c0;
  for (int r = std::max(0, r0 - near); r <= std::min(maps.height_px - 1, r0 + near); ++r) {
    for (int c = std::max(0, c0 - near); c <= std::min(maps.width_px - 1, c0 + near); ++c) {
      if (maps.height_m[maps.index(r, c)] > maps.height_m[maps.index(seed_r, seed_c)]) {
        seed_r = r;
        seed_c = c;
      }
    }
  }
  const float floor_m = maps.height_m[maps.index(seed_r, seed_c)] - static_cast<float>(drop_m);
  const double max_r2 = max_radius_m * max_radius_m;
  std::vector<std::uint8_t> visited(maps.height_m.size(), 0);
  std::vector<std::pair<int, int>> stack{{seed_r, seed_c}};
  visited[maps.index(seed_r, seed_c)] = 1;
  double reach2 = 0.0;
  while (!stack.empty()) {
    const auto [r, c] = stack.back();
    stack.pop_back();
    const Eigen::Vector2d d = (maps.pixelCenter_W(r, c) - p_W).head<2>();
    reach2 = std::max(reach2, d.squaredNorm());
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int rr = r + dr, cc = c + dc;
        if (rr < 0 || cc < 0 || rr >= maps.height_px || cc >= maps.width_px) continue;
        const std::size_t i = maps.index(rr, cc);
        if (visited[i] || maps.height_m[i] < floor_m) continue;
        if ((maps.pixelCenter_W(rr, cc) - p_W).head<2>().squaredNorm() > max_r2) continue;
        visited[i] = 1;
        stack.emplace_back(rr, cc);
      }
    }
  }
  return std::sqrt(reach2);
}

int fillMissing(Heightmaps& maps, int max_passes, const std::array<std::uint8_t, 3>& fill_rgb) {
  const int W = maps.width_px;
  const int H = maps.height_px;
  // filled: 1 for known cells and for cells filled in an earlier pass.
  std::vector<std::uint8_t> filled = maps.known;
  std::vector<int> frontier;
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      if (!filled[maps.index(r, c)]) frontier.push_back(r * W + c);
    }
  }
  std::vector<std::pair<int, std::array<float, 4>>> updates;
  for (int pass = 0; pass < max_passes && !frontier.empty(); ++pass) {
    updates.clear();
    std::vector<int> remaining;
    for (int id : frontier) {
      const int r = id / W, c = id % W;
      std::array<float, 4> sum{0, 0, 0, 0};
      int n = 0;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if ((dr == 0 && dc == 0) || rr < 0 || cc < 0 || rr >= H || cc >= W) continue;
          const std::size_t ni = maps.index(rr, cc);
          if (!filled[ni]) continue;
          sum[0] += maps.height_m[ni];
          for (int k = 0; k < 3; ++k) sum[1 + k] += maps.rgb[3 * ni + k];
          ++n;
        }
      }
      if (n == 0) {
        remaining.push_back(id);
      } else {
        for (float& s : sum) s /= static_cast<float>(n);
        updates.emplace_back(id, sum);
      }
    }
    // Apply after the pass so that a ring depends only on the rings inside it.
    for (const auto& [id, v] : updates) {
      const std::size_t i = static_cast<std::size_t>(id);
      maps.height_m[i] = v[0];
      for (int k = 0; k < 3; ++k)
        maps.rgb[3 * i + k] = static_cast<std::uint8_t>(std::lround(v[1 + k]));
      filled[i] = 1;
    }
    frontier.swap(remaining);
  }
  for (int id : frontier) {
    const std::size_t i = static_cast<std::size_t>(id);
    maps.height_m[i] = 0.0f;
    for (int k = 0; k < 3; ++k) maps.rgb[3 * i + k] = fill_rgb[k];
  }
  return static_cast<int>(frontier.size());
}

Heightmaps cropHeightmaps(const Heightmaps& maps, const geometry::Vec3& center_W, int size_px) {
  RFGRASP_CHECK(size_px > 0, "crop size must be positive");
  Heightmaps out;
  out.resolution_m = maps.resolution_m;
  out.width_px = size_px;
  out.height_px = size_px;
  const double half = 0.5 * size_px;
  const int c0 =
      static_cast<int>(std::lround((center_W.x() - maps.origin_W.x()) / maps.resolution_m - half));
  const int r0 =
      static_cast<int>(std::lround((center_W.y() - maps.origin_W.y()) / maps.resolution_m - half));
  out.origin_W = maps.origin_W + geometry::Vec3(c0 * maps.resolution_m, r0 * maps.resolution_m, 0);
  const std::size_t cells = static_cast<std::size_t>(size_px) * size_px;
  out.height_m.assign(cells, 0.0f);
  out.rgb.assign(3 * cells, 0);
  out.known.assign(cells, 0);
  for (int r = 0; r < size_px; ++r) {
    const int sr = r0 + r;
    if (sr < 0 || sr >= maps.height_px) continue;
    for (int c = 0; c < size_px; ++c) {
      const int sc = c0 + c;
      if (sc < 0 || sc >= maps.width_px) continue;
      const std::size_t si = maps.index(sr, sc), di = out.index(r, c);
      out.height_m[di] = maps.height_m[si];
      out.known[di] = maps.known[si];
      for (int k = 0; k < 3; ++k) out.rgb[3 * di + k] = maps.rgb[3 * si + k];
    }
  }
  return out;
}

}  // namespace rfgrasp::vision
