// The cell-config loader: any YAML text gives a config or an error naming what to fix.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/config/cell_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto cfg = rfgrasp::config::parseCellConfig(text, "fuzz.yaml", "/nonexistent");
  if (!cfg && cfg.error().message.empty()) __builtin_trap();
  return 0;
}
