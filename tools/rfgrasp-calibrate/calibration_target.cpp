#include "tools/rfgrasp-calibrate/calibration_target.hpp"

#include <fmt/format.h>

#include <filesystem>

namespace rfgrasp::tools {

Expected<std::string> calibrationTarget(const config::CellConfig& cfg,
                                        const std::string& out_path) {
  const std::string path = out_path.empty() ? cfg.calibration_path : out_path;
  if (path.empty()) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("{} names no calibration file; give --out FILE (and add "
                            "`calibration: FILE` to the config)",
                            cfg.source_path));
  }
  return path;
}

void printWrittenTo(const config::CellConfig& cfg, const std::string& path, std::ostream& out) {
  out << "written to " << path << "\n";
  namespace fs = std::filesystem;
  if (cfg.calibration_path.empty() ||
      fs::weakly_canonical(cfg.calibration_path) != fs::weakly_canonical(path)) {
    out << "add to " << cfg.source_path << ":  calibration: " << path << "\n";
  }
}

}  // namespace rfgrasp::tools
