#include "tools/rfgrasp-bench/paper_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "api/codecs.hpp"

namespace rfgrasp::bench {

using nlohmann::json;

namespace {

// Table I of the paper: completed trials out of 10 per scenario, M = 0..5.
constexpr int kPaperBaseline[6] = {10, 10, 10, 8, 7, 8};
constexpr int kPaperRfGrasp[6] = {10, 10, 10, 10, 10, 10};
constexpr double kPaperEfficiency[2] = {0.78, 0.68};  // RF-Grasp, baseline (§VII-A c)

const ScenarioSummary* find(const PaperSummary& s, const std::string& suite, int m, System sys) {
  for (const auto& c : s.scenarios) {
    if (c.suite == suite && c.m == m && c.system == sys) return &c;
  }
  return nullptr;
}

}  // namespace

double sampleStd(const std::vector<double>& v, double mean) {
  if (v.size() < 2) return 0.0;
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

PaperSummary summarize(const std::vector<TrialResult>& results, double wall_total_s) {
  PaperSummary out;
  out.wall_total_s = wall_total_s;
  std::map<std::tuple<std::string, std::string, System>, std::size_t> index;
  std::map<std::size_t, std::vector<double>> traveled, wall;
  for (const TrialResult& r : results) {
    const auto key = std::make_tuple(r.spec.suite, r.spec.scenario, r.spec.system);
    auto it = index.find(key);
    if (it == index.end()) {
      ScenarioSummary c;
      c.suite = r.spec.suite;
      c.scenario = r.spec.scenario;
      c.system = r.spec.system;
      c.m = r.spec.m;
      it = index.emplace(key, out.scenarios.size()).first;
      out.scenarios.push_back(c);
    }
    ScenarioSummary& c = out.scenarios[it->second];
    if (r.skipped) {
      ++c.skipped;
      continue;
    }
    ++c.trials;
    if (!r.succeeded) {
      out.failed.push_back({r.spec.suite, r.spec.scenario, r.spec.system, r.spec.seed,
                            r.grasp_attempts, r.state, r.failure_reason, r.target_clearance_m});
    }
    wall[it->second].push_back(r.wall_s);
    if (r.succeeded) {
      ++c.completed;
      traveled[it->second].push_back(r.traveled_until_grasp_m);
      // A running mean of each part over the completed trials.
      const double k = static_cast<double>(c.completed);
      for (const auto& [name, part] : engine::kTravelParts) {
        c.traveled_parts_mean_m.*part += (r.until_grasp.*part - c.traveled_parts_mean_m.*part) / k;
      }
    }
    if (r.spec.suite == "table1") {
      SystemSummary& s = out.systems[r.spec.system];
      s.system = r.spec.system;
      ++s.trials;
      if (r.succeeded) ++s.completed;
      if (r.explored) {
        s.grasps += r.grasp_attempts;
        s.successful_grasps += r.grasps_lifted;
        s.target_grasps += r.grasp_successes;
      }
    }
  }
  for (std::size_t i = 0; i < out.scenarios.size(); ++i) {
    ScenarioSummary& c = out.scenarios[i];
    const auto mean = [](const std::vector<double>& v) {
      double a = 0.0;
      for (double x : v) a += x;
      return v.empty() ? 0.0 : a / static_cast<double>(v.size());
    };
    c.traveled_mean_m = mean(traveled[i]);
    c.traveled_std_m = sampleStd(traveled[i], c.traveled_mean_m);
    c.wall_mean_s = mean(wall[i]);
  }
  for (auto& [sys, s] : out.systems) {
    s.grasp_efficiency = s.grasps ? static_cast<double>(s.successful_grasps) / s.grasps : 0.0;
  }
  // Table I's completion by the room its scenes leave a grasp of the target.
  for (System sys : {System::kRfGrasp, System::kBaseline}) {
    std::vector<ClearanceBand> bands;
    for (std::size_t b = 0; b + 1 < kClearanceEdges_m.size(); ++b) {
      bands.push_back({kClearanceEdges_m[b], kClearanceEdges_m[b + 1], sys, 0, 0});
    }
    bands.push_back({0.0, 0.0, sys, 0, 0, false});
    for (const TrialResult& r : results) {
      if (r.spec.suite != "table1" || r.skipped || r.spec.system != sys) continue;
      // A room within the edges lies in the band below the first edge above it; no room (or
      // not a number, which no comparison holds for) in the last, the unmeasured.
      const std::optional<double> c = r.target_clearance_m;
      const bool measured = c && *c >= kClearanceEdges_m.front() && *c < kClearanceEdges_m.back();
      ClearanceBand& band =
          measured ? bands[static_cast<std::size_t>(
                         std::upper_bound(kClearanceEdges_m.begin(), kClearanceEdges_m.end(), *c) -
                         kClearanceEdges_m.begin() - 1)]
                   : bands.back();
      ++band.trials;
      if (r.succeeded) ++band.completed;
    }
    for (const ClearanceBand& b : bands) {
      if (b.trials > 0) out.clearance.push_back(b);
    }
  }
  // Scenes both systems completed, by (M, seed): each system's distance there.
  std::map<std::pair<int, std::uint64_t>, std::map<System, const TrialResult*>> done;
  for (const TrialResult& r : results) {
    if (r.spec.suite == "table1" && !r.skipped && r.succeeded) {
      done[{r.spec.m, r.spec.seed}][r.spec.system] = &r;
    }
  }
  for (const auto& [scene, by_system] : done) {
    if (by_system.size() < 2) continue;
    if (out.paired.empty() || out.paired.back().m != scene.first) {
      out.paired.push_back(PairedDistance{.m = scene.first});
    }
    PairedDistance& p = out.paired.back();
    const TrialResult& rf = *by_system.at(System::kRfGrasp);
    const TrialResult& base = *by_system.at(System::kBaseline);
    const double k = p.pairs + 1;
    p.rf_grasp_mean_m += (rf.traveled_until_grasp_m - p.rf_grasp_mean_m) / k;
    p.baseline_mean_m += (base.traveled_until_grasp_m - p.baseline_mean_m) / k;
    p.rf_grasp_exploring_m += (rf.until_grasp.exploring_m - p.rf_grasp_exploring_m) / k;
    p.baseline_exploring_m += (base.until_grasp.exploring_m - p.baseline_exploring_m) / k;
    ++p.pairs;
  }

  // The targets.
  const auto check = [](std::string name) {
    TargetCheck t;
    t.name = std::move(name);
    return t;
  };
  TargetCheck all = check("RF-Grasp completes every table1 trial");
  TargetCheck shorter =
      check("RF-Grasp mean traveled distance <= 50% of the baseline's for M >= 3");
  TargetCheck eff = check("RF-Grasp grasp efficiency >= 0.80");
  TargetCheck general = check("all three generalized tasks succeed");
  if (auto it = out.systems.find(System::kRfGrasp); it != out.systems.end()) {
    all.met = it->second.completed == it->second.trials;
    all.detail = fmt::format("{} of {}", it->second.completed, it->second.trials);
    eff.met = it->second.grasp_efficiency >= 0.80;
    eff.detail = fmt::format("{:.3f} ({} of {} grasps lifted an item, {} of them the target)",
                             it->second.grasp_efficiency, it->second.successful_grasps,
                             it->second.grasps, it->second.target_grasps);
  } else {
    all.applicable = eff.applicable = false;
  }
  shorter.met = true;
  int compared = 0;
  for (int m = 3; m <= 5; ++m) {
    const auto* rf = find(out, "table1", m, System::kRfGrasp);
    const auto* base = find(out, "table1", m, System::kBaseline);
    if (!rf || !base || rf->completed == 0 || base->completed == 0) continue;
    ++compared;
    const double ratio = rf->traveled_mean_m / base->traveled_mean_m;
    shorter.met = shorter.met && ratio <= 0.5;
    shorter.detail +=
        fmt::format("{}M={}: {:.0f}%", shorter.detail.empty() ? "" : ", ", m, 100.0 * ratio);
  }
  if (compared == 0) {
    shorter.applicable = false;
    shorter.met = false;
    shorter.detail = "no M >= 3 scenario completed by both systems";
  }
  int general_seen = 0, general_ok = 0;
  for (const auto& c : out.scenarios) {
    if (c.suite != "generalized" || c.system != System::kRfGrasp) continue;
    ++general_seen;
    if (c.trials > 0 && c.completed == c.trials) ++general_ok;
    general.detail += fmt::format("{}{}: {}/{}", general.detail.empty() ? "" : ", ", c.scenario,
                                  c.completed, c.trials);
  }
  general.applicable = general_seen > 0;
  general.met = general_seen == 3 && general_ok == 3;
  out.targets = {all, shorter, eff, general};
  return out;
}

json toJson(const PaperSummary& s) {
  json scen = json::array();
  for (const auto& c : s.scenarios) {
    json j = {{"suite", c.suite},
              {"scenario", c.scenario},
              {"system", toString(c.system)},
              {"trials", c.trials},
              {"completed", c.completed},
              {"skipped", c.skipped},
              {"completion_rate", c.trials ? static_cast<double>(c.completed) / c.trials : 0.0},
              {"traveled_mean_m", c.traveled_mean_m},
              {"traveled_std_m", c.traveled_std_m},
              {"traveled_parts_mean_m", api::toJson(c.traveled_parts_mean_m)},
              {"wall_mean_s", c.wall_mean_s}};
    if (c.m >= 0) j["m"] = c.m;
    scen.push_back(j);
  }
  json systems = json::object();
  for (const auto& [sys, v] : s.systems) {
    systems[toString(sys)] = {{"trials", v.trials},
                              {"completed", v.completed},
                              {"grasps", v.grasps},
                              {"successful_grasps", v.successful_grasps},
                              {"target_grasps", v.target_grasps},
                              {"grasp_efficiency", v.grasp_efficiency}};
  }
  json targets = json::array();
  for (const auto& t : s.targets) {
    targets.push_back(
        {{"target", t.name}, {"met", t.met}, {"applicable", t.applicable}, {"measured", t.detail}});
  }
  json paired = json::array();
  for (const auto& p : s.paired) {
    paired.push_back({{"m", p.m},
                      {"pairs", p.pairs},
                      {"rf_grasp_mean_m", p.rf_grasp_mean_m},
                      {"baseline_mean_m", p.baseline_mean_m},
                      {"rf_grasp_exploring_m", p.rf_grasp_exploring_m},
                      {"baseline_exploring_m", p.baseline_exploring_m}});
  }
  json failed = json::array();
  for (const auto& f : s.failed) {
    failed.push_back({{"suite", f.suite},
                      {"scenario", f.scenario},
                      {"system", toString(f.system)},
                      {"seed", f.seed},
                      {"attempts", f.attempts},
                      {"state", f.state},
                      {"failure_reason", f.reason},
                      {"target_clearance_m",
                       f.target_clearance_m ? json(*f.target_clearance_m) : json(nullptr)}});
  }
  json bands = json::array();
  for (const auto& b : s.clearance) {
    json j = {{"system", toString(b.system)},
              {"trials", b.trials},
              {"completed", b.completed},
              {"measured", b.measured}};
    j["from_m"] = b.measured && b.from_m > -1e8 ? json(b.from_m) : json(nullptr);
    j["to_m"] = b.measured && b.to_m < 1e8 ? json(b.to_m) : json(nullptr);
    bands.push_back(j);
  }
  return {{"scenarios", scen},
          {"table1", systems},
          {"paired_distance", paired},
          {"completion_by_clearance", bands},
          {"failed", failed},
          {"targets", targets},
          {"wall_total_s", s.wall_total_s}};
}

std::string table1Markdown(const PaperSummary& s) {
  std::string md = "# RF-Grasp evaluation on the simulated cell\n\n";
  md += "## Table I: completion rate\n\n";
  md +=
      "Completed trials (target grasped within 10 grasp attempts and 5 m of exploration) out "
      "of the trials run. The paper's rows are its physical-robot results.\n\n";
  md += "| System | M=0 N=5 | M=1 N=1 | M=2 N=5 | M=3 N=10 | M=4 N=13 | M=5 N=15 |\n";
  md += "|---|---|---|---|---|---|---|\n";
  const auto ours = [&](System sys) {
    std::string row = fmt::format("| {} (ours) |", displayName(sys));
    for (int m = 0; m <= 5; ++m) {
      const auto* c = find(s, "table1", m, sys);
      row += c ? (c->trials ? fmt::format(" {}/{} |", c->completed, c->trials)
                            : fmt::format(" skipped ({}) |", c->skipped))
               : " - |";
    }
    return row + "\n";
  };
  std::string paper_b = "| Baseline (paper) |", paper_r = "| RF-Grasp (paper) |";
  for (int m = 0; m <= 5; ++m) {
    paper_b += fmt::format(" {}/10 |", kPaperBaseline[m]);
    paper_r += fmt::format(" {}/10 |", kPaperRfGrasp[m]);
  }
  md += paper_b + "\n" + ours(System::kBaseline) + paper_r + "\n" + ours(System::kRfGrasp);

  md += "\n## Fig. 6: traveled distance until grasp (m, completed trials)\n\n";
  md += "| System | M=0 | M=1 | M=2 | M=3 | M=4 | M=5 |\n|---|---|---|---|---|---|---|\n";
  for (System sys : {System::kBaseline, System::kRfGrasp}) {
    md += fmt::format("| {} |", displayName(sys));
    for (int m = 0; m <= 5; ++m) {
      const auto* c = find(s, "table1", m, sys);
      md += c && c->completed
                ? fmt::format(" {:.2f} ± {:.2f} |", c->traveled_mean_m, c->traveled_std_m)
                : " - |";
    }
    md += "\n";
  }

  if (!s.paired.empty()) {
    md +=
        "\nOn the scenes both systems completed (same M and seed), RF-Grasp's mean traveled "
        "distance against the baseline's (each row above averages over different scenes "
        "where one system completes only some). Of each, the part spent exploring, the only "
        "part the planner's RF guidance changes (the grasping runs through the same engine); "
        "the last column is the ratio had the two grasped alike, the baseline's grasping with "
        "RF-Grasp's exploring:\n\n| M | scenes | RF-Grasp (m) | Baseline (m) | ratio | "
        "RF-Grasp exploring (m) | Baseline exploring (m) | ratio, grasping alike |\n"
        "|---|---|---|---|---|---|---|---|\n";
    for (const auto& p : s.paired) {
      const double alike = p.baseline_mean_m - p.baseline_exploring_m + p.rf_grasp_exploring_m;
      md += fmt::format("| {} | {} | {:.2f} | {:.2f} | {:.0f}% | {:.2f} | {:.2f} | {:.0f}% |\n",
                        p.m, p.pairs, p.rf_grasp_mean_m, p.baseline_mean_m,
                        100.0 * p.rf_grasp_mean_m / p.baseline_mean_m, p.rf_grasp_exploring_m,
                        p.baseline_exploring_m, 100.0 * alike / p.baseline_mean_m);
    }
  }

  md +=
      "\nWhere it went, by what the arm was doing (mean m per completed trial; the task "
      "report's until_grasp):\n\n| System | M |";
  std::string rule = "|---|---|";
  for (const auto& [name, part] : engine::kTravelParts) {
    md += fmt::format(" {} |", name);
    rule += "---|";
  }
  md += "\n" + rule + "\n";
  for (System sys : {System::kBaseline, System::kRfGrasp}) {
    for (int m = 0; m <= 5; ++m) {
      const auto* c = find(s, "table1", m, sys);
      if (!c || !c->completed) continue;
      md += fmt::format("| {} | {} |", displayName(sys), m);
      for (const auto& [name, part] : engine::kTravelParts) {
        md += fmt::format(" {:.2f} |", c->traveled_parts_mean_m.*part);
      }
      md += "\n";
    }
  }

  md += "\n## Grasp efficiency (trials whose exploration succeeded)\n\n";
  md +=
      "Successful grasps (an item lifted: the target, or what lay on or around it) over all "
      "grasps executed; the grasp policy's refusals are not grasps.\n\n";
  md += "| System | ours | paper |\n|---|---|---|\n";
  for (System sys : {System::kRfGrasp, System::kBaseline}) {
    const auto it = s.systems.find(sys);
    md += fmt::format(
        "| {} | {} | {:.0f}% |\n", displayName(sys),
        it == s.systems.end()
            ? std::string("-")
            : fmt::format("{:.0f}% ({} of {}; {} of them the target)",
                          100 * it->second.grasp_efficiency, it->second.successful_grasps,
                          it->second.grasps, it->second.target_grasps),
        100 * kPaperEfficiency[sys == System::kRfGrasp ? 0 : 1]);
  }

  bool any_general = false;
  std::string gen =
      "\n## Generalized tasks (Fig. 7)\n\n| Task | System | succeeded | traveled (m) "
      "| paper |\n|---|---|---|---|---|\n";
  for (const auto& c : s.scenarios) {
    if (c.suite != "generalized") continue;
    any_general = true;
    const char* paper = c.scenario == "under_cover" ? "5/5, 2.68 ± 0.98 m"
                        : c.scenario == "two_boxes" ? "3/3, 4.13 ± 1.91 m"
                        : c.scenario == "sort"      ? "1/1, 16.18 m (3 items)"
                                                    : "";
    gen += fmt::format(
        "| {} | {} | {}/{} | {} | {} |\n", c.scenario, displayName(c.system), c.completed, c.trials,
        c.completed ? fmt::format("{:.2f} ± {:.2f}", c.traveled_mean_m, c.traveled_std_m) : "-",
        paper);
  }
  if (any_general) md += gen;

  bool any_files = false;
  std::string files =
      "\n## Scenario files\n\n| Scenario | System | succeeded | traveled (m) |\n"
      "|---|---|---|---|\n";
  for (const auto& c : s.scenarios) {
    if (c.suite != "scenarios") continue;
    any_files = true;
    files += fmt::format(
        "| {} | {} | {}/{} | {} |\n", c.scenario, displayName(c.system), c.completed, c.trials,
        c.completed ? fmt::format("{:.2f} ± {:.2f}", c.traveled_mean_m, c.traveled_std_m) : "-");
  }
  if (any_files) md += files;

  if (!s.clearance.empty()) {
    md +=
        "\n## Completion by the room a grasp has\n\n"
        "Table I trials by how far the best grasp of the target can keep the arm from the "
        "scene's fixed walls and bins, all the way down its column (straight down or leaning "
        "0.3 or 0.5 rad, at the points of a 5 x 5 grid 1 cm apart centred on its top, 16 yaws; the "
        "arm's own collision shapes "
        "against the true geometry). A grasp policy keeps its own safety margin against what "
        "the camera saw, so where the room is a few millimetres, no grasp it can trust is "
        "left.\n\n| System | room | completed |\n|---|---|---|\n";
    for (const auto& b : s.clearance) {
      const std::string band =
          !b.measured       ? std::string("not measured (no grasp in reach, or no scene built)")
          : b.to_m <= 0.0   ? std::string("none (every grasp meets a fixed body)")
          : b.from_m <= 0.0 ? fmt::format("under {:.0f} mm", 1000.0 * b.to_m)
          : b.to_m > 1e8    ? fmt::format("{:.0f} mm or more", 1000.0 * b.from_m)
                            : fmt::format("{:.0f}-{:.0f} mm", 1000.0 * b.from_m, 1000.0 * b.to_m);
      md +=
          fmt::format("| {} | {} | {}/{} |\n", displayName(b.system), band, b.completed, b.trials);
    }
  }
  if (!s.failed.empty()) {
    md +=
        "\n## Failed trials\n\n| Suite | Scenario | Seed | System | grasp attempts | room "
        "| why |\n|---|---|---|---|---|---|---|\n";
    for (const auto& f : s.failed) {
      const std::string room =
          !f.target_clearance_m ? std::string("-")
          : *f.target_clearance_m < 0
              ? fmt::format("overlaps {:.1f} mm", -1000.0 * *f.target_clearance_m)
              : fmt::format("{:.1f} mm", 1000.0 * *f.target_clearance_m);
      std::string why = f.reason.empty() ? f.state : f.reason;
      std::ranges::replace(why, '|', '/');
      std::ranges::replace(why, '\n', ' ');
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", f.suite, f.scenario, f.seed,
                        displayName(f.system), f.attempts, room, why);
    }
  }

  md += "\n## Targets\n\n";
  for (const auto& t : s.targets) {
    md += fmt::format("- {} {}: {}\n", !t.applicable ? "[n/a]" : (t.met ? "[met]" : "[not met]"),
                      t.name, t.detail.empty() ? "-" : t.detail);
  }
  md += fmt::format("\nWall time of the run: {:.0f} s.\n", s.wall_total_s);
  return md;
}

Expected<void> writeFig6Png(const PaperSummary& s, const std::string& path) {
  const int W = 900, H = 520, left = 80, right = 30, top = 50, bottom = 70;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = W - left - right, ph = H - top - bottom;
  double ymax = 1.0;
  for (const auto& c : s.scenarios) {
    if (c.suite == "table1" && c.completed) {
      ymax = std::max(ymax, c.traveled_mean_m + c.traveled_std_m);
    }
  }
  ymax = std::ceil(ymax);
  const auto py = [&](double v) { return top + ph - static_cast<int>(v / ymax * ph); };
  cv::rectangle(img, {left, top}, {left + pw, top + ph}, cv::Scalar(0, 0, 0), 1);
  const int ticks = static_cast<int>(ymax);
  for (int k = 0; k <= ticks; ++k) {
    const int y = py(k);
    if (k > 0 && k < ticks) cv::line(img, {left, y}, {left + pw, y}, cv::Scalar(225, 225, 225), 1);
    cv::putText(img, fmt::format("{}", k), {left - 25, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  // Baseline blue, RF-Grasp red (the paper's colours); OpenCV is BGR.
  const cv::Scalar colors[2] = {cv::Scalar(200, 90, 30), cv::Scalar(40, 40, 210)};
  const int group = pw / 6, bar = group / 4;
  for (int m = 0; m <= 5; ++m) {
    const int gx = left + m * group + group / 2;
    cv::putText(img, fmt::format("M={}", m), {gx - 18, top + ph + 22}, cv::FONT_HERSHEY_SIMPLEX,
                0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    int k = 0;
    for (System sys : {System::kBaseline, System::kRfGrasp}) {
      const int x0 = gx - bar - 2 + k * (bar + 4);
      const auto* c = find(s, "table1", m, sys);
      if (c && c->completed) {
        cv::rectangle(img, {x0, py(c->traveled_mean_m)}, {x0 + bar, py(0)}, colors[k], cv::FILLED);
        const int xc = x0 + bar / 2;
        const int y1 = py(std::max(0.0, c->traveled_mean_m - c->traveled_std_m));
        const int y2 = py(c->traveled_mean_m + c->traveled_std_m);
        cv::line(img, {xc, y1}, {xc, y2}, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        cv::line(img, {xc - 5, y1}, {xc + 5, y1}, cv::Scalar(0, 0, 0), 1);
        cv::line(img, {xc - 5, y2}, {xc + 5, y2}, cv::Scalar(0, 0, 0), 1);
      }
      ++k;
    }
  }
  cv::putText(img, "Traveled distance until grasp (m), completed trials, +- 1 std",
              {left, top - 18}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img, "number of large occlusions", {left + pw / 2 - 110, H - 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  int lx = left + pw - 200;
  for (int k = 0; k < 2; ++k) {
    cv::rectangle(img, {lx, top + 10 + 20 * k}, {lx + 14, top + 24 + 20 * k}, colors[k],
                  cv::FILLED);
    cv::putText(img, k == 0 ? "Baseline" : "RF-Grasp", {lx + 20, top + 23 + 20 * k},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  try {
    if (!cv::imwrite(path, img)) return fail(ErrorCode::kIo, "cannot write " + path);
  } catch (const cv::Exception& e) {
    return fail(ErrorCode::kIo, fmt::format("cannot write {}: {}", path, e.what()));
  }
  return {};
}

}  // namespace rfgrasp::bench
