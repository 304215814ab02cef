#include "daemon/daemon.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "api/codecs.hpp"
#include "api/http_server.hpp"
#include "api/openapi_text.hpp"
#include "api/request_guard.hpp"
#include "api/static_assets.hpp"
#include "core/common/version.hpp"
#include "daemon/cell.hpp"
#include "daemon/data_dir_lock.hpp"
#include "daemon/dds_bridge.hpp"
#include "daemon/journal.hpp"
#include "daemon/log_format.hpp"
#include "daemon/task_service.hpp"

namespace rfgrasp::daemon {

namespace {

std::array<double, 3> arrayOf(const geometry::Vec3& v) { return {v.x(), v.y(), v.z()}; }

TaskServiceOptions taskServiceOptions(const config::CellConfig& cfg, const Cell& cell) {
  TaskServiceOptions t;
  t.cell_name = cfg.name;
  t.hardware = config::toString(cfg.hardware);
  t.max_queued_tasks = cfg.api.limits.max_queued_tasks;
  t.retention = cfg.api.retention;
  api::Capabilities& c = t.capabilities;
  c.daemon_version = version();
  c.cell_name = cfg.name;
  c.hardware = t.hardware;
  c.task_kinds = {"retrieve", "sort", "inventory"};
  for (const auto& [name, drop] : cell.engine_config.bins) c.bins.push_back({name, arrayOf(drop)});
  c.default_bin = cell.engine_config.default_bin;
  c.classes = cell.classes;
  c.workspace_min_W = arrayOf(cfg.workspace.bounds_W.min);
  c.workspace_max_W = arrayOf(cfg.workspace.bounds_W.max);
  c.table_height_m = cfg.workspace.table_height_m;
  const engine::TaskSpec defaults;
  c.min_priority = engine::kMinPriority;
  c.max_priority = engine::kMaxPriority;
  c.min_grasp_attempts = engine::kMinGraspAttempts;
  c.max_grasp_attempts = engine::kMaxGraspAttempts;
  c.default_grasp_attempts = defaults.max_grasp_attempts;
  c.default_exploration_m = defaults.max_exploration_m;
  c.max_body_bytes = cfg.api.limits.max_body_bytes;
  c.max_queued_tasks = cfg.api.limits.max_queued_tasks;
  c.max_event_subscribers = cfg.api.limits.max_event_subscribers;
  return t;
}

api::ServerOptions serverOptions(const config::ApiConfig& a) {
  api::ServerOptions so;
  so.listen = a.listen;
  so.unix_socket = a.unix_socket;
  so.limits = a.limits;
  return so;
}

}  // namespace

int runDaemon(const DaemonOptions& o, const sigset_t& signals) {
  if (auto ok = configureLogging(o.log_format, o.log_level); !ok) {
    spdlog::critical("{}", ok.error().message);
    return 2;
  }
  auto cfg = config::loadCellConfig(o.config_path);
  if (!cfg) {
    spdlog::critical("{}", cfg.error().message);
    return 2;
  }
  if (!o.listen.empty()) cfg->api.listen = o.listen;
  if (!o.unix_socket.empty()) cfg->api.unix_socket = o.unix_socket;
  if (!o.plugin_dir.empty()) cfg->plugins.dir = o.plugin_dir;

  std::error_code ec;
  std::filesystem::create_directories(o.data_dir, ec);
  if (ec) {
    spdlog::critical("cannot create the data folder '{}': {}", o.data_dir, ec.message());
    return 2;
  }
  // One daemon per data folder: taken before anything in it is read or written.
  auto lock = DataDirLock::acquire(o.data_dir);
  if (!lock) {
    spdlog::critical("{}", lock.error().message);
    return 2;
  }
  // Private plugin copies of an earlier run (one killed before it could unload them): with the
  // lock held no live daemon owns them.
  const auto copy_dir = std::filesystem::path(o.data_dir) / "plugin-copies";
  if (const auto removed = std::filesystem::remove_all(copy_dir, ec); removed > 1 && !ec) {
    spdlog::info("removed {} stale plugin copies from {}", removed - 1, copy_dir.string());
  }
  auto journal = Journal::open((std::filesystem::path(o.data_dir) / "journal.db").string());
  if (!journal) {
    spdlog::critical("{}", journal.error().message);
    return 2;
  }
  auto robot = engine::loadRobot(*cfg);
  if (!robot) {
    spdlog::critical("{}", robot.error().message);
    return 2;
  }
  auto auth = o.auth_file.empty() ? Expected<api::Authorizer>(api::Authorizer::open())
                                  : api::Authorizer::fromFile(o.auth_file);
  if (!auth) {
    spdlog::critical("{}", auth.error().message);
    return 2;
  }
  if (!auth->enabled()) {
    if (!api::isLoopbackListen(cfg->api.listen)) {
      spdlog::critical(
          "without --auth the API serves loopback only, but api.listen is '{}'; "
          "listen on 127.0.0.1 or give an --auth token file",
          cfg->api.listen);
      return 2;
    }
    spdlog::warn(
        "no --auth token file: the API is open to every local caller (admin role); "
        "browser requests from other sites are refused");
  }

  const PluginHostOptions po = pluginHostOptions(*cfg, copy_dir.string());
  Journal& j = **journal;
  PluginHost plugins(*robot, po, [&j](const plugin::SwapRecord& r) {
    api::SwapView v;
    v.slot = r.slot;
    v.path = r.path;
    v.from_version = r.from ? r.from->name + " " + r.from->version : "";
    v.to_version = r.to ? r.to->name + " " + r.to->version : "";
    v.ok = r.ok;
    v.stage = r.stage;
    v.message = r.message;
    v.at = api::nowRfc3339();
    if (auto ok = j.recordSwap(v); !ok) spdlog::error("{}", ok.error().message);
  });
  if (auto ok = plugins.loadConfigured(); !ok) {
    // Serve anyway: the slot can be fixed by a reload; /readyz says what is missing.
    spdlog::error("{}", ok.error().message);
  }

  auto cell = buildCell(*cfg, *robot, plugins);
  if (!cell) {
    spdlog::critical("{}", cell.error().message);
    return 2;
  }
  TaskService service(j, *(*cell)->engine, *(*cell)->control, plugins,
                      taskServiceOptions(*cfg, **cell));
  if (auto ok = service.start(); !ok) {
    spdlog::critical("{}", ok.error().message);
    return 1;
  }
  // DDS is a second window onto the cell (dashboards, a WMS bridge); REST stays the contract
  // and the journal the record. So by default a DDS that cannot start (no usable transport,
  // a bad domain) is a warning and the cell serves; `dds.required: true` makes it fatal.
  std::unique_ptr<DdsBridge> dds;
  if (cfg->dds.enabled) {
    auto bridge = DdsBridge::start(service, cfg->dds, (*cell)->robot);
    if (bridge) {
      dds = std::move(*bridge);
      if ((*cell)->frames) {
        (*cell)->frames->setListener(
            [bridge = dds.get()](const hw::RgbdFrame& f) { bridge->onFrame(f); });
      }
      spdlog::info(
          "DDS: publishing cell '{}' on domain {} ({}): rt/rfgrasp/task_events, "
          "rt/rfgrasp/cell_state, rt/rfgrasp/tags, rt/joint_states, rt/tf, rt/tf_static, "
          "rt/rfgrasp/camera/* (colour, camera info, depth), rt/rfgrasp/markers",
          cfg->dds.cell_id, cfg->dds.domain_id,
          cfg->dds.localhost_only ? "loopback only" : "all interfaces");
    } else if (cfg->dds.required) {
      spdlog::critical("{} (dds.required is true)", bridge.error().message);
      service.shutdown("DDS could not start");
      return 2;
    } else {
      spdlog::warn("{}; serving without DDS (set dds.required: true to refuse to start)",
                   bridge.error().message);
    }
  }
  api::GuardOptions guard;
  guard.enabled = !auth->enabled() || cfg->api.browser_guard;  // open mode: always
  guard.listen_host = api::listenHost(cfg->api.listen);
  guard.allowed_hosts = cfg->api.allowed_hosts;
  if (guard.enabled && !api::isLoopbackListen(cfg->api.listen) && guard.allowed_hosts.empty()) {
    spdlog::warn(
        "api.listen '{}' is not loopback but api.allowed_hosts is empty: requests are "
        "accepted only with Host {} or localhost; list the names clients use in "
        "api.allowed_hosts (or set api.browser_guard: false)",
        cfg->api.listen, guard.listen_host);
  }
  api::Router router(service, *auth, std::string(api::kOpenApiYaml), guard);
  router.setCameraImages((*cell)->frames.get());
  std::optional<api::StaticAssets> dashboard;
  if (!o.dashboard_dir.empty()) {
    dashboard.emplace(o.dashboard_dir);
    router.setDashboard(&*dashboard);
    if (!std::filesystem::is_directory(o.dashboard_dir, ec)) {
      spdlog::warn("the dashboard's folder '{}' does not exist: / answers 404", o.dashboard_dir);
    } else {
      spdlog::info("dashboard: serving {} at /", o.dashboard_dir);
    }
  }
  auto server = api::HttpServer::start(router, serverOptions(cfg->api));
  if (!server) {
    spdlog::critical("{}", server.error().message);
    service.shutdown("could not start the HTTP server");
    return 2;
  }
  if (auto ok = plugins.startWatching([&service](const std::string& slot,
                                                 const Expected<api::PluginStatus>& r) {
        // The plugin's own strings go through the JSON library: a version may hold quotes.
        if (r) {
          service.publish("plugin.swapped", "",
                          api::dumpJson(nlohmann::json{{"slot", slot},
                                                       {"name", r->name},
                                                       {"version", r->version},
                                                       {"path", r->path},
                                                       {"trigger", "file"}}));
        } else {
          service.publish("plugin.reload_failed", "",
                          api::dumpJson(nlohmann::json{
                              {"slot", slot}, {"reason", r.error().message}, {"trigger", "file"}}));
        }
      });
      !ok) {
    spdlog::warn("plugin hot reload by file is off: {}", ok.error().message);
  }
  spdlog::info(
      "rfgraspd serving cell '{}' ({}) on http://{}{}", cfg->name, config::toString(cfg->hardware),
      cfg->api.listen.substr(0, cfg->api.listen.rfind(':') + 1) + std::to_string((*server)->port()),
      cfg->api.unix_socket.empty() ? "" : " and unix:" + cfg->api.unix_socket);
  sd_notify(0, "READY=1");

  // systemd watchdog: ping at half the configured interval while the service is live.
  std::atomic<bool> running{true};
  std::thread watchdog;
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog = std::thread([&] {
      while (running) {
        // A listener that cannot accept (out of descriptors) is deaf, e-stops included: let
        // the watchdog restart the daemon rather than feed it.
        if (service.live() && (*server)->health().accepting) sd_notify(0, "WATCHDOG=1");
        std::this_thread::sleep_for(std::chrono::microseconds(usec / 2));
      }
    });
  }

  int sig = 0;
  sigwait(&signals, &sig);
  spdlog::info("received {}; draining", sig == SIGTERM ? "SIGTERM" : "SIGINT");
  sd_notify(0, "STOPPING=1");
  service.shutdown(fmt::format("the daemon received {} while this task was running",
                               sig == SIGTERM ? "SIGTERM" : "SIGINT"));
  (*server)->stop();
  plugins.stopWatching();
  if ((*cell)->frames) (*cell)->frames->setListener(nullptr);
  dds.reset();  // last: it relays the drain's events, and nothing publishes after this
  running = false;
  if (watchdog.joinable()) watchdog.join();
  spdlog::info("rfgraspd stopped");
  return 0;
}

}  // namespace rfgrasp::daemon
