#include "core/engine/task.hpp"

#include <fmt/format.h>

#include <array>
#include <regex>

namespace rfgrasp::engine {

namespace {
constexpr std::array<const char*, 3> kKinds = {"retrieve", "sort", "inventory"};
constexpr std::array<const char*, 7> kPhases = {"queued",    "localizing", "exploring", "grasping",
                                                "verifying", "placing",    "done"};
constexpr std::array<const char*, 6> kStates = {"queued", "running",  "succeeded",
                                                "failed", "canceled", "interrupted"};
template <typename E, std::size_t N>
std::optional<E> fromString(const std::array<const char*, N>& names, const std::string& s) {
  for (std::size_t i = 0; i < N; ++i) {
    if (s == names[i]) return static_cast<E>(i);
  }
  return std::nullopt;
}
}  // namespace

const char* toString(TaskKind kind) { return kKinds[static_cast<int>(kind)]; }
const char* toString(Phase phase) { return kPhases[static_cast<int>(phase)]; }
const char* toString(TaskState state) { return kStates[static_cast<int>(state)]; }
std::optional<TaskKind> taskKindFromString(const std::string& s) {
  return fromString<TaskKind>(kKinds, s);
}
std::optional<TaskState> taskStateFromString(const std::string& s) {
  return fromString<TaskState>(kStates, s);
}
std::optional<Phase> phaseFromString(const std::string& s) { return fromString<Phase>(kPhases, s); }

Expected<void> validate(const TaskSpec& spec) {
  static const std::regex kHex("^[0-9A-Fa-f]{24}$");
  switch (spec.kind) {
    case TaskKind::kRetrieve:
      if (spec.epc_hex.empty()) {
        return fail(ErrorCode::kInvalidArgument, "epc: a retrieve task needs the tag's EPC");
      }
      // The length first: a value of any size is refused without running the matcher over it
      // (std::regex recurses per character) or echoing all of it.
      if (spec.epc_hex.size() != 24 || !std::regex_match(spec.epc_hex, kHex)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("epc: expected 24 hexadecimal digits (a 96-bit EPC), got '{}'",
                                spec.epc_hex.size() > 40 ? spec.epc_hex.substr(0, 40) + "..."
                                                         : spec.epc_hex));
      }
      if (!spec.bin.empty() && spec.place_p_W) {
        return fail(ErrorCode::kInvalidArgument, "bin, place_position: give one of them, not both");
      }
      break;
    case TaskKind::kSort:
      if (spec.class_name.empty()) {
        return fail(ErrorCode::kInvalidArgument, "class: a sort task needs the item class");
      }
      if (spec.place_p_W) {
        return fail(ErrorCode::kInvalidArgument, "place_position: a sort task places into a bin");
      }
      break;
    case TaskKind::kInventory:
      if (!spec.epc_hex.empty() || !spec.class_name.empty() || !spec.bin.empty()) {
        return fail(ErrorCode::kInvalidArgument,
                    "an inventory task takes no epc, class or bin (it reads every tag)");
      }
      break;
  }
  if (spec.priority < kMinPriority || spec.priority > kMaxPriority) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("priority: expected an integer in [{}, {}], got {}", kMinPriority,
                            kMaxPriority, spec.priority));
  }
  if (spec.max_grasp_attempts < kMinGraspAttempts || spec.max_grasp_attempts > kMaxGraspAttempts) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("max_grasp_attempts: expected an integer in [{}, {}], got {}",
                            kMinGraspAttempts, kMaxGraspAttempts, spec.max_grasp_attempts));
  }
  if (!(spec.max_exploration_m > 0.0 && spec.max_exploration_m <= 100.0)) {
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("max_exploration_m: expected (0, 100] m, got {}", spec.max_exploration_m));
  }
  return {};
}

}  // namespace rfgrasp::engine
