#include "plugins/dqn_core/container_check.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace rfgrasp::dqn {

int dropContainerGrasps(const vision::Heightmaps& maps, const vision::Heightmaps& crop,
                        const geometry::Vec3& seed_W, std::vector<std::uint8_t>& clear,
                        const ContainerCheckOptions& o) {
  const int H = maps.height_px, W = maps.width_px;
  const int h = crop.height_px, w = crop.width_px;
  const std::size_t plane = static_cast<std::size_t>(h) * w;
  const double res = maps.resolution_m;
  if (plane == 0 || H * W == 0 || clear.size() % plane != 0 || res <= 0.0) return 0;
  const std::size_t rotations = clear.size() / plane;
  const int seed_col = static_cast<int>(std::floor((seed_W.x() - maps.origin_W.x()) / res));
  const int seed_row = static_cast<int>(std::floor((seed_W.y() - maps.origin_W.y()) / res));
  if (seed_row < 0 || seed_col < 0 || seed_row >= H || seed_col >= W) return 0;

  // Raised: what rises above the target's top. Its cells are grown first, so that gaps the depth
  // noise leaves in a thin wall (missing or low cells) do not open a ring.
  const double level = std::max(
      static_cast<double>(maps.height_m[maps.index(seed_row, seed_col)]) + o.surface_tolerance_m,
      o.min_level_m);
  const cv::Mat height(H, W, CV_32F, const_cast<float*>(maps.height_m.data()));
  cv::Mat high;
  cv::compare(height, level, high, cv::CMP_GE);
  const int gap_px = static_cast<int>(std::ceil(0.5 * o.bridged_gap_m / res));
  if (gap_px > 0) {
    cv::dilate(high, high,
               cv::getStructuringElement(cv::MORPH_RECT, {2 * gap_px + 1, 2 * gap_px + 1}));
  }
  cv::Mat seed = cv::Mat::zeros(H, W, CV_8U);
  cv::circle(seed, {seed_col, seed_row}, static_cast<int>(std::ceil(o.seed_radius_m / res)),
             cv::Scalar(1), cv::FILLED);
  const cv::Mat low = ((255 - high) & 1) | seed;
  high = 1 - low;

  // Inside (reached from the target) and outside (reached from the border), 4-connected.
  cv::Mat low_labels, high_labels;
  const int n_low = cv::connectedComponents(low, low_labels, 4, CV_32S);
  std::vector<char> inside(n_low, 0), outside(n_low, 0);
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      const int l = low_labels.at<int>(r, c);
      if (l == 0) continue;
      if (seed.at<std::uint8_t>(r, c)) inside[l] = 1;
      if (r == 0 || c == 0 || r == H - 1 || c == W - 1) outside[l] = 1;
    }
  }
  for (int k = 1; k < n_low; ++k) {
    if (inside[k] && outside[k]) return 0;  // the target is not enclosed
  }
  // Rings: raised regions (8-connected, as a wall crossed at a slant is) touching both; each
  // one's rim is its highest cell.
  const int n_high = cv::connectedComponents(high, high_labels, 8, CV_32S);
  std::vector<char> touches_in(n_high, 0), touches_out(n_high, 0);
  std::vector<float> rim(n_high, 0.0f);
  constexpr int kDr[4] = {-1, 1, 0, 0}, kDc[4] = {0, 0, -1, 1};
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      const int l = low_labels.at<int>(r, c);
      if (l == 0) {
        const int k = high_labels.at<int>(r, c);
        rim[k] = std::max(rim[k], maps.height_m[maps.index(r, c)]);
        continue;
      }
      if (!inside[l] && !outside[l]) continue;
      for (int d = 0; d < 4; ++d) {
        const int rr = r + kDr[d], cc = c + kDc[d];
        if (rr < 0 || cc < 0 || rr >= H || cc >= W || low_labels.at<int>(rr, cc) != 0) continue;
        const int k = high_labels.at<int>(rr, cc);
        if (inside[l]) touches_in[k] = 1;
        if (outside[l]) touches_out[k] = 1;
      }
    }
  }

  // A grasp lifts the container when it grips a ring near its rim (lower down on the ring it
  // grips what leans on the wall, not the wall).
  const int c0 = static_cast<int>(std::lround((crop.origin_W.x() - maps.origin_W.x()) / res));
  const int r0 = static_cast<int>(std::lround((crop.origin_W.y() - maps.origin_W.y()) / res));
  int dropped = 0;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::size_t i = crop.index(r, c);
      bool any = false;
      for (std::size_t k = 0; k < rotations && !any; ++k) any = clear[k * plane + i] != 0;
      if (!any) continue;
      float top = 0.0f;
      int ring = 0;
      for (int rr = r - 1; rr <= r + 1; ++rr) {
        for (int cc = c - 1; cc <= c + 1; ++cc) {
          const int mr = rr + r0, mc = cc + c0;  // in the maps
          if (mr < 0 || mc < 0 || mr >= H || mc >= W) continue;
          top = std::max(top, maps.height_m[maps.index(mr, mc)]);
          const int k = high_labels.at<int>(mr, mc);
          if (k > 0 && touches_in[k] && touches_out[k]) ring = k;
        }
      }
      if (ring == 0 || top < rim[ring] - o.rim_band_m) continue;
      for (std::size_t k = 0; k < rotations; ++k) clear[k * plane + i] = 0;
      ++dropped;
    }
  }
  return dropped;
}

}  // namespace rfgrasp::dqn
