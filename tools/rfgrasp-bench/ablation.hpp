#pragma once
// RF-Grasp taken apart for `rfgrasp-bench paper --ablation`: each variant changes one part of
// RF-Grasp and runs it alone (the baseline is the regular run's), so its Table I shows what
// that part is worth.
//   untrained     the grasp policy's filters as they are, its Q-network freshly initialised
//   fixed_view    no exploration: the grasp is decided from the view above the RF fix alone
//   no_attention  the network chooses anywhere in its crop: no RF mask or kernel

#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/config/cell_config.hpp"

namespace rfgrasp::bench {

/// The variants' names, "none" first.
const std::vector<std::string>& ablationNames();

/// Changes `cfg` (the RF-Grasp system's plugins' params and engine settings) as `name` says;
/// files it needs (the untrained network) are written into `work_dir`. An unknown name is an
/// error that lists the known ones.
Expected<void> applyAblation(const std::string& name, config::CellConfig& cfg,
                             const std::string& work_dir);

/// `yaml` (a plugin's params mapping) with `key` set to `value_yaml` (YAML text).
Expected<std::string> withParam(const std::string& yaml, const std::string& key,
                                const std::string& value_yaml);

}  // namespace rfgrasp::bench
