#include "core/mapping/bench/mapping_bench.hpp"

#include <fmt/format.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <random>
#include <vector>

#include "core/belief/observation_model.hpp"
#include "core/mapping/testing/synthetic_scene.hpp"

namespace rfgrasp::mapping::bench {

using geometry::Vec3;
using Clock = std::chrono::steady_clock;

namespace {

double cpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// A table with `occluders` large boxes and `objects` small blocks, seeded.
testing::SyntheticScene makeScene(const MappingBenchOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> ux(0.40, 0.95), uy(-0.45, 0.45);
  testing::SyntheticScene scene;
  scene.table_height_m = o.map.table_height_m;
  scene.table_area_W = {{0.25, -0.6, scene.table_height_m}, {1.05, 0.6, scene.table_height_m}};
  const double t = scene.table_height_m;
  for (int i = 0; i < o.occluders; ++i) {
    std::uniform_real_distribution<double> size(0.08, 0.25), height(0.12, 0.30);
    const Vec3 c(ux(rng), uy(rng), 0.0);
    const Vec3 half(0.5 * size(rng), 0.5 * size(rng), 0.0);
    scene.boxes.push_back({Vec3(c.x() - half.x(), c.y() - half.y(), t),
                           Vec3(c.x() + half.x(), c.y() + half.y(), t + height(rng))});
  }
  for (int i = 0; i < o.objects; ++i) {
    std::uniform_real_distribution<double> size(0.03, 0.06);
    const double s = size(rng);
    const Vec3 c(ux(rng), uy(rng), 0.0);
    scene.boxes.push_back(
        {Vec3(c.x() - s / 2, c.y() - s / 2, t), Vec3(c.x() + s / 2, c.y() + s / 2, t + s)});
  }
  return scene;
}

/// Wrist-camera viewpoints around and above the table, about 0.55-0.75 m above it.
std::vector<geometry::Pose> viewpoints(int n, double table_z) {
  const std::vector<Vec3> eyes{{0.25, 0.0, 0.70},   {0.45, -0.35, 0.65}, {0.45, 0.35, 0.65},
                               {0.65, 0.0, 0.75},   {0.85, -0.30, 0.60}, {0.85, 0.30, 0.60},
                               {0.30, -0.20, 0.55}, {0.30, 0.20, 0.55}};
  std::vector<geometry::Pose> out;
  for (int i = 0; i < n; ++i) {
    Vec3 eye = eyes[static_cast<std::size_t>(i) % eyes.size()];
    eye.z() += table_z + 0.02 * (i / static_cast<int>(eyes.size()));
    out.push_back(testing::lookAt(eye, Vec3(0.65, 0.0, table_z + 0.05)));
  }
  return out;
}

octomap::Pointcloud toCloud(const hw::RgbdFrame& f, double max_range) {
  octomap::Pointcloud cloud;
  const auto& in = f.intrinsics;
  cloud.reserve(f.depth_m.size());
  for (int v = 0; v < in.height_px; ++v)
    for (int u = 0; u < in.width_px; ++u) {
      const double d = f.depth_m[static_cast<std::size_t>(v) * in.width_px + u];
      if (!(d >= in.depth_min_m)) continue;
      const Vec3 p_C((u - in.cx_px) / in.fx_px * d, (v - in.cy_px) / in.fy_px * d, d);
      const Vec3 p_W = f.T_W_C * p_C;
      (void)max_range;
      cloud.push_back(static_cast<float>(p_W.x()), static_cast<float>(p_W.y()),
                      static_cast<float>(p_W.z()));
    }
  return cloud;
}

std::unique_ptr<octomap::OcTree> baselineTree(const MapConfig& c) {
  auto tree = std::make_unique<octomap::OcTree>(c.voxel_size_m);
  tree->setProbHit(c.prob_hit);
  tree->setProbMiss(c.prob_miss);
  tree->setClampingThresMin(c.clamp_min);
  tree->setClampingThresMax(c.clamp_max);
  return tree;
}

}  // namespace

Expected<MappingBenchResult> runMappingBench(const MappingBenchOptions& o) {
  if (o.frames < 1 || o.baseline_frames < 0 || o.region_repeats < 1 || o.edt_queries < 1 ||
      o.occluders < 0 || o.objects < 0)
    return fail(ErrorCode::kInvalidArgument,
                "mapping bench: frames, region_repeats and edt_queries must be >= 1 and the "
                "counts >= 0");
  auto created = WorldMap::create(o.map);
  if (!created) return std::unexpected(created.error().withContext("mapping bench"));
  WorldMap map = std::move(*created);

  const testing::SyntheticScene scene = makeScene(o);
  const auto poses = viewpoints(o.frames, o.map.table_height_m);
  std::vector<hw::RgbdFrame> frames;
  for (int i = 0; i < o.frames; ++i)
    frames.push_back(testing::renderDepth(scene, o.camera, poses[i], o.noise_sigma_m,
                                          o.seed * 1000 + static_cast<std::uint64_t>(i)));
  const double max_range = std::min(o.map.max_range_m, o.camera.depth_max_m);
  // A tag behind the first occluder, as the engine would ask for region 1.
  const Vec3 tag = scene.boxes.empty()
                       ? Vec3(0.65, 0.0, o.map.table_height_m + 0.02)
                       : Vec3(0.5 * (scene.boxes[0].min.x() + scene.boxes[0].max.x()),
                              scene.boxes[0].max.y() + 0.03, o.map.table_height_m + 0.02);

  MappingBenchResult r;
  r.frames = o.frames;
  r.pixels_per_frame = o.camera.width_px * o.camera.height_px;

  // Integration (sequence) and region extraction after each frame.
  std::vector<double> integrate_ms, integrate_cpu, regions_ms, regions_cpu, regions_pcl;
  RegionSet last;
  RegionOptions pcl;
  pcl.method = ClusterMethod::kPclEuclidean;
  for (const auto& f : frames) {
    const auto t0 = Clock::now();
    const double c0 = cpuMs();
    auto stats = map.integrate(f);
    integrate_cpu.push_back(cpuMs() - c0);
    integrate_ms.push_back(msSince(t0));
    if (!stats) return std::unexpected(stats.error().withContext("mapping bench"));
    for (int k = 0; k < o.region_repeats; ++k) {
      const auto t1 = Clock::now();
      const double c1 = cpuMs();
      last = map.extractRegions({}, tag, geometry::Mat3::Identity() * 1e-4);
      regions_cpu.push_back(cpuMs() - c1);
      regions_ms.push_back(msSince(t1));
    }
    const auto t2 = Clock::now();
    (void)map.extractRegions(pcl, tag, geometry::Mat3::Identity() * 1e-4);
    regions_pcl.push_back(msSince(t2));
  }
  r.integrate_ms_median = median(integrate_ms);
  r.integrate_cpu_ms_median = median(integrate_cpu);
  r.integrate_ms_max = *std::max_element(integrate_ms.begin(), integrate_ms.end());
  r.regions_ms_median = median(regions_ms);
  r.regions_cpu_ms_median = median(regions_cpu);
  r.regions_pcl_ms_median = median(regions_pcl);
  r.regions = static_cast<int>(last.regions.size());
  r.occluded_voxels = last.occluded_voxels;
  r.frontiers = static_cast<int>(last.frontiers_W.size());

  // Baselines: plain OctoMap on the same frames, accumulating in one tree like the map.
  {
    std::vector<double> plain_ms, disc_ms, plain_cpu;
    auto plain = baselineTree(o.map), disc = baselineTree(o.map);
    for (int i = 0; i < std::min(o.baseline_frames, o.frames); ++i) {
      const auto cloud = toCloud(frames[i], max_range);
      const Vec3 e = poses[i].translation();
      const octomap::point3d origin(e.x(), e.y(), e.z());
      auto t0 = Clock::now();
      const double c0 = cpuMs();
      plain->insertPointCloud(cloud, origin, max_range, false, false);
      plain_cpu.push_back(cpuMs() - c0);
      plain_ms.push_back(msSince(t0));
      t0 = Clock::now();
      disc->insertPointCloud(cloud, origin, max_range, false, true);
      disc_ms.push_back(msSince(t0));
    }
    r.baseline_plain_ms_median = median(plain_ms);
    r.baseline_discretize_ms_median = median(disc_ms);
    r.baseline_plain_cpu_ms_median = median(plain_cpu);
    if (r.integrate_cpu_ms_median > 0.0)
      r.cpu_speedup_vs_plain = r.baseline_plain_cpu_ms_median / r.integrate_cpu_ms_median;
    if (r.integrate_ms_median > 0.0) {
      r.speedup_vs_plain = r.baseline_plain_ms_median / r.integrate_ms_median;
      r.speedup_vs_discretize = r.baseline_discretize_ms_median / r.integrate_ms_median;
    }
    // Agreement with plain OctoMap after the first frame, over workspace voxels either knows.
    if (o.baseline_frames > 0) {
      auto one = WorldMap::create(o.map);
      auto ref = baselineTree(o.map);
      (void)one->integrate(frames[0]);
      const Vec3 e = poses[0].translation();
      ref->insertPointCloud(toCloud(frames[0], max_range), octomap::point3d(e.x(), e.y(), e.z()),
                            max_range, false, false);
      const GridInfo& g = one->grid();
      std::int64_t either = 0, same = 0;
      for (int k = 0; k < g.size.z(); ++k)
        for (int j = 0; j < g.size.y(); ++j)
          for (int i = 0; i < g.size.x(); ++i) {
            const Vec3 c = g.center(i, j, k);
            if (!o.map.workspace_W.contains(c)) continue;
            const VoxelState s = one->state(c);
            const octomap::OcTreeNode* n = ref->search(c.x(), c.y(), c.z());
            const VoxelState t = n == nullptr             ? VoxelState::kUnknown
                                 : ref->isNodeOccupied(n) ? VoxelState::kOccupied
                                                          : VoxelState::kFree;
            ++r.octomap_confusion[static_cast<int>(s)][static_cast<int>(t)];
            if (s == VoxelState::kUnknown && t == VoxelState::kUnknown) continue;
            ++either;
            same += s == t;
          }
      r.octomap_agreement = either == 0 ? 0.0 : static_cast<double>(same) / either;
    }
  }

  // Classification: each frame alone into a fresh map, against the analytic ground truth.
  {
    double sum = 0.0, worst = 1.0;
    for (int f = 0; f < o.frames; ++f) {
      auto single = WorldMap::create(o.map);
      if (auto s = single->integrate(frames[f]); !s)
        return std::unexpected(s.error().withContext("mapping bench"));
      const GridInfo& g = single->grid();
      std::int64_t decided = 0, correct = 0;
      for (int k = 0; k < g.size.z(); ++k)
        for (int j = 0; j < g.size.y(); ++j)
          for (int i = 0; i < g.size.x(); ++i) {
            const Vec3 c = g.center(i, j, k);
            if (!o.map.workspace_W.contains(c)) continue;
            const auto truth =
                testing::truthInView(scene, o.camera, poses[f], max_range, c, g.voxel_size_m);
            const VoxelState s = single->state(c);
            switch (truth) {
              case testing::TruthClass::kFree:
                ++decided;
                correct += s == VoxelState::kFree;
                break;
              case testing::TruthClass::kOccupied:
                ++decided;
                correct += s == VoxelState::kOccupied;
                break;
              case testing::TruthClass::kOccluded:
                ++decided;
                correct += s == VoxelState::kUnknown;
                break;
              case testing::TruthClass::kAmbiguous:
                ++r.ambiguous_voxels;
                break;
              case testing::TruthClass::kOutsideView:
                break;
            }
          }
      const double acc = decided == 0 ? 0.0 : static_cast<double>(correct) / decided;
      r.classified_voxels += decided;
      sum += acc;
      worst = std::min(worst, acc);
    }
    r.classification_accuracy = sum / o.frames;
    r.classification_accuracy_min = worst;
  }

  // Distance field: update + frozen copy, then queries with gradients.
  {
    const auto t0 = Clock::now();
    auto clearance = map.clearance();
    r.clearance_update_ms = msSince(t0);
    // The engine's case: one more frame from a new viewpoint, then a snapshot.
    const geometry::Pose extra = testing::lookAt(Vec3(0.55, 0.12, o.map.table_height_m + 0.68),
                                                 Vec3(0.70, -0.05, o.map.table_height_m));
    if (auto s = map.integrate(
            testing::renderDepth(scene, o.camera, extra, o.noise_sigma_m, o.seed * 1000 + 999));
        !s)
      return std::unexpected(s.error().withContext("mapping bench"));
    const auto t2 = Clock::now();
    clearance = map.clearance();
    r.clearance_incremental_ms = msSince(t2);
    std::mt19937_64 rng(o.seed + 7);
    const auto& ws = o.map.workspace_W;
    std::uniform_real_distribution<double> ux(ws.min.x(), ws.max.x()), uy(ws.min.y(), ws.max.y()),
        uz(ws.min.z(), ws.max.z() + 0.3);
    std::vector<Vec3> pts(4096);
    for (auto& p : pts) p = Vec3(ux(rng), uy(rng), uz(rng));
    double sink = 0.0;
    Vec3 g;
    const auto t1 = Clock::now();
    for (int i = 0; i < o.edt_queries; ++i) {
      sink += clearance->distance(pts[static_cast<std::size_t>(i) & 4095], &g);
      sink += g.x();
    }
    r.edt_query_ns =
        std::chrono::duration<double, std::nano>(Clock::now() - t1).count() / o.edt_queries;
    if (sink == -1.0) r.edt_query_ns += 0.0;  // keeps the loop observable
  }

  // The planner's inner call: observing every region from each viewpoint (occlusion query).
  {
    const auto occlusion = map.occlusion();
    const auto frustum = belief::Frustum::fromIntrinsics(o.camera, max_range);
    if (!frustum) return std::unexpected(frustum.error().withContext("mapping bench"));
    const belief::ObservationModel model;
    const auto regions = map.extractRegions({}, tag, geometry::Mat3::Identity() * 1e-4).regions;
    double sink = 0.0;
    int calls = 0;
    const auto t0 = Clock::now();
    for (int rep = 0; rep < 20; ++rep)
      for (const auto& pose : poses)
        for (const auto& region : regions) {
          sink += belief::observeRegion(region, pose, *frustum, model, occlusion.get()).delta;
          ++calls;
        }
    r.observe_region_us =
        calls == 0 ? 0.0
                   : std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / calls;
    if (sink == -1.0) r.observe_region_us += 0.0;
  }
  return r;
}

std::string toJson(const MappingBenchResult& r) {
  return fmt::format(
      "{{\"frames\": {}, \"pixels_per_frame\": {}, \"integrate_ms_median\": {:.3f}, "
      "\"integrate_ms_max\": {:.3f}, \"integrate_cpu_ms_median\": {:.3f}, "
      "\"baseline_plain_ms_median\": {:.3f}, \"baseline_plain_cpu_ms_median\": {:.3f}, "
      "\"baseline_discretize_ms_median\": {:.3f}, \"speedup_vs_plain\": {:.2f}, "
      "\"speedup_vs_discretize\": {:.2f}, \"cpu_speedup_vs_plain\": {:.2f}, "
      "\"octomap_agreement\": {:.4f}, \"regions_ms_median\": {:.3f}, "
      "\"regions_cpu_ms_median\": {:.3f}, \"regions_pcl_ms_median\": {:.3f}, "
      "\"regions\": {}, \"occluded_voxels\": {}, "
      "\"frontiers\": {}, \"classification_accuracy\": {:.4f}, "
      "\"classification_accuracy_min\": {:.4f}, \"classified_voxels\": {}, "
      "\"ambiguous_voxels\": {}, \"clearance_update_ms\": {:.3f}, "
      "\"clearance_incremental_ms\": {:.3f}, \"edt_query_ns\": {:.1f}, "
      "\"observe_region_us\": {:.2f}}}",
      r.frames, r.pixels_per_frame, r.integrate_ms_median, r.integrate_ms_max,
      r.integrate_cpu_ms_median, r.baseline_plain_ms_median, r.baseline_plain_cpu_ms_median,
      r.baseline_discretize_ms_median, r.speedup_vs_plain, r.speedup_vs_discretize,
      r.cpu_speedup_vs_plain, r.octomap_agreement, r.regions_ms_median, r.regions_cpu_ms_median,
      r.regions_pcl_ms_median, r.regions, r.occluded_voxels, r.frontiers, r.classification_accuracy,
      r.classification_accuracy_min, r.classified_voxels, r.ambiguous_voxels, r.clearance_update_ms,
      r.clearance_incremental_ms, r.edt_query_ns, r.observe_region_us);
}

std::string toText(const MappingBenchResult& r) {
  std::string s;
  auto line = [&](const char* name, const std::string& value, const char* note) {
    s += fmt::format("{:<32} {:>12}  {}\n", name, value, note);
  };
  line("frames", fmt::format("{}", r.frames), "640x480 unless configured");
  line("integrate_ms_median", fmt::format("{:.2f}", r.integrate_ms_median), "target <= 50");
  line("integrate_ms_max", fmt::format("{:.2f}", r.integrate_ms_max), "first frame allocates");
  line("integrate_cpu_ms_median", fmt::format("{:.2f}", r.integrate_cpu_ms_median),
       "thread CPU time");
  line("baseline_plain_ms_median", fmt::format("{:.2f}", r.baseline_plain_ms_median),
       "OctoMap insertPointCloud, same frames");
  line("baseline_discretize_ms_median", fmt::format("{:.2f}", r.baseline_discretize_ms_median),
       "same, discretize=true");
  line("baseline_plain_cpu_ms_median", fmt::format("{:.2f}", r.baseline_plain_cpu_ms_median),
       "thread CPU time");
  line("speedup_vs_plain", fmt::format("{:.1f}x", r.speedup_vs_plain), "");
  line("cpu_speedup_vs_plain", fmt::format("{:.1f}x", r.cpu_speedup_vs_plain), "");
  line("speedup_vs_discretize", fmt::format("{:.1f}x", r.speedup_vs_discretize), "");
  line("octomap_agreement", fmt::format("{:.4f}", r.octomap_agreement),
       "same state as plain OctoMap (frame 1, workspace)");
  const auto& c = r.octomap_confusion;
  line("  ours free / octomap unknown", fmt::format("{}", c[1][0]), "");
  line("  ours unknown / octomap free", fmt::format("{}", c[0][1]), "");
  line("  ours free / octomap occupied", fmt::format("{}", c[1][2]), "");
  line("  ours occupied / octomap free", fmt::format("{}", c[2][1]), "");
  line("  ours occ / octomap unknown", fmt::format("{}", c[2][0]), "");
  line("  ours unknown / octomap occ", fmt::format("{}", c[0][2]), "");
  line("regions_ms_median", fmt::format("{:.2f}", r.regions_ms_median), "target <= 50");
  line("regions_cpu_ms_median", fmt::format("{:.2f}", r.regions_cpu_ms_median), "thread CPU time");
  line("regions_pcl_ms_median", fmt::format("{:.2f}", r.regions_pcl_ms_median),
       "same with PCL EuclideanClusterExtraction");
  line("regions / occluded voxels", fmt::format("{} / {}", r.regions, r.occluded_voxels), "");
  line("frontiers", fmt::format("{}", r.frontiers), "");
  line("classification_accuracy", fmt::format("{:.4f}", r.classification_accuracy),
       "target >= 0.95 (mean of single views)");
  line("classification_accuracy_min", fmt::format("{:.4f}", r.classification_accuracy_min), "");
  line("classified / ambiguous voxels",
       fmt::format("{} / {}", r.classified_voxels, r.ambiguous_voxels), "");
  line("clearance_update_ms", fmt::format("{:.2f}", r.clearance_update_ms),
       "EDT update + frozen copy");
  line("clearance_incremental_ms", fmt::format("{:.2f}", r.clearance_incremental_ms),
       "after one more frame");
  line("edt_query_ns", fmt::format("{:.1f}", r.edt_query_ns), "distance + gradient");
  line("observe_region_us", fmt::format("{:.2f}", r.observe_region_us),
       "EKF step incl. shadow search");
  return s;
}

}  // namespace rfgrasp::mapping::bench
