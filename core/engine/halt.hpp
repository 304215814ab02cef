#pragma once
// Why a task stops before its end, and the few rules every phase of the engine applies to it.

#include <fmt/format.h>

#include <optional>
#include <string>
#include <string_view>

#include "core/common/error.hpp"
#include "core/engine/task.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::engine {

struct Halt {
  TaskState state = TaskState::kFailed;
  std::string reason;
  bool cell_fault = false;
  /// A protective stop the arm backed out of (Run::backOut): the motion did not get there, and
  /// the task may go on.
  bool contact = false;
};

/// A halt that ends the task whatever phase it is in: a cell fault or a cancel. Any other halt
/// of a motion (out of reach, a contact backed out of) leaves the caller a choice.
[[nodiscard]] inline bool fatal(const Halt& h) {
  return h.cell_fault || h.state == TaskState::kCanceled;
}

/// A halt for a cell fault: what failed, and the device's error.
inline Halt faultHalt(const std::string& what, const Error& e) {
  return Halt{TaskState::kFailed, fmt::format("{}: {}", what, e.message), true};
}

/// A gripper call that failed, or that reports a fault in its state (a real gripper's device
/// fault during the motion), as a halt; nothing when the gripper is fine.
inline std::optional<Halt> gripperHalt(const Expected<hw::GripperState>& s) {
  if (!s) return faultHalt("gripper fault", s.error());
  if (s->fault.active())
    return Halt{TaskState::kFailed, "gripper fault: " + s->fault.message, true};
  return std::nullopt;
}

/// A halt that is not a fault: the task fails for `reason`.
inline Halt failure(std::string reason) { return Halt{TaskState::kFailed, std::move(reason)}; }

/// How a contact's reason starts (Run::backOut).
inline constexpr std::string_view kBackedOut = "the arm met something and backed out: ";

/// A cell fault's or a contact's reason with the motion it happened in ("arm fault during the
/// lift: ...").
inline Halt during(const std::string& motion, Halt h) {
  constexpr std::string_view kArmFault = "arm fault: ";
  if (h.cell_fault && h.reason.starts_with(kArmFault)) {
    h.reason = fmt::format("arm fault during {}: {}", motion, h.reason.substr(kArmFault.size()));
  }
  if (h.contact && h.reason.starts_with(kBackedOut)) {
    h.reason = fmt::format("the arm met something during {} and backed out: {}", motion,
                           h.reason.substr(kBackedOut.size()));
  }
  return h;
}

}  // namespace rfgrasp::engine
