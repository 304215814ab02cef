// rfgraspd: the cell daemon. Thin: parse flags, compose, serve, drain on SIGTERM.
#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/common/version.hpp"
#include "core/config/install_layout.hpp"
#include "daemon/daemon.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rfgraspd: RF-visual mechanical search on one robot cell, over a REST/SSE API"};
  app.set_version_flag("--version", std::string("rfgraspd ") + rfgrasp::version());
  rfgrasp::daemon::DaemonOptions o;
  // Installed: /etc/rfgrasp/cell.yaml and /var/lib/rfgrasp; in a build tree, the simulated cell.
  const rfgrasp::config::InstallLayout& layout = rfgrasp::config::installLayout();
  o.config_path = layout.cell_config.string();
  o.data_dir = layout.state_dir.string();
  // The dashboard: installed in share/rfgrasp/dashboard; from a build folder, the source tree's.
  o.dashboard_dir = (layout.installed ? layout.share_dir / "dashboard"
                                      : std::filesystem::path(RFGRASP_SOURCE_DIR) / "dashboard")
                        .string();
  app.add_option("--config", o.config_path, "cell config YAML")->capture_default_str();
  app.add_option("--listen", o.listen, "HOST:PORT to serve on (overrides the config)");
  app.add_option("--unix", o.unix_socket, "also serve on this Unix socket");
  app.add_option("--data-dir", o.data_dir, "journal and state folder")->capture_default_str();
  app.add_option("--plugin-dir", o.plugin_dir, "plugin folder (overrides the config)");
  app.add_option("--auth", o.auth_file, "bearer token file (YAML); without it the API is open");
  app.add_option("--dashboard-dir", o.dashboard_dir,
                 "the dashboard's files, served at / (empty: no dashboard)")
      ->capture_default_str();
  app.add_option("--log-format", o.log_format, "text, or json: one object per line")
      ->capture_default_str();
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error, critical, off")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  // SIGTERM / SIGINT are handled by a dedicated thread inside the daemon (sigwait), so block
  // them here before any thread starts.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return rfgrasp::daemon::runDaemon(o, set);
}
