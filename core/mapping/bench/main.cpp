// rfgrasp-mapping-bench [--json] [--frames N] [--seed S] [--voxel M] [--stride K]
// Runs the mapping benchmark (mapping_bench.hpp) and prints its numbers.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "core/mapping/bench/mapping_bench.hpp"

int main(int argc, char** argv) {
  rfgrasp::mapping::bench::MappingBenchOptions options;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "rfgrasp-mapping-bench: %s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--json")
      json = true;
    else if (a == "--frames")
      options.frames = std::atoi(next());
    else if (a == "--seed")
      options.seed = std::strtoull(next(), nullptr, 10);
    else if (a == "--voxel")
      options.map.voxel_size_m = std::atof(next());
    else if (a == "--stride")
      options.map.pixel_stride = std::atoi(next());
    else if (a == "--baseline-frames")
      options.baseline_frames = std::atoi(next());
    else if (a == "--noise")
      options.noise_sigma_m = std::atof(next());
    else if (a == "-h" || a == "--help") {
      std::printf(
          "usage: rfgrasp-mapping-bench [--json] [--frames N] [--baseline-frames N] [--seed S]\n"
          "                             [--voxel M] [--stride K] [--noise SIGMA_M]\n");
      return 0;
    } else {
      std::fprintf(stderr, "rfgrasp-mapping-bench: unknown argument '%s' (try --help)\n", argv[i]);
      return 2;
    }
  }
  const auto result = rfgrasp::mapping::bench::runMappingBench(options);
  if (!result) {
    std::fprintf(stderr, "rfgrasp-mapping-bench: %s\n", result.error().message.c_str());
    return 1;
  }
  const std::string out = json ? rfgrasp::mapping::bench::toJson(*result) + "\n"
                               : rfgrasp::mapping::bench::toText(*result);
  std::fputs(out.c_str(), stdout);
  return 0;
}
