#pragma once
// `rfgrasp-bench rf`: RF localization accuracy, speed and in-hand verification over seeded
// random tag placements on the simulated table (open, under a cloth cover, inside a cardboard
// box, in piles among occluders), against the uncalibrated per-antenna-ranging baseline.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/error.hpp"

namespace rfgrasp::bench {

struct RfBenchOptions {
  int trials = 100;
  std::uint64_t seed = 1;
  bool json = false;
  std::string channel_file;     ///< empty: the default simulated channel (ideal world)
  std::string world = "ideal";  ///< ideal (sim/rf's RfChannel) or independent
  /// Effects of the independent world switched off, to see what each costs the localizer:
  /// multipath, cable, phase_centre, tag_circuit, drift, coupling, surfaces, noise.
  std::vector<std::string> without;
  /// Reads accumulate in cycles of `cycle_s` until the target has `min_reads` reads or
  /// `max_window_s` have passed (a reader keeps inventorying until it has enough data).
  double cycle_s = 1.0;
  int min_reads = 1200;
  double max_window_s = 8.0;
  double verify_cycle_s = 1.0;  ///< read cycle per step of the in-hand verification lift
  /// The engine's fix (rf::locateTag), measured beside the single window on fresh reads of each
  /// placement: more windows while its rms sigma is above `confident_sigma_m`.
  double confident_sigma_m = 0.005;
  int max_windows = 3;
};

/// Runs the benchmark and returns the report as JSON text (pretty or compact).
Expected<std::string> runRfBench(const RfBenchOptions& options);

/// Registers the `rf` subcommand; its callback sets `exit_code`.
void addRfCommand(CLI::App& app, int& exit_code);

}  // namespace rfgrasp::bench
