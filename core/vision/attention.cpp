#include "core/vision/attention.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

namespace rfgrasp::vision {

std::vector<std::uint8_t> squareMask(const Heightmaps& maps, const geometry::Vec3& p_W,
                                     double side_m) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(maps.width_px) * maps.height_px, 0);
  const double half = 0.5 * side_m + 1e-9;  // a centre exactly on the border is inside
  for (int r = 0; r < maps.height_px; ++r) {
    for (int c = 0; c < maps.width_px; ++c) {
      const geometry::Vec3 q = maps.pixelCenter_W(r, c);
      if (std::abs(q.x() - p_W.x()) <= half && std::abs(q.y() - p_W.y()) <= half) {
        mask[maps.index(r, c)] = 1;
      }
    }
  }
  return mask;
}

std::vector<float> gaussianKernel(const Heightmaps& maps, const geometry::Vec3& p_W,
                                  const geometry::Mat3& Sigma_p, double sigma_floor_m) {
  Eigen::Matrix2d S =
      0.5 * (Sigma_p.topLeftCorner<2, 2>() + Sigma_p.topLeftCorner<2, 2>().transpose());
  if (!S.allFinite()) S = Eigen::Matrix2d::Zero();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(S);
  Eigen::Vector2d ev = eig.eigenvalues();
  const double floor2 = std::max(sigma_floor_m * sigma_floor_m, 1e-12);
  for (int i = 0; i < 2; ++i) ev[i] = std::max(ev[i], floor2);
  const Eigen::Matrix2d S_inv =
      eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  std::vector<float> k(static_cast<std::size_t>(maps.width_px) * maps.height_px);
  for (int r = 0; r < maps.height_px; ++r) {
    for (int c = 0; c < maps.width_px; ++c) {
      const geometry::Vec3 q = maps.pixelCenter_W(r, c);
      const Eigen::Vector2d d(q.x() - p_W.x(), q.y() - p_W.y());
      k[maps.index(r, c)] = static_cast<float>(std::exp(-0.5 * d.dot(S_inv * d)));
    }
  }
  return k;
}

ColorAttention colorAttention(const Heightmaps& maps, const geometry::Vec3& target_linear_rgb,
                              const ColorAttentionOptions& options) {
  ColorAttention a;
  const std::size_t n = static_cast<std::size_t>(maps.width_px) * maps.height_px;
  a.mask.assign(n, 0);
  const ColorMatch match(target_linear_rgb, options.match);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d sum2 = Eigen::Matrix2d::Zero();
  for (int r = 0; r < maps.height_px; ++r) {
    for (int c = 0; c < maps.width_px; ++c) {
      const std::size_t i = maps.index(r, c);
      if (maps.height_m[i] < options.min_height_m) continue;
      if (!match(maps.rgb[3 * i], maps.rgb[3 * i + 1], maps.rgb[3 * i + 2])) continue;
      a.mask[i] = 1;
      ++a.count;
      const geometry::Vec3 q = maps.pixelCenter_W(r, c);
      const Eigen::Vector2d xy(q.x(), q.y());
      sum += xy;
      sum2 += xy * xy.transpose();
    }
  }
  a.found = a.count >= options.min_pixels && a.count > 0;
  if (a.count > 0) {
    const Eigen::Vector2d mean = sum / a.count;
    a.centroid_W = geometry::Vec3(mean.x(), mean.y(), maps.origin_W.z());
    a.Sigma = geometry::Mat3::Zero();
    a.Sigma.topLeftCorner<2, 2>() = sum2 / a.count - mean * mean.transpose();
    a.Sigma(2, 2) = options.sigma_floor_m * options.sigma_floor_m;
  }
  return a;
}

}  // namespace rfgrasp::vision
