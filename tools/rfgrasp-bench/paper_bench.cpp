#include "tools/rfgrasp-bench/paper_bench.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "daemon/cell.hpp"
#include "tools/rfgrasp-bench/ablation.hpp"
#include "tools/rfgrasp-bench/bench_cell_config.hpp"
#include "tools/rfgrasp-bench/command_output.hpp"
#include "tools/rfgrasp-bench/paper_report.hpp"

namespace rfgrasp::bench {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

Expected<std::vector<TrialSpec>> planTrials(const PaperBenchOptions& o) {
  if (o.suite != "table1" && o.suite != "generalized" && o.suite != "all") {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("--suite must be table1, generalized or all, got '{}'", o.suite));
  }
  if (o.occlusion != "partial" && o.occlusion != "full" && o.occlusion != "both") {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("--occlusion must be partial, full or both, got '{}'", o.occlusion));
  }
  if (o.target_region != "any" && o.target_region != "in-view") {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("--target-region must be any or in-view, got '{}'", o.target_region));
  }
  if (o.trials < 1) return fail(ErrorCode::kInvalidArgument, "--trials must be at least 1");
  std::vector<TrialSpec> out;
  const auto add = [&](TrialSpec s, bool baseline) {
    baseline = baseline && o.ablation == "none";
    s.index = static_cast<int>(out.size());
    s.system = System::kRfGrasp;
    out.push_back(s);
    if (baseline) {
      s.index = static_cast<int>(out.size());
      s.system = System::kBaseline;
      out.push_back(s);
    }
  };
  if (!o.scenarios_dir.empty()) {
    std::error_code ec;
    if (!fs::is_directory(o.scenarios_dir, ec)) {
      return fail(
          ErrorCode::kNotFound,
          fmt::format("--scenarios {}: not a directory of scenario files", o.scenarios_dir));
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(o.scenarios_dir)) {
      const auto ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".yaml" || ext == ".yml")) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      return fail(ErrorCode::kNotFound,
                  fmt::format("--scenarios {}: no .yaml scenario files in it", o.scenarios_dir));
    }
    for (const auto& f : files) {
      for (int t = 0; t < o.trials; ++t) {
        TrialSpec s;
        s.suite = "scenarios";
        s.scenario = f.stem().string();
        s.scenario_file = f.string();
        s.seed = o.seed + static_cast<std::uint64_t>(t);
        add(s, true);
      }
    }
    return out;
  }
  if (o.suite == "table1" || o.suite == "all") {
    std::vector<sim::TargetOcclusion> kinds;
    if (o.occlusion != "full") kinds.push_back(sim::TargetOcclusion::kPartial);
    if (o.occlusion != "partial") kinds.push_back(sim::TargetOcclusion::kFull);
    for (int m = 0; m <= 5; ++m) {
      for (sim::TargetOcclusion occ : kinds) {
        for (int t = 0; t < o.trials; ++t) {
          TrialSpec s;
          s.suite = "table1";
          s.m = m;
          s.n = sim::paperObjectCount(m);
          s.scenario = fmt::format("M={} N={}", m, s.n);
          s.kind = sim::ScenarioKind::kOcclusion;
          s.occlusion = occ;
          s.target_region = o.target_region == "in-view" ? sim::TargetRegion::kInView
                                                         : sim::TargetRegion::kAnyOccluded;
          s.seed = o.seed + static_cast<std::uint64_t>(100 * m + t) +
                   (occ == sim::TargetOcclusion::kFull ? 50u : 0u);
          add(s, true);
        }
      }
    }
  }
  if (o.suite == "generalized" || o.suite == "all") {
    // The baseline cannot perform these (§VII-B): RF-Grasp only.
    const std::pair<sim::ScenarioKind, const char*> tasks[] = {
        {sim::ScenarioKind::kCover, "under_cover"},
        {sim::ScenarioKind::kTwoBoxes, "two_boxes"},
        {sim::ScenarioKind::kSort, "sort"}};
    int k = 0;
    for (const auto& [kind, name] : tasks) {
      for (int t = 0; t < o.trials; ++t) {
        TrialSpec s;
        s.suite = "generalized";
        s.scenario = name;
        s.kind = kind;
        s.seed = o.seed + 1000 + static_cast<std::uint64_t>(100 * k + t);
        add(s, false);
      }
      ++k;
    }
  }
  return out;
}

