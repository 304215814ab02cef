#pragma once
// Where a calibration command writes (`--out`, else the config's `calibration` file), and the
// config line to add when the config does not name that file yet.

#include <ostream>
#include <string>

#include "core/common/error.hpp"
#include "core/config/cell_config.hpp"

namespace rfgrasp::tools {

/// `out_path`, else the config's calibration file; kInvalidArgument saying what to give when
/// neither names one.
Expected<std::string> calibrationTarget(const config::CellConfig& cfg, const std::string& out_path);

/// Prints where the result went and, unless the config already names that file, the line to add.
void printWrittenTo(const config::CellConfig& cfg, const std::string& path, std::ostream& out);

}  // namespace rfgrasp::tools
