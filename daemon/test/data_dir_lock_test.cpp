#include "daemon/data_dir_lock.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

namespace rfgrasp::daemon {
namespace {

TEST(DataDirLockTest, ASecondHolderIsRefusedWithTheFirstOnesPidUntilItLetsGo) {
  const auto dir = std::filesystem::temp_directory_path() / "rfgrasp-lock-test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    auto first = DataDirLock::acquire(dir.string());
    ASSERT_TRUE(first) << first.error().message;
    auto second = DataDirLock::acquire(dir.string());
    ASSERT_FALSE(second);
    EXPECT_EQ(second.error().code, ErrorCode::kFailedPrecondition);
    EXPECT_EQ(second.error().message,
              "the data folder '" + dir.string() + "' is in use by another rfgraspd (pid " +
                  std::to_string(::getpid()) + "); stop it or give this one another --data-dir");
  }
  EXPECT_TRUE(DataDirLock::acquire(dir.string()));
  auto missing = DataDirLock::acquire((dir / "no" / "such").string());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rfgrasp::daemon
