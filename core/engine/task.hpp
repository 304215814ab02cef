#pragma once
// What the engine is asked to do and what it reports: plain values shared by the engine, the
// daemon's task queue and journal, and the API's codecs. No transport, no threads.

#include <array>
#include <atomic>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/common/error.hpp"
#include "core/engine/events.hpp"
#include "core/geometry/pose.hpp"

namespace rfgrasp::engine {

enum class TaskKind {
  kRetrieve,   ///< one tag by EPC into a bin or a place pose
  kSort,       ///< every tag of a class into a bin
  kInventory,  ///< read and localize all tags, no motion
};

/// Phases of a running task (API: task.phase).
enum class Phase { kQueued, kLocalizing, kExploring, kGrasping, kVerifying, kPlacing, kDone };

enum class TaskState { kQueued, kRunning, kSucceeded, kFailed, kCanceled, kInterrupted };

const char* toString(TaskKind kind);
const char* toString(Phase phase);
const char* toString(TaskState state);
std::optional<TaskKind> taskKindFromString(const std::string& s);
std::optional<TaskState> taskStateFromString(const std::string& s);
std::optional<Phase> phaseFromString(const std::string& s);
[[nodiscard]] inline bool isFinal(TaskState s) {
  return s == TaskState::kSucceeded || s == TaskState::kFailed || s == TaskState::kCanceled ||
         s == TaskState::kInterrupted;
}

/// The ranges validate() accepts (and the API states in its 422 answers).
inline constexpr int kMinPriority = -1000;
inline constexpr int kMaxPriority = 1000;
inline constexpr int kMinGraspAttempts = 1;
inline constexpr int kMaxGraspAttempts = 100;

struct TaskSpec {
  TaskKind kind = TaskKind::kRetrieve;
  std::string epc_hex;     ///< retrieve: the tag
  std::string class_name;  ///< sort: the class (from the EPC catalog)
  std::string bin;         ///< retrieve / sort: the place bin's name (empty: the cell's default)
  std::optional<geometry::Vec3> place_p_W;  ///< retrieve: a place position instead of a bin
  int priority = 0;  ///< higher runs first; FIFO within a priority (kMinPriority..kMaxPriority)
  /// Limits (the paper's defaults; kMinGraspAttempts..kMaxGraspAttempts, (0, 100] m).
  int max_grasp_attempts = 10;
  double max_exploration_m = 5.0;
};

/// Checks a spec before it is queued: an error names the field and what it needs.
Expected<void> validate(const TaskSpec& spec);

struct PhaseRecord {
  Phase phase = Phase::kQueued;
  double start_s = 0.0;  ///< seconds since the task started running
  double end_s = 0.0;
};

/// One item a task dealt with (sort reports each).
struct ItemReport {
  std::string epc_hex;
  bool placed = false;
  int grasp_attempts = 0;
  std::string failure_reason;
};

struct InventoryEntry {
  std::string epc_hex;
  std::string class_name;  ///< from the catalog, empty when unknown
  geometry::Vec3 p_W = geometry::Vec3::Zero();
  geometry::Mat3 Sigma_p = geometry::Mat3::Zero();
  int read_count = 0;
  double last_seen_s = 0.0;
};

/// Where the end-effector's path until the target was grasped went (TaskReport::
/// traveled_until_grasp_m), by what the arm was doing; the parts sum to it.
struct TravelBreakdown {
  double exploring_m = 0.0;   ///< RF-visual servoing: the planner's paths
  double grasp_view_m = 0.0;  ///< to a view above the target: before a grasp, back after one
  double grasping_m = 0.0;    ///< a grasp's approach, descent, lift and retreat
  double set_aside_m = 0.0;   ///< what came up that was not the target: aside, or back
  double placing_m = 0.0;     ///< another item of a sort, into its bin
  double home_m = 0.0;        ///< to the home pose
};

/// The parts of a TravelBreakdown and their names (the API's JSON keys).
inline constexpr std::array<std::pair<const char*, double TravelBreakdown::*>, 6> kTravelParts{
    {{"exploring_m", &TravelBreakdown::exploring_m},
     {"grasp_view_m", &TravelBreakdown::grasp_view_m},
     {"grasping_m", &TravelBreakdown::grasping_m},
     {"set_aside_m", &TravelBreakdown::set_aside_m},
     {"placing_m", &TravelBreakdown::placing_m},
     {"home_m", &TravelBreakdown::home_m}}};

struct TaskReport {
  TaskState state = TaskState::kQueued;
  std::string failure_reason;  ///< set when failed, canceled or interrupted
  double traveled_m = 0.0;     ///< end-effector path length while running
  /// End-effector path length until the (first) target was grasped and verified: the paper's
  /// metric. Equal to traveled_m when no target was grasped.
  double traveled_until_grasp_m = 0.0;
  double exploration_m = 0.0;  ///< of which while exploring (servoing)
  TravelBreakdown until_grasp;
  int grasp_attempts = 0;
  int grasp_successes = 0;  ///< grasps that RF verified to hold an item the task wants
  /// Grasps after which the gripper held something: the wanted item, another one set aside, a
  /// box or a cover lifted off the pile (the paper's successful grasps, §VI).
  int grasps_lifted = 0;
  std::vector<PhaseRecord> phases;
  std::vector<ItemReport> items;
  std::vector<InventoryEntry> inventory;
  /// A hardware fault ended the task (arm protective stop, camera without frames, reader
  /// without reads, gripper fault): the cell must go to its fault state until reset.
  std::string cell_fault;
};

/// Receives progress while a task runs (the daemon journals and streams it).
class TaskObserver {
 public:
  virtual ~TaskObserver() = default;
  virtual void onPhase(Phase phase) = 0;
  /// A notable step (events.hpp; eventType() names it).
  virtual void onEvent(const Event& event) = 0;
};

}  // namespace rfgrasp::engine

namespace rfgrasp::engine {

/// Runs one task to its end on the cell; implemented by the mechanical-search engine (and by
/// fakes in tests of the daemon). Blocking; `cancel` becoming true ends the task as kCanceled
/// with the arm stopped safely.
class TaskRunner {
 public:
  virtual ~TaskRunner() = default;
  virtual TaskReport run(const TaskSpec& spec, TaskObserver& observer,
                         const std::atomic<bool>& cancel) = 0;
};

}  // namespace rfgrasp::engine
