#pragma once
// The mapping benchmark's body, callable from any tool (`rfgrasp-mapping-bench`, and the
// `rfgrasp-bench mapping` subcommand): a seeded synthetic scene of the paper's kind (a table
// with large occluders and small objects), depth frames from several wrist-camera viewpoints,
// and timings of integration, region extraction and the distance field, with plain OctoMap
// insertPointCloud measured in the same run as the baseline, and single-view classification
// accuracy against the analytic ground truth.

#include <cstdint>
#include <string>

#include "core/common/error.hpp"
#include "core/mapping/world_map.hpp"

namespace rfgrasp::mapping::bench {

struct MappingBenchOptions {
  MapConfig map;                ///< 1 cm over the default workspace unless changed
  hw::CameraIntrinsics camera;  ///< 640 x 480 D415-like by default
  int occluders = 3;            ///< large boxes (the paper's M)
  int objects = 10;             ///< small blocks (the paper's N)
  int frames = 8;               ///< viewpoints, integrated in sequence
  int baseline_frames = 3;      ///< frames for the (slow) plain OctoMap baselines
  int region_repeats = 3;       ///< region extractions timed after each frame
  int edt_queries = 200000;
  double noise_sigma_m = 0.002;  ///< depth noise at 0.7 m (grows with z^2)
  std::uint64_t seed = 1;
};

struct MappingBenchResult {
  int frames = 0;
  int pixels_per_frame = 0;
  double integrate_ms_median = 0.0;  ///< this library's integration of one full frame
  double integrate_ms_max = 0.0;
  double integrate_cpu_ms_median = 0.0;        ///< thread CPU time (stable on a shared machine)
  double baseline_plain_ms_median = 0.0;       ///< OctoMap insertPointCloud, full frame
  double baseline_discretize_ms_median = 0.0;  ///< same with discretize = true
  double baseline_plain_cpu_ms_median = 0.0;
  double speedup_vs_plain = 0.0;  ///< baseline_plain / integrate (median)
  double speedup_vs_discretize = 0.0;
  double cpu_speedup_vs_plain = 0.0;  ///< the same ratio in thread CPU time
  double octomap_agreement = 0.0;     ///< same state as plain OctoMap, over voxels either knows
  /// Voxel counts by [this map's state][plain OctoMap's state], VoxelState order
  /// (unknown, free, occupied), over the workspace after frame 1.
  std::int64_t octomap_confusion[3][3] = {};
  double regions_ms_median = 0.0;  ///< extraction + clustering + fitting + frontiers
  double regions_cpu_ms_median = 0.0;
  double regions_pcl_ms_median = 0.0;  ///< same with PCL EuclideanClusterExtraction
  int regions = 0;                     ///< after the last frame
  int occluded_voxels = 0;
  int frontiers = 0;
  double classification_accuracy = 0.0;      ///< mean over single-view maps
  double classification_accuracy_min = 0.0;  ///< worst single view
  std::int64_t classified_voxels = 0;        ///< decidable voxels in view, all frames
  std::int64_t ambiguous_voxels = 0;         ///< within half a voxel diagonal of a surface
  double clearance_update_ms = 0.0;          ///< EDT update + frozen copy, after all frames
  double clearance_incremental_ms = 0.0;     ///< same after one more frame (the engine's case)
  double edt_query_ns = 0.0;                 ///< distance + gradient, frozen field
  double observe_region_us = 0.0;  ///< one EKF observation of a region (sd with shadow search)
};

Expected<MappingBenchResult> runMappingBench(const MappingBenchOptions& options);

/// One JSON object (keys as the field names) / an aligned human-readable table.
std::string toJson(const MappingBenchResult& result);
std::string toText(const MappingBenchResult& result);

}  // namespace rfgrasp::mapping::bench