namespace {

struct Running {
  pid_t pid = -1;
  TrialSpec spec;
  Clock::time_point start;
  std::string result_path;
};

std::string trialName(const TrialSpec& s) {
  return fmt::format("{} seed {} {}{}", s.scenario, s.seed, toString(s.system),
                     s.occlusion == sim::TargetOcclusion::kFull ? " (fully occluded)" : "");
}

std::string describe(const TrialResult& r) {
  if (r.skipped) return "skipped: " + r.skip_reason;
  if (r.succeeded) {
    return fmt::format("completed, {:.2f} m until grasp, {} grasps ({} lifted an item), {:.0f} s",
                       r.traveled_until_grasp_m, r.grasp_attempts, r.grasps_lifted, r.wall_s);
  }
  return fmt::format("{}: {} ({} grasps, {:.0f} s)", r.state, r.failure_reason, r.grasp_attempts,
                     r.wall_s);
}

// Child: run one trial with stdout/stderr in its log file, write the result, exit.
[[noreturn]] void childMain(const TrialSpec& spec, const TrialEnvironment& env,
                            const std::string& log_path, const std::string& result_path) {
  const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::close(fd);
  }
  const TrialResult r = runTrial(spec, env);
  {
    std::ofstream out(result_path + ".tmp");
    out << toJson(r).dump(2) << "\n";
  }
  std::error_code ec;
  fs::rename(result_path + ".tmp", result_path, ec);
  std::fflush(nullptr);
  ::_exit(ec ? 3 : 0);
}

TrialResult failedTrial(const TrialSpec& spec, std::string state, std::string reason,
                        double wall_s) {
  TrialResult r;
  r.spec = spec;
  r.targets = spec.kind == sim::ScenarioKind::kSort ? 3 : 1;
  r.state = std::move(state);
  r.failure_reason = std::move(reason);
  r.wall_s = wall_s;
  return r;
}

class Progress {
 public:
  Progress(int total, bool tty) : total_(total), tty_(tty), start_(Clock::now()) {}
  void line(const std::string& text) {
    clear();
    std::cerr << text << "\n";
    draw();
  }
  void update(int done, int running, int failed) {
    done_ = done, running_ = running, failed_ = failed;
    draw();
  }
  void finish() {
    clear();
    std::cerr.flush();
  }

 private:
  void clear() {
    if (tty_) std::cerr << "\r\033[K";
  }
  void draw() {
    if (!tty_) return;
    const int width = 30;
    const int filled = total_ ? width * done_ / total_ : width;
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(Clock::now() - start_).count();
    std::cerr << "\r\033[K[" << std::string(static_cast<std::size_t>(filled), '#')
              << std::string(static_cast<std::size_t>(width - filled), '.') << "] "
              << fmt::format("{}/{} trials, {} running, {} not completed, {:02}:{:02} elapsed",
                             done_, total_, running_, failed_, s / 60, s % 60)
              << std::flush;
  }
  int total_, done_ = 0, running_ = 0, failed_ = 0;
  bool tty_;
  Clock::time_point start_;
};

}  // namespace

