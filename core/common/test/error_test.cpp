#include "core/common/error.hpp"

#include <gtest/gtest.h>

namespace rfgrasp {
namespace {

Expected<int> parsePositive(int v) {
  if (v <= 0) return fail(ErrorCode::kInvalidArgument, "expected a positive number");
  return v;
}

TEST(ErrorTest, ExpectedCarriesValueOrError) {
  EXPECT_EQ(*parsePositive(3), 3);
  auto bad = parsePositive(-1);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(bad.error().withContext("cell.yaml: camera.fx").message,
            "cell.yaml: camera.fx: expected a positive number");
}

TEST(ErrorTest, CodesHaveStableNames) {
  EXPECT_EQ(toString(ErrorCode::kNotFound), "not_found");
  EXPECT_EQ(toString(ErrorCode::kUnreachable), "unreachable");
}

TEST(ErrorDeathTest, CheckAbortsWithMessage) {
  EXPECT_DEATH(RFGRASP_CHECK(1 == 2, "one is not two"), "one is not two");
}

}  // namespace
}  // namespace rfgrasp
