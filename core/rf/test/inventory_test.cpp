#include "core/rf/inventory.hpp"

#include <gtest/gtest.h>

#include "core/rf/test/rf_test_cell.hpp"

namespace rfgrasp::rf {
namespace {

using geometry::Vec3;
using testing::poseAt;

TEST(InventoryTest, ListsEveryTagSeenWithPositionCountsAndClass) {
  testing::SimCell cell(sim::RfChannelConfig::defaults());
  const hw::Epc mug = *encodeSgtin96(*sgtinFromGtin("00614141123452", 7, 11));
  const hw::Epc box = *encodeSgtin96(*sgtinFromGtin("10614141000019", 7, 12));
  const hw::Epc shielded = *encodeSgtin96(*sgtinFromGtin("10614141000019", 7, 13));
  const Vec3 p_mug(0.5, 0.2, 0.03), p_box(0.9, -0.3, 0.06);
  cell.channel->setTags({{mug, poseAt(p_mug), std::nullopt},
                         {box, poseAt(p_box), std::nullopt},
                         {shielded, poseAt({0.7, 0.4, 0.02}), std::nullopt}});
  cell.channel->setOccluders(
      {{poseAt({0.7, 0.4, 0.05}), {0.06, 0.06, 0.06}, sim::Material::kMetal}});
  auto reads = cell.channel->readCycle(6.0);
  ASSERT_TRUE(reads.has_value());

  ClassCatalog catalog;
  ASSERT_TRUE(catalog.add({"mug", "00614141123452", ""}).has_value());
  const Inventory inv = takeInventory(*reads, *cell.localizer, &catalog);
  ASSERT_EQ(inv.items.size(), 2u);
  EXPECT_EQ(inv.find(shielded), nullptr);
  const InventoryItem* m = inv.find(mug);
  const InventoryItem* b = inv.find(box);
  ASSERT_NE(m, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(m->class_name, "mug");
  EXPECT_EQ(b->class_name, std::nullopt);
  ASSERT_TRUE(m->estimate.has_value());
  ASSERT_TRUE(b->estimate.has_value());
  EXPECT_LT((m->estimate->p_W - p_mug).norm(), 0.01);
  EXPECT_LT((b->estimate->p_W - p_box).norm(), 0.01);
  EXPECT_EQ(m->read_count + b->read_count, static_cast<int>(reads->size()));
  EXPECT_EQ(m->antenna_count, 4);
  EXPECT_LE(m->first_seen_s, m->last_seen_s);
  EXPECT_GE(m->first_seen_s, inv.window_start_s);
  EXPECT_LE(m->last_seen_s, inv.window_end_s);
  EXPECT_GT(m->peak_rssi_dbm, -84.0);
}

TEST(InventoryTest, EmptyWindowIsAnEmptyInventory) {
  testing::SimCell cell(testing::quietChannel());
  const Inventory inv = takeInventory({}, *cell.localizer);
  EXPECT_TRUE(inv.items.empty());
  EXPECT_EQ(inv.find(testing::epcOf(1)), nullptr);
}

}  // namespace
}  // namespace rfgrasp::rf