Expected<std::string> runPaperBench(const PaperBenchOptions& o) {
  auto trials = planTrials(o);
  if (!trials) return std::unexpected(trials.error());
  if (o.jobs < 1) return fail(ErrorCode::kInvalidArgument, "--jobs must be at least 1");
  if (o.trial_timeout_s <= 0) {
    return fail(ErrorCode::kInvalidArgument, "--trial-timeout must be positive");
  }
  auto cfg = loadBenchCellConfig(o.config_path, o.plugin_dir);
  if (!cfg) return std::unexpected(cfg.error());
  if (o.world == "independent" || o.world == "ideal") {
    cfg->sim_world = o.world == "independent" ? config::CellConfig::SimWorld::kIndependent
                                              : config::CellConfig::SimWorld::kIdeal;
    cfg->sim_independent_rf = cfg->sim_friction_grip = cfg->sim_independent_sensors =
        o.world == "independent";
  } else if (!o.world.empty()) {
    return fail(ErrorCode::kInvalidArgument, "--world: expected ideal or independent");
  }
  for (const std::string name :
       {"planner_rf_gbsp", "grasp_rf_dqn", "planner_gbsp", "grasp_color_dqn"}) {
    const fs::path so = fs::path(cfg->plugins.dir) / ("lib" + name + ".so");
    if (!fs::exists(so)) {
      return fail(ErrorCode::kNotFound,
                  fmt::format("plugin {} not found (build the plugins, or pass --plugin-dir)",
                              so.string()));
    }
  }
  auto robot = engine::loadRobot(*cfg);
  if (!robot) return std::unexpected(robot.error());

  const fs::path out_dir(o.out_dir);
  std::error_code ec;
  for (const char* sub : {"trials", "logs", "work"}) fs::create_directories(out_dir / sub, ec);
  if (ec) return fail(ErrorCode::kIo, fmt::format("cannot create {}: {}", o.out_dir, ec.message()));
  if (auto ok = applyAblation(o.ablation, *cfg, (out_dir / "work").string()); !ok) {
    return std::unexpected(ok.error());
  }

  TrialEnvironment base{*cfg, *robot, ""};
  std::vector<TrialResult> results(trials->size());
  std::vector<bool> have(trials->size(), false);
  std::vector<Running> running;
  std::size_t next = 0;
  int done = 0, not_completed = 0;
  Progress progress(static_cast<int>(trials->size()), ::isatty(STDERR_FILENO) != 0);
  const auto t_start = Clock::now();
  const auto record = [&](TrialResult r) {
    const int i = r.spec.index;
    progress.line(
        fmt::format("[{}/{}] {}: {}", done + 1, trials->size(), trialName(r.spec), describe(r)));
    if (!r.skipped && !r.succeeded) ++not_completed;
    results[static_cast<std::size_t>(i)] = std::move(r);
    have[static_cast<std::size_t>(i)] = true;
    ++done;
  };

  while (next < trials->size() || !running.empty()) {
    while (next < trials->size() && static_cast<int>(running.size()) < o.jobs) {
      const TrialSpec& spec = (*trials)[next++];
      if (spec.system == System::kBaseline && spec.occlusion == sim::TargetOcclusion::kFull) {
        TrialResult r;
        r.spec = spec;
        r.skipped = true;
        r.skip_reason = "the target is fully occluded (the paper's fairness rule)";
        r.state = "skipped";
        record(std::move(r));
        continue;
      }
      const std::string id = fmt::format("{:04}", spec.index);
      Running run{-1, spec, Clock::now(), (out_dir / "trials" / (id + ".json")).string()};
      fs::remove(run.result_path, ec);
      TrialEnvironment env = base;
      env.work_dir = (out_dir / "work" / id).string();
      std::cout.flush();
      std::cerr.flush();
      const pid_t pid = ::fork();
      if (pid < 0) {
        record(failedTrial(spec, "error", "fork failed", 0.0));
        continue;
      }
      if (pid == 0)
        childMain(spec, env, (out_dir / "logs" / (id + ".log")).string(), run.result_path);
      run.pid = pid;
      running.push_back(std::move(run));
    }
    progress.update(done, static_cast<int>(running.size()), not_completed);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (auto it = running.begin(); it != running.end();) {
      const double elapsed = std::chrono::duration<double>(Clock::now() - it->start).count();
      int status = 0;
      const pid_t w = ::waitpid(it->pid, &status, WNOHANG);
      if (w == 0 && elapsed > o.trial_timeout_s) {
        ::kill(it->pid, SIGKILL);
        ::waitpid(it->pid, &status, 0);
        record(failedTrial(it->spec, "timeout",
                           fmt::format("exceeded the time budget of {:.0f} s", o.trial_timeout_s),
                           elapsed));
        it = running.erase(it);
        continue;
      }
      if (w == 0) {
        ++it;
        continue;
      }
      const std::string log =
          (out_dir / "logs" / fmt::format("{:04}.log", it->spec.index)).string();
      if (WIFSIGNALED(status)) {
        record(failedTrial(
            it->spec, "crashed",
            fmt::format("the trial crashed ({}); see {}", strsignal(WTERMSIG(status)), log),
            elapsed));
      } else {
        std::ifstream in(it->result_path);
        json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
        auto r = j.is_discarded() ? Expected<TrialResult>(fail(ErrorCode::kParse, "no result"))
                                  : trialFromJson(j);
        if (r) {
          r->spec = it->spec;
          record(std::move(*r));
        } else {
          record(failedTrial(it->spec, "crashed",
                             fmt::format("the trial exited with status {} and no result; see {}",
                                         WIFEXITED(status) ? WEXITSTATUS(status) : -1, log),
                             elapsed));
        }
      }
      it = running.erase(it);
    }
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();

  const PaperSummary summary = summarize(results, wall);
  json trials_json = json::array();
  for (const TrialResult& r : results) trials_json.push_back(toJson(r));
  const json doc = {{"options",
                     {{"suite", o.suite},
                      {"trials", o.trials},
                      {"seed", o.seed},
                      {"jobs", o.jobs},
                      {"occlusion", o.occlusion},
                      {"target_region", o.target_region},
                      {"scenarios", o.scenarios_dir},
                      {"trial_timeout_s", o.trial_timeout_s},
                      {"ablation", o.ablation},
                      {"config", cfg->source_path}}},
                    {"summary", toJson(summary)},
                    {"trials", trials_json}};
  {
    std::ofstream out(out_dir / "results.json");
    out << doc.dump(2) << "\n";
    if (!out) return fail(ErrorCode::kIo, "cannot write " + (out_dir / "results.json").string());
  }
  std::string md = table1Markdown(summary);
  if (o.ablation != "none") {
    md.insert(md.find('\n') + 1, fmt::format("\nAblation: RF-Grasp with `{}` alone (ablation.hpp); "
                                             "the baseline's rows are empty.\n",
                                             o.ablation));
  }
  {
    std::ofstream out(out_dir / "table1.md");
    out << md;
    if (!out) return fail(ErrorCode::kIo, "cannot write " + (out_dir / "table1.md").string());
  }
  if (auto ok = writeFig6Png(summary, (out_dir / "fig6.png").string()); !ok) {
    return std::unexpected(ok.error());
  }
  return o.json ? toJson(summary).dump(2) : md;
}

void addPaperCommand(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<PaperBenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "paper", "the paper's evaluation (Table I, Fig. 6, Fig. 7): RF-Grasp against the baseline");
  cmd->add_option("--suite", opts->suite, "table1 | generalized | all")->capture_default_str();
  cmd->add_option("--trials", opts->trials, "trials per scenario and system")
      ->capture_default_str();
  cmd->add_option("--seed", opts->seed, "first scene seed (9000 and up: evaluation seeds)")
      ->capture_default_str();
  cmd->add_option("--jobs", opts->jobs, "trials run in parallel (child processes)")
      ->capture_default_str();
  cmd->add_option("--out", opts->out_dir, "output folder: results.json, table1.md, fig6.png")
      ->capture_default_str();
  cmd->add_option("--scenarios", opts->scenarios_dir,
                  "run every scenario file in this folder instead of generated scenes");
  cmd->add_option("--config", opts->config_path, "the cell config (default: sim-default.yaml)");
  cmd->add_option("--world", opts->world,
                  "ideal or independent (sim/rf, sim/world); default: the config's sim.world");
  cmd->add_option("--plugin-dir", opts->plugin_dir, "where the plugin builds are");
  cmd->add_option("--occlusion", opts->occlusion,
                  "table1 targets: partial (both systems), full (RF-Grasp only) or both")
      ->capture_default_str();
  cmd->add_option("--target-region", opts->target_region,
                  "table1 targets: in any occluded region (the paper's protocol) or in the one "
                  "the initial camera sees (in-view)")
      ->capture_default_str();
  cmd->add_option("--trial-timeout", opts->trial_timeout_s,
                  "seconds a trial may take before it counts as failed")
      ->capture_default_str();
  cmd->add_option("--ablation", opts->ablation,
                  "RF-Grasp taken apart, run alone: none, untrained (a fresh Q-network under the "
                  "same filters), fixed_view (no exploration), no_attention (no RF mask or "
                  "kernel)")
      ->capture_default_str();
  cmd->add_flag("--json", opts->json, "print the summary as JSON");
  cmd->callback([opts, &exit_code] { printReport("paper", runPaperBench(*opts), exit_code); });
}

}  // namespace rfgrasp::bench
