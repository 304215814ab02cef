// The only translation unit that includes PCL.
#include "core/mapping/clustering.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace rfgrasp::mapping::detail {

std::vector<std::vector<int>> euclideanClusters(std::span<const Eigen::Vector3f> points,
                                                double tolerance_m, int min_size) {
  std::vector<std::vector<int>> out;
  if (points.empty()) return out;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->points.reserve(points.size());
  for (const auto& p : points) cloud->points.emplace_back(p.x(), p.y(), p.z());
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  cloud->height = 1;
  cloud->is_dense = true;

  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance_m);
  ec.setMinClusterSize(std::max(1, min_size));
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);

  out.reserve(clusters.size());
  for (auto& c : clusters) out.emplace_back(c.indices.begin(), c.indices.end());
  for (auto& c : out) std::sort(c.begin(), c.end());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  return out;
}

std::vector<std::vector<int>> voxelClusters(std::span<const Eigen::Vector3i> cells,
                                            const Eigen::Vector3i& grid_size,
                                            double tolerance_voxels, int min_size) {
  std::vector<std::vector<int>> out;
  if (cells.empty()) return out;
  // Neighbour offsets strictly within the tolerance (PCL's radius search is "<= r", but on a
  // grid the squared offsets are integers, so the boundary only matters at exact integers).
  const int reach = static_cast<int>(std::floor(tolerance_voxels));
  const double tol2 = tolerance_voxels * tolerance_voxels;
  std::vector<Eigen::Vector3i> offsets;
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx) {
        const int d2 = dx * dx + dy * dy + dz * dz;
        if (d2 == 0 || d2 > tol2) continue;
        // Half of the offsets suffice for union-find (each pair is seen once).
        if (std::make_tuple(dz, dy, dx) < std::make_tuple(0, 0, 0)) continue;
        offsets.emplace_back(dx, dy, dz);
      }
  // Dense index: voxel -> point index + 1 (0 = not a point).
  const std::size_t sx = grid_size.x(), sy = grid_size.y();
  std::vector<int> at(sx * sy * static_cast<std::size_t>(grid_size.z()), 0);
  auto flat = [&](const Eigen::Vector3i& c) {
    return static_cast<std::size_t>(c.x()) +
           sx * (static_cast<std::size_t>(c.y()) + sy * static_cast<std::size_t>(c.z()));
  };
  for (std::size_t i = 0; i < cells.size(); ++i) at[flat(cells[i])] = static_cast<int>(i) + 1;
  std::vector<int> parent(cells.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (const auto& o : offsets) {
      const Eigen::Vector3i c = cells[i] + o;
      if ((c.array() < 0).any() || (c.array() >= grid_size.array()).any()) continue;
      const int j = at[flat(c)] - 1;
      if (j < 0) continue;
      const int a = find(static_cast<int>(i)), b = find(j);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> slot(cells.size(), -1);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int r = find(static_cast<int>(i));
    if (slot[r] < 0) {
      slot[r] = static_cast<int>(out.size());
      out.emplace_back();
    }
    out[slot[r]].push_back(static_cast<int>(i));
  }
  std::erase_if(out, [&](const auto& c) { return static_cast<int>(c.size()) < min_size; });
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  return out;
}

}  // namespace rfgrasp::mapping::detail
