#pragma once
// Internal: Euclidean clustering of points (PCL's EuclideanClusterExtraction behind an
// Eigen-only signature, so PCL's headers stay in clustering.cpp).

#include <Eigen/Core>
#include <span>
#include <vector>

namespace rfgrasp::mapping::detail {

/// Connected components of the points under "closer than tolerance_m" (PCL's
/// EuclideanClusterExtraction with a kd-tree); each cluster lists point indices. Clusters
/// smaller than min_size are dropped; order: largest first, ties by smallest first index.
std::vector<std::vector<int>> euclideanClusters(std::span<const Eigen::Vector3f> points,
                                                double tolerance_m, int min_size);

/// The same clustering for points that are voxel centres of a grid: `cells` are their voxel
/// indices (distinct), and two voxels are neighbours when their centres are closer than
/// tolerance_voxels voxel sizes. Equal to euclideanClusters on the centres (tested), in time
/// linear in the number of voxels instead of a kd-tree radius search per point.
std::vector<std::vector<int>> voxelClusters(std::span<const Eigen::Vector3i> cells,
                                            const Eigen::Vector3i& grid_size,
                                            double tolerance_voxels, int min_size);

}  // namespace rfgrasp::mapping::detail
