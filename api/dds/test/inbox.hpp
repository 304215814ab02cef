#pragma once
// Test helper: collects what a DDS callback delivers (from Fast DDS's threads) and lets the
// test wait, bounded, until what it expects has arrived.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

namespace rfgrasp::api::dds::testing {

template <typename T>
class Inbox {
 public:
  /// The callback to hand to the subscriber.
  std::function<void(const T&)> sink() {
    return [this](const T& v) {
      {
        std::lock_guard lock(mutex_);
        items_.push_back(v);
      }
      cv_.notify_all();
    };
  }
  /// The first item matching `pred`, waiting up to `timeout_s` for it.
  std::optional<T> waitFor(const std::function<bool(const T&)>& pred, double timeout_s = 10.0) {
    std::unique_lock lock(mutex_);
    std::optional<T> found;
    cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] {
      for (const auto& v : items_) {
        if (pred(v)) {
          found = v;
          return true;
        }
      }
      return false;
    });
    return found;
  }
  /// Waits until at least `n` items match `pred`; returns those that matched.
  std::vector<T> waitForCount(const std::function<bool(const T&)>& pred, std::size_t n,
                              double timeout_s = 10.0) {
    std::unique_lock lock(mutex_);
    std::vector<T> matched;
    cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] {
      matched.clear();
      for (const auto& v : items_) {
        if (pred(v)) matched.push_back(v);
      }
      return matched.size() >= n;
    });
    return matched;
  }
  std::vector<T> items() {
    std::lock_guard lock(mutex_);
    return items_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> items_;
};

}  // namespace rfgrasp::api::dds::testing
