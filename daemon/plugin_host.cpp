#include "daemon/plugin_host.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <tuple>

namespace rfgrasp::daemon {

PluginHostOptions pluginHostOptions(const config::CellConfig& cfg, const std::string& copy_dir) {
  PluginHostOptions po;
  po.plugin_dir = cfg.plugins.dir;
  po.planner_name = cfg.plugins.planner.name;
  po.planner_params_yaml = cfg.plugins.planner.params_yaml;
  po.grasp_name = cfg.plugins.grasp_policy.name;
  po.grasp_params_yaml = cfg.plugins.grasp_policy.params_yaml;
  po.grasp_data_dir = cfg.plugins.data_dir;
  po.copy_dir = copy_dir;
  po.seed = cfg.sim_seed;
  po.call_budget_s = cfg.plugins.call_budget_s;
  return po;
}

PluginHost::PluginHost(std::shared_ptr<const robot::RobotModel> robot, PluginHostOptions options,
                       std::function<void(const plugin::SwapRecord&)> on_swap)
    : robot_(std::move(robot)),
      options_(std::move(options)),
      on_swap_(std::move(on_swap)),
      planner_("planner", RFGRASP_PLUGIN_PLANNER, options_.copy_dir),
      grasp_("grasp_policy", RFGRASP_PLUGIN_GRASP_POLICY, options_.copy_dir),
      planner_health_(std::make_shared<plugin::SlotHealth>("planner")),
      grasp_health_(std::make_shared<plugin::SlotHealth>("grasp_policy")) {}

std::shared_ptr<plugin::Planner> PluginHost::planner() const {
  auto p = planner_.acquire();
  if (!p) return nullptr;
  return std::make_shared<plugin::GuardedPlanner>(std::move(p), options_.call_budget_s,
                                                  planner_health_);
}

std::shared_ptr<plugin::GraspPolicy> PluginHost::graspPolicy() const {
  auto g = grasp_.acquire();
  if (!g) return nullptr;
  return std::make_shared<plugin::GuardedGraspPolicy>(std::move(g), options_.call_budget_s,
                                                      grasp_health_);
}

PluginHost::~PluginHost() { stopWatching(); }

std::string PluginHost::fileFor(const std::string& slot) const {
  const std::string& name = slot == "planner" ? options_.planner_name : options_.grasp_name;
  return (std::filesystem::path(options_.plugin_dir) / ("lib" + name + ".so")).string();
}

Expected<void> PluginHost::loadConfigured() {
  for (const char* slot : {"planner", "grasp_policy"}) {
    auto r = reload(slot, "");
    if (!r) return std::unexpected(r.error());
    spdlog::info("plugin slot {}: {} {} ({})", slot, r->name, r->version, r->path);
  }
  return {};
}

Expected<std::string> PluginHost::resolve(const std::string& requested) const {
  namespace fs = std::filesystem;
  auto refused = [&] {
    // The same words whatever the reason, and nothing read but the plugin folder's own path
    // (a caller learns nothing of files elsewhere).
    return fail(ErrorCode::kRejected,
                fmt::format("path: plugins load only from the plugin folder '{}'; give the name "
                            "of a file in it",
                            options_.plugin_dir));
  };
  if (options_.plugin_dir.empty() || requested.empty() || requested.size() > 4096 ||
      requested.find('\0') != std::string::npos) {
    return refused();
  }
  std::error_code ec;
  const fs::path dir = fs::canonical(options_.plugin_dir, ec);
  if (ec) return refused();
  const fs::path asked(requested);
  if (!asked.is_absolute() && requested.find('/') != std::string::npos) return refused();
  const fs::path joined = asked.is_absolute() ? asked : dir / asked;
  // Only a path whose lexical form already lies in the folder is resolved on disk at all.
  const fs::path lexical = joined.lexically_normal();
  if (!lexical.has_filename() || lexical.filename() == "." || lexical.filename() == "..") {
    return refused();
  }
  // A file directly in the folder (the filename was checked above).
  auto inside = [&](const fs::path& p) { return p.parent_path() == dir; };
  if (!inside(lexical)) return refused();
  // Symlinks are followed: the file they name must lie in the folder too.
  const fs::path real = fs::weakly_canonical(lexical, ec);
  if (ec || !inside(real)) return refused();
  return lexical.string();
}

Expected<api::PluginStatus> PluginHost::reload(const std::string& slot, const std::string& path) {
  if (slot != "planner" && slot != "grasp_policy") {
    return fail(ErrorCode::kNotFound,
                fmt::format("no plugin slot '{}'; the slots are planner and grasp_policy", slot));
  }
  std::string file = fileFor(slot);
  if (!path.empty()) {
    auto resolved = resolve(path);
    if (!resolved) return std::unexpected(resolved.error());
    file = *resolved;
  }
  auto toStatus = [&](const plugin::PluginInfo& info) {
    return api::PluginStatus{slot, info.name, info.version, info.build_id, info.source_path,
                             true, ""};
  };
  auto record = [&](const auto& slot_ref) {
    const auto h = slot_ref.history();
    if (!h.empty() && on_swap_) on_swap_(h.back());
  };
  if (slot == "planner") {
    plugin::PlannerContext ctx{robot_, options_.step_duration_s, options_.seed};
    auto r = planner_.load(
        file, [&](plugin::Planner& p) { return p.configure(ctx, options_.planner_params_yaml); });
    record(planner_);
    if (!r) return std::unexpected(r.error());
    planner_health_->clear();  // a fresh instance: what hung is no longer called
    return toStatus(*r);
  }
  plugin::GraspContext ctx{robot_, options_.grasp_data_dir, options_.seed};  // grasp_policy
  auto r = grasp_.load(
      file, [&](plugin::GraspPolicy& p) { return p.configure(ctx, options_.grasp_params_yaml); });
  record(grasp_);
  if (!r) return std::unexpected(r.error());
  grasp_health_->clear();
  return toStatus(*r);
}

std::vector<api::PluginStatus> PluginHost::status() {
  std::vector<api::PluginStatus> out;
  for (const auto& [slot, info, health] :
       {std::tuple{std::string("planner"), planner_.current(), planner_health_.get()},
        std::tuple{std::string("grasp_policy"), grasp_.current(), grasp_health_.get()}}) {
    api::PluginStatus s;
    s.slot = slot;
    s.problem = health->problem().value_or("");
    s.loaded = info.has_value();
    if (info) {
      s.name = info->name;
      s.version = info->version;
      s.build_id = info->build_id;
      s.path = info->source_path;
    } else {
      s.path = fileFor(slot);
    }
    out.push_back(s);
  }
  return out;
}

bool PluginHost::ready() const {
  return planner_.current().has_value() && grasp_.current().has_value() &&
         !planner_health_->problem() && !grasp_health_->problem();
}

Expected<void> PluginHost::startWatching(
    std::function<void(const std::string&, const Expected<api::PluginStatus>&)> on_reload) {
  inotify_fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (inotify_fd_ < 0) return fail(ErrorCode::kIo, "inotify_init1 failed");
  if (inotify_add_watch(inotify_fd_, options_.plugin_dir.c_str(), IN_CLOSE_WRITE | IN_MOVED_TO) <
      0) {
    ::close(inotify_fd_);
    inotify_fd_ = -1;
    return fail(ErrorCode::kNotFound,
                fmt::format("cannot watch plugin folder '{}'", options_.plugin_dir));
  }
  watching_ = true;
  watcher_ = std::thread([this, on_reload = std::move(on_reload)] {
    alignas(inotify_event) char buf[4096];
    while (watching_) {
      pollfd p{inotify_fd_, POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      const ssize_t n = ::read(inotify_fd_, buf, sizeof(buf));
      std::set<std::string> changed;
      for (ssize_t off = 0; off < n;) {
        const auto* ev = reinterpret_cast<const inotify_event*>(buf + off);
        if (ev->len > 0) changed.insert(ev->name);
        off += static_cast<ssize_t>(sizeof(inotify_event) + ev->len);
      }
      for (const char* slot : {"planner", "grasp_policy"}) {
        const std::string file = std::filesystem::path(fileFor(slot)).filename().string();
        if (!changed.contains(file)) continue;
        spdlog::info("plugin folder: new {} appeared; reloading slot {}", file, slot);
        auto r = reload(slot, "");
        if (r) {
          spdlog::info("plugin slot {} now {} {}", slot, r->name, r->version);
        } else {
          spdlog::error("{}", r.error().message);
        }
        if (on_reload) on_reload(slot, r);
      }
    }
  });
  return {};
}

void PluginHost::stopWatching() {
  watching_ = false;
  if (watcher_.joinable()) watcher_.join();
  if (inotify_fd_ >= 0) {
    ::close(inotify_fd_);
    inotify_fd_ = -1;
  }
}

}  // namespace rfgrasp::daemon
