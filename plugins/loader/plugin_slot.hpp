#pragma once
// A plugin slot (planner or grasp_policy) with hot reload: load a new version from a file, check
// its ABI, configure it, run its self-test, then swap it in atomically. Calls in flight keep
// the instance they acquired (a shared_ptr), so the old version drains on its own and its
// library is unloaded when the last call returns. Any failure keeps the old plugin and says why.
// Every attempt is recorded.

#include <fmt/format.h>

#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "plugins/loader/plugin_library.hpp"

namespace rfgrasp::plugin {

struct SwapRecord {
  std::string slot;
  std::string path;
  std::optional<PluginInfo> from;  ///< what was loaded before (empty for the first load)
  std::optional<PluginInfo> to;    ///< what was loaded (set even when a later step failed)
  bool ok = false;
  std::string stage;       ///< the step that failed: "open", "create", "configure", "self_test"
  std::string message;     ///< why it failed, or "swapped"
  long old_in_flight = 0;  ///< calls still running on the old instance at the swap
  std::chrono::system_clock::time_point at;
};

template <typename Interface>
class PluginSlot {
 public:
  /// `setup` configures a fresh instance (the caller knows the context and parameters).
  using Setup = std::function<Expected<void>(Interface&)>;

  PluginSlot(std::string slot_name, RfgraspPluginKind kind, std::string copy_dir = {})
      : name_(std::move(slot_name)), kind_(kind), copy_dir_(std::move(copy_dir)) {}

  /// Loads `path`, sets it up and self-tests it, then swaps it in. On failure the current
  /// plugin stays and the error names the stage.
  Expected<PluginInfo> load(const std::string& path, const Setup& setup) {
    std::lock_guard reload_lock(reload_mutex_);  // one reload at a time
    SwapRecord rec;
    rec.slot = name_;
    rec.path = path;
    rec.at = std::chrono::system_clock::now();
    rec.from = current();
    auto failWith = [&](const char* stage, const Error& e) -> Expected<PluginInfo> {
      rec.ok = false;
      rec.stage = stage;
      rec.message = e.message;
      record(rec);
      return std::unexpected(Error{
          e.code,
          fmt::format("{} reload failed at {}: {}{}", name_, stage, e.message,
                      rec.from ? "; keeping " + rec.from->name + " " + rec.from->version : "")});
    };
    auto lib = PluginLibrary::open(path, kind_, copy_dir_);
    if (!lib) return failWith("open", lib.error());
    rec.to = (*lib)->info();
    auto inst = create(**lib);
    if (!inst) return failWith("create", inst.error());
    if (setup) {
      if (auto ok = setup(**inst); !ok) return failWith("configure", ok.error());
    }
    if (auto ok = (*inst)->selfTest(); !ok) return failWith("self_test", ok.error());
    {
      std::lock_guard lock(mutex_);
      rec.old_in_flight = instance_ ? instance_.use_count() - 1 : 0;
      instance_ = std::move(*inst);
      info_ = (*lib)->info();
    }
    rec.ok = true;
    rec.message = "swapped";
    record(rec);
    return (*lib)->info();
  }

  /// The current instance for one call; keep it for the call's duration (this is the drain).
  [[nodiscard]] std::shared_ptr<Interface> acquire() const {
    std::lock_guard lock(mutex_);
    return instance_;
  }
  [[nodiscard]] std::optional<PluginInfo> current() const {
    std::lock_guard lock(mutex_);
    return info_;
  }
  [[nodiscard]] std::vector<SwapRecord> history() const {
    std::lock_guard lock(mutex_);
    return history_;
  }
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  Expected<std::shared_ptr<Interface>> create(PluginLibrary& lib) {
    if constexpr (std::is_same_v<Interface, Planner>) {
      return lib.createPlanner();
    } else {
      return lib.createGraspPolicy();
    }
  }
  void record(const SwapRecord& r) {
    std::lock_guard lock(mutex_);
    history_.push_back(r);
  }

  std::string name_;
  RfgraspPluginKind kind_;
  std::string copy_dir_;
  mutable std::mutex mutex_;
  std::mutex reload_mutex_;
  std::shared_ptr<Interface> instance_;
  std::optional<PluginInfo> info_;
  std::vector<SwapRecord> history_;
};

using PlannerSlot = PluginSlot<Planner>;
using GraspPolicySlot = PluginSlot<GraspPolicy>;

}  // namespace rfgrasp::plugin
