#pragma once
// An occluded region of the workspace as the planner sees it: a 3-D Gaussian (x^m, Σ^m) in the
// world frame (paper §IV-A, "Modeling Environmental Uncertainties"). The mean stays fixed over a
// planning horizon; the covariance shrinks as the region is observed (observation_model.hpp).

#include "core/geometry/pose.hpp"

namespace rfgrasp::belief {

/// Where a region's Gaussian came from.
enum class RegionSource {
  kCluster,   ///< fitted to a cluster of occluded voxels of the map
  kTagPrior,  ///< no cluster holds the RFID location: a Gaussian at p_W with the localizer's Σ_p
};

struct GaussianRegion {
  geometry::Vec3 mean_W = geometry::Vec3::Zero();     ///< x^m, metres
  geometry::Mat3 Sigma = geometry::Mat3::Identity();  ///< Σ^m, m^2, symmetric positive definite
  int voxel_count = 0;     ///< occluded voxels of the cluster (0 for a tag prior)
  double volume_m3 = 0.0;  ///< voxel_count times the voxel volume
  RegionSource source = RegionSource::kCluster;
  bool contains_tag = false;  ///< the RFID location lies in (or within tolerance of) this region

  [[nodiscard]] double trace() const { return Sigma.trace(); }
};

}  // namespace rfgrasp::belief
