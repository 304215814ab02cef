#pragma once
// Seeded scenario generator for the paper's settings (§VI-VII): M = 0..5 large occluders with
// N objects and a tagged target partly or not at all in sight from the first view of its
// region, plus the generalized tasks (a pile under a soft cover; two boxes and a cover; three
// targets of one class across piles to sort into a bin). Deterministic per seed (std::mt19937_64).
//
// Objects are dropped onto the table or onto each other by their bounds, so that nothing
// interpenetrates at generation; a physics engine settles them later.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"
#include "sim/scene/scene.hpp"

namespace rfgrasp::sim {

enum class ScenarioKind {
  kOcclusion,  ///< M occluders, N objects, one target (paper Table I)
  kCover,      ///< the target and 20+ distractors under a soft cover (§VII-B scenario 1)
  kTwoBoxes,   ///< two open boxes of 5 items each, the target in one, under a cover (scenario 2)
  kSort,       ///< three tagged targets of one class (same GTIN) across piles, one bin (scenario 3)
};
const char* toString(ScenarioKind kind);
std::optional<ScenarioKind> scenarioKindFromString(const std::string& name);

enum class TargetOcclusion {
  kPartial,  ///< some of the target is in sight (the baseline can compete)
  kFull,     ///< none of it is
};

/// Which region of a kOcclusion scene holds the target.
enum class TargetRegion {
  kInView,       ///< the one the initial camera looks at
  kAnyOccluded,  ///< any of the M occluded regions, drawn per seed (the paper's Table I: the
                 ///< camera first sees one or more of them; the rest are found by exploring)
};

/// A disc of the table that nothing may cover (a cell's set-aside place, kept clear by its
/// layout), world x, y and radius in metres.
struct ClearArea {
  double x_m = 0.0;
  double y_m = 0.0;
  double radius_m = 0.0;
};

/// Returns T_W_C (optical frame) for a joint state; robot::RobotModel::cameraPose fits.
using CameraPoseFn = std::function<Pose(const JointVector&)>;

struct GeneratorOptions {
  ScenarioKind kind = ScenarioKind::kOcclusion;
  int num_occluders = 1;  ///< M, for kOcclusion (0..5) and kSort (0..2)
  /// N, all objects including the target(s); 0 takes the kind's default (kOcclusion: the
  /// paper's N for M; kCover: 23; kTwoBoxes: 10; kSort: 12).
  int num_objects = 0;
  /// How much of the target is hidden, judged from the first view of its region: the initial
  /// camera for the region in view, else that camera moved over the region.
  TargetOcclusion occlusion = TargetOcclusion::kPartial;
  TargetRegion target_region = TargetRegion::kInView;
  std::uint64_t seed = 1;
  JointVector initial_q;  ///< defaults to defaultInitialQ()
  /// Random offset of the base joint per seed, uniform in +-jitter (the paper varies the
  /// initial pose across trials).
  double initial_q_jitter_rad = 0.08;
  CameraPoseFn camera_pose;         ///< empty: nominalCameraPose
  hw::CameraIntrinsics intrinsics;  ///< of the wrist camera (D415 default)
  int max_attempts = 2000;          ///< layouts tried before giving up (each takes well under 1 ms)
  /// Some bins and walls are metal, which blocks UHF reads (a target inside one cannot be
  /// localized at all). false: plastic instead, RF-transparent like the paper's cardboard boxes.
  bool metal_occluders = true;
  /// No occluder, bin or object covers any of these.
  std::vector<ClearArea> keep_clear;
  /// Whether the arm can pick an item whose top is at p_W (world) in `scene`, the layout as
  /// generated so far (its occluders and bins placed): a kOcclusion target is put only where it
  /// holds (the paper's targets are ones its arm can pick). Empty: anywhere.
  std::function<bool(const Vec3& p_W, const Scene& scene)> reachable;

  GeneratorOptions();
};

/// The paper's Table I pairs M:N = 0:5, 1:1, 2:5, 3:10, 4:13, 5:15; N for M (0..5).
int paperObjectCount(int num_occluders);

/// Generates a scene; kInvalidArgument for impossible options (M outside 0..5, N too small for
/// the kind, a camera that does not look at the table), kInternal when no layout satisfied the
/// occlusion requirement within max_attempts.
Expected<Scene> generateScenario(const GeneratorOptions& options);

/// An SGTIN-96 EPC (GS1 Tag Data Standard) as 24 hex digits, for a 7-digit company prefix
/// (partition 5): header 0x30, filter, partition, company prefix (24 bits), indicator + item
/// reference (20 bits, at most 6 digits), serial (38 bits).
std::string sgtin96EpcHex(std::uint32_t company_prefix, std::uint32_t item_reference,
                          std::uint64_t serial, int filter = 1);

}  // namespace rfgrasp::sim
