#pragma once
// Everything a read window saw: per tag its located position, uncertainty and read statistics.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/rf/catalog.hpp"
#include "core/rf/localizer.hpp"

namespace rfgrasp::rf {

struct InventoryItem {
  hw::Epc epc{};
  int read_count = 0;
  int antenna_count = 0;
  hw::Timestamp first_seen_s = 0.0;
  hw::Timestamp last_seen_s = 0.0;
  double peak_rssi_dbm = -1e9;
  std::optional<TagEstimate> estimate;    ///< empty when localization failed
  std::optional<std::string> class_name;  ///< from the catalog, when one is given and matches
};

struct Inventory {
  hw::Timestamp window_start_s = 0.0;
  hw::Timestamp window_end_s = 0.0;
  std::vector<InventoryItem> items;  ///< in order of first read

  /// The item of `epc`, or nullptr when the window did not see it.
  [[nodiscard]] const InventoryItem* find(const hw::Epc& epc) const;
};

/// Builds the inventory of one read window. `catalog` may be null.
Inventory takeInventory(std::span<const hw::TagRead> reads, const Localizer& localizer,
                        const ClassCatalog* catalog = nullptr);

}  // namespace rfgrasp::rf
