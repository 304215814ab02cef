#pragma once
// The daemon's composition root and lifecycle: config -> journal -> robot -> plugins -> cell ->
// task service -> HTTP server; then serve until SIGTERM/SIGINT, and drain (the running task
// stops the arm safely and is journaled as interrupted). Readiness and watchdog go to systemd
// through sd_notify when it runs the daemon.

#include <csignal>
#include <string>

namespace rfgrasp::daemon {

struct DaemonOptions {
  std::string config_path;
  std::string listen;       ///< overrides api.listen when set
  std::string unix_socket;  ///< overrides api.unix_socket when set
  std::string data_dir = "/var/lib/rfgrasp";
  std::string plugin_dir;  ///< overrides plugins.dir when set
  std::string auth_file;
  /// The dashboard's static files (served at /); empty: no dashboard.
  std::string dashboard_dir;
  std::string log_format = "text";  ///< text | json (daemon/log_format.hpp)
  std::string log_level = "info";
};

/// Runs until one of the signals in `signals` (blocked by the caller) arrives. Returns the
/// process exit code: 0 after a clean drain, 2 for a configuration error, 1 otherwise.
int runDaemon(const DaemonOptions& options, const sigset_t& signals);

}  // namespace rfgrasp::daemon
