#pragma once
// `rfgrasp-calibrate rf`: the installation step that measures the antennas' phase offsets (and
// the table's reflection) from the reference tags of the cell config, through the cell's own
// reader, and writes them to the cell's calibration file; the daemon then starts from them
// without reading the reference tags again (they may be taken away).

#include <ostream>
#include <string>

#include "core/common/error.hpp"
#include "core/config/calibration_file.hpp"
#include "core/config/cell_config.hpp"
#include "core/hw/interfaces.hpp"

namespace rfgrasp::tools {

struct RfCalibrationOptions {
  double read_s = 6.0;  ///< one inventory of the reference tags
  /// Where to write; empty: the config's `calibration` file.
  std::string out_path;
};

/// A reference tag located again with the new calibration, from a second read.
struct ReferenceCheck {
  std::string epc_hex;
  double error_m = 0.0;  ///< distance from its configured place
  double sigma_m = 0.0;  ///< the fix's rms standard deviation
};

struct RfCalibrationResult {
  config::RfCalibration calibration;
  std::vector<ReferenceCheck> checks;
  std::string written_to;
};

/// Reads the reference tags through `reader`, fits the calibration, checks it on a second read
/// and writes it. Fails, saying what to fix, when the config lists no reference tag, names no
/// file to write, or a reference tag is not heard by enough antennas.
Expected<RfCalibrationResult> calibrateRf(const config::CellConfig& cfg, hw::RfReader& reader,
                                          const RfCalibrationOptions& options);

/// The result as a table, and the config line to add when the config names no file yet.
void printRfCalibration(const RfCalibrationResult& result, const config::CellConfig& cfg,
                        std::ostream& out);

}  // namespace rfgrasp::tools
