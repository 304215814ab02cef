#include "core/config/yaml_reader.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::config {
namespace {

TEST(YamlReaderTest, ReadsValuesAndDefaults) {
  auto doc = parseYaml(
      "a: 1.5\nb: [1, 2, 3]\nc: {xyz: [1, 0, 0], rpy: [0, 0, 1.5707963267948966]}\n", "t.yaml");
  ASSERT_TRUE(doc);
  ErrorSink sink("t.yaml");
  MapReader r(sink, *doc, "");
  EXPECT_DOUBLE_EQ(r.number("a", 0.0), 1.5);
  EXPECT_DOUBLE_EQ(r.number("missing", 7.0), 7.0);
  EXPECT_TRUE(r.vec3("b", {}).isApprox(geometry::Vec3(1, 2, 3)));
  const geometry::Pose T = r.pose("c", geometry::Pose::Identity());
  EXPECT_TRUE((T.linear() * geometry::Vec3::UnitX()).isApprox(geometry::Vec3::UnitY(), 1e-12));
  r.finish();
  EXPECT_FALSE(sink.error.has_value());
}

TEST(YamlReaderTest, FirstErrorWins) {
  auto doc = parseYaml("a: x\nb: y\n", "t.yaml");
  ErrorSink sink("t.yaml");
  MapReader r(sink, *doc, "top");
  r.number("a", 0.0);
  r.number("b", 0.0);
  ASSERT_TRUE(sink.error);
  EXPECT_EQ(sink.error->message, "t.yaml: top.a: expected a number, got 'x'");
}

TEST(YamlReaderTest, AKeyThatIsAMappingIsAnErrorNotAThrow) {
  // Found by fuzz_cell_config: finish() converted every key to a string.
  auto doc = parseYaml("cell: {name: x, {max_connections: 8}: 1}\n", "t.yaml");
  ASSERT_TRUE(doc);
  ErrorSink sink("t.yaml");
  MapReader root(sink, *doc, "");
  MapReader cell = root.child("cell");
  cell.string("name", "");
  cell.finish();
  ASSERT_TRUE(sink.error);
  EXPECT_EQ(sink.error->message, "t.yaml: cell: expected plain keys, got 'a mapping'");
}

TEST(YamlReaderTest, ResolvePathKeepsAbsolute) {
  EXPECT_EQ(resolvePath("/etc/rfgrasp", "cells/a.yaml"), "/etc/rfgrasp/cells/a.yaml");
  EXPECT_EQ(resolvePath("/etc/rfgrasp", "/opt/x.yaml"), "/opt/x.yaml");
  EXPECT_EQ(resolvePath("a/b", "../c"), "a/c");
  EXPECT_EQ(resolvePath("a", ""), "");
}

}  // namespace
}  // namespace rfgrasp::config
