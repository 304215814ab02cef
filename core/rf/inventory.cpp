#include "core/rf/inventory.hpp"

#include <algorithm>
#include <map>

namespace rfgrasp::rf {

const InventoryItem* Inventory::find(const hw::Epc& epc) const {
  const auto it = std::find_if(items.begin(), items.end(),
                               [&](const InventoryItem& i) { return i.epc == epc; });
  return it == items.end() ? nullptr : &*it;
}

Inventory takeInventory(std::span<const hw::TagRead> reads, const Localizer& localizer,
                        const ClassCatalog* catalog) {
  Inventory inv;
  if (reads.empty()) return inv;
  inv.window_start_s = reads.front().stamp_s;
  inv.window_end_s = reads.front().stamp_s;
  std::map<hw::Epc, std::vector<hw::TagRead>> by_tag;
  std::vector<hw::Epc> order;
  for (const auto& r : reads) {
    inv.window_start_s = std::min(inv.window_start_s, r.stamp_s);
    inv.window_end_s = std::max(inv.window_end_s, r.stamp_s);
    auto& v = by_tag[r.epc];
    if (v.empty()) order.push_back(r.epc);
    v.push_back(r);
  }
  for (const auto& epc : order) {
    const auto& tag_reads = by_tag[epc];
    InventoryItem item;
    item.epc = epc;
    item.read_count = static_cast<int>(tag_reads.size());
    item.first_seen_s = tag_reads.front().stamp_s;
    item.last_seen_s = tag_reads.front().stamp_s;
    std::vector<int> ports;
    for (const auto& r : tag_reads) {
      item.first_seen_s = std::min(item.first_seen_s, r.stamp_s);
      item.last_seen_s = std::max(item.last_seen_s, r.stamp_s);
      item.peak_rssi_dbm = std::max(item.peak_rssi_dbm, r.rssi_dbm);
      if (std::find(ports.begin(), ports.end(), r.antenna) == ports.end()) {
        ports.push_back(r.antenna);
      }
    }
    item.antenna_count = static_cast<int>(ports.size());
    if (auto est = localizer.localize(tag_reads)) item.estimate = *est;
    if (catalog != nullptr) item.class_name = catalog->classify(epc);
    inv.items.push_back(std::move(item));
  }
  return inv;
}

}  // namespace rfgrasp::rf
