#pragma once
// Time for code that must run against fake time in tests: a monotonic clock in seconds, passed
// in where it is needed (the engine's phase records), never read from a global.

#include <chrono>
#include <functional>

namespace rfgrasp {

/// Seconds on a monotonic clock; only differences mean anything.
using Clock = std::function<double()>;

/// The process's steady clock.
inline Clock steadyClock() {
  return [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
}

}  // namespace rfgrasp
