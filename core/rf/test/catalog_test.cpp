#include "core/rf/catalog.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/rf/epc.hpp"

namespace rfgrasp::rf {
namespace {

hw::Epc sgtin(const char* gtin, std::uint64_t serial) {
  return *encodeSgtin96(*sgtinFromGtin(gtin, 7, serial));
}

TEST(CatalogTest, ClassifiesByGtinThenByPattern) {
  auto cat = parseClassCatalog(R"(
classes:
  - {name: mug, gtin: "00614141123452"}
  - {name: anything_sgtin, epc_pattern: "30*"}
  - {name: impinj_monza, epc_pattern: "E28011?06000*"}
  - {name: exact, epc_pattern: "E2801160600002054CC2096F"}
)",
                               "catalog.yaml");
  ASSERT_TRUE(cat.has_value()) << cat.error().message;
  EXPECT_EQ(cat->classify(sgtin("00614141123452", 5)), "mug");
  // Another GTIN: only the pattern rule matches.
  EXPECT_EQ(cat->classify(sgtin("10614141000019", 5)), "anything_sgtin");
  EXPECT_EQ(cat->classify(*parseEpcHex("E2801170600002054CC2096F")), "impinj_monza");
  EXPECT_EQ(cat->classify(*parseEpcHex("E2801160600002054CC2096F")), "impinj_monza");
  EXPECT_EQ(cat->classify(*parseEpcHex("E2001160600002054CC2096F")), std::nullopt);
}

TEST(CatalogTest, PatternMatching) {
  const auto epc = *parseEpcHex("E2801160600002054CC2096F");
  EXPECT_TRUE(matchesEpcPattern("*", epc));
  EXPECT_TRUE(matchesEpcPattern("e28*", epc));
  EXPECT_TRUE(matchesEpcPattern("E2801160600002054CC2096?", epc));
  EXPECT_FALSE(matchesEpcPattern("E2801160600002054CC2096", epc));  // too short without '*'
  EXPECT_FALSE(matchesEpcPattern("E3*", epc));
}

TEST(CatalogTest, InvalidRulesAreRefusedWithTheirPlace) {
  struct Case {
    const char* yaml;
    const char* expected;
  };
  const Case cases[] = {
      {"classes: 3", "catalog.yaml: key 'classes' must be a list"},
      {"other: []", "catalog.yaml: key 'classes' must be a list"},
      {"classes: [{name: a, gtin: \"00614141123453\"}]",
       "catalog.yaml: classes[0]: GTIN '00614141123453' has check digit 3"},
      {"classes: [{name: a}]", "classes[0]: class 'a' needs exactly one of gtin and epc_pattern"},
      {"classes: [{name: a, gtin: \"00614141123452\", epc_pattern: \"30*\"}]",
       "needs exactly one of"},
      {"classes: [{name: a, epc_pattern: \"3G*\"}]", "has 'G' at position 1"},
      {"classes: [{name: a, epc_pattern: \"30\"}]", "has 2 digits; expected 24"},
      {"classes: [{gtin: \"00614141123452\"}]", "class name is empty"},
      {"classes: [{name: a, colour: red}]", "classes[0]: unknown key 'colour'"},
      {"classes: [oops]", "classes[0]: expected a map"},
      {"classes: [", "catalog.yaml: not valid YAML"},
  };
  for (const auto& c : cases) {
    auto r = parseClassCatalog(c.yaml, "catalog.yaml");
    ASSERT_FALSE(r.has_value()) << c.yaml;
    EXPECT_EQ(r.error().code, ErrorCode::kParse);
    EXPECT_NE(r.error().message.find(c.expected), std::string::npos) << r.error().message;
  }
}

TEST(CatalogTest, LoadsFromFile) {
  const auto path = (std::filesystem::path(::testing::TempDir()) / "catalog_test.yaml").string();
  {
    std::ofstream out(path);
    out << "classes:\n  - {name: mug, gtin: \"00614141123452\"}\n";
  }
  auto cat = loadClassCatalog(path);
  ASSERT_TRUE(cat.has_value()) << cat.error().message;
  EXPECT_EQ(cat->rules().size(), 1u);
  std::filesystem::remove(path);
  auto missing = loadClassCatalog(path);
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find(path), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::rf
