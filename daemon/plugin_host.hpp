#pragma once
// The daemon's plugin host: the planner and grasp_policy slots, loaded from the cell config at
// start, hot-reloaded by API call or when a new build of a slot's file appears in the plugin
// folder (inotify: the file is written and closed, or moved in). Each reload follows the slot's
// sequence (ABI check -> configure -> self-test -> atomic swap -> drain -> unload); a failure
// keeps the old plugin. Every attempt is recorded through `on_swap`. A reload by API loads only
// from the plugin folder (resolve()): the daemon runs no library from anywhere else.

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/config/cell_config.hpp"
#include "daemon/task_service.hpp"
#include "plugins/loader/guarded_plugin.hpp"
#include "plugins/loader/plugin_slot.hpp"

namespace rfgrasp::daemon {

struct PluginHostOptions {
  std::string plugin_dir;
  std::string planner_name, planner_params_yaml = "{}";
  std::string grasp_name, grasp_params_yaml = "{}";
  std::string grasp_data_dir;  ///< where grasp policies find their weights
  std::string copy_dir;        ///< private copies of loaded plugins
  double step_duration_s = 0.5;
  double call_budget_s = 30.0;  ///< per plan() / decide() call (plugin::GuardedPlanner)
  std::uint64_t seed = 1;
};

/// The host's options from a cell config's plugins section; `copy_dir` holds private copies.
PluginHostOptions pluginHostOptions(const config::CellConfig& cfg, const std::string& copy_dir);

class PluginHost final : public PluginControl {
 public:
  PluginHost(std::shared_ptr<const robot::RobotModel> robot, PluginHostOptions options,
             std::function<void(const plugin::SwapRecord&)> on_swap);
  ~PluginHost() override;

  /// Loads both slots from the configured files; errors say which slot and why.
  Expected<void> loadConfigured();
  /// Watches the plugin folder for new builds of the slots' files.
  Expected<void> startWatching(
      std::function<void(const std::string& slot, const Expected<api::PluginStatus>&)> on_reload);
  void stopWatching();

  std::vector<api::PluginStatus> status() override;
  Expected<api::PluginStatus> reload(const std::string& slot, const std::string& path) override;
  [[nodiscard]] bool ready() const override;

  /// The slots' current instances behind the call guard (null while a slot is empty).
  std::shared_ptr<plugin::Planner> planner() const;
  std::shared_ptr<plugin::GraspPolicy> graspPolicy() const;
  [[nodiscard]] std::string fileFor(const std::string& slot) const;
  /// A reload's file: a name in the plugin folder, or a path that lies in it once symlinks are
  /// followed; anything else is kRejected before the file is touched.
  [[nodiscard]] Expected<std::string> resolve(const std::string& requested) const;

 private:
  std::shared_ptr<const robot::RobotModel> robot_;
  PluginHostOptions options_;
  std::function<void(const plugin::SwapRecord&)> on_swap_;
  plugin::PlannerSlot planner_;
  plugin::GraspPolicySlot grasp_;
  std::shared_ptr<plugin::SlotHealth> planner_health_, grasp_health_;
  std::thread watcher_;
  std::atomic<bool> watching_{false};
  int inotify_fd_ = -1;
};

}  // namespace rfgrasp::daemon
