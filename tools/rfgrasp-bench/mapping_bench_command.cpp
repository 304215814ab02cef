#include "tools/rfgrasp-bench/mapping_bench_command.hpp"

#include <iostream>
#include <memory>

#include "core/mapping/bench/mapping_bench.hpp"

namespace rfgrasp::bench {

void addMappingCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<mapping::bench::MappingBenchOptions>();
  auto json = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("mapping", "world model: integration, regions, accuracy, EDT");
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->add_option("--frames", options->frames, "frames integrated")->capture_default_str();
  cmd->add_option("--seed", options->seed, "scene seed")->capture_default_str();
  cmd->add_option("--voxel", options->map.voxel_size_m, "voxel size, m")->capture_default_str();
  cmd->add_option("--stride", options->map.pixel_stride, "pixel stride")->capture_default_str();
  cmd->callback([options, json, &exit_code] {
    const auto result = mapping::bench::runMappingBench(*options);
    if (!result) {
      std::cerr << "rfgrasp-bench mapping: " << result.error().message << "\n";
      exit_code = 1;
      return;
    }
    std::cout << (*json ? mapping::bench::toJson(*result) : mapping::bench::toText(*result))
              << "\n";
  });
}

}  // namespace rfgrasp::bench
