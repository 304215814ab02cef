#pragma once
// Internal: Euclidean clustering of points (PCL's EuclideanClusterExtraction behind an
// Eigen-only signature, so PCL's headers stay in clustering.cpp).

#include <Eigen/Core>
#include <span>
#include <vector>

namespace rfgrasp::mapping::detail {

/// Connected components of the points under "closer than tolerance_m"; each cluster lists
/// point indices. Clusters smaller than min_size are dropped; order: largest first.
std::vector<std::vector<int>> euclideanClusters(std::span<const Eigen::Vector3f> points,
                                                double tolerance_m, int min_size);

}  // namespace rfgrasp::mapping::detail
