#pragma once
// One daemon per data folder: an advisory lock (flock) on <data-dir>/rfgraspd.lock, taken
// before the journal is opened and held for the process's life. The kernel drops it when the
// process dies, however it dies, so a kill -9 leaves nothing to clean up. The file holds the
// holder's pid, for the message a second daemon prints.

#include <memory>
#include <string>

#include "core/common/error.hpp"

namespace rfgrasp::daemon {

class DataDirLock {
 public:
  /// Takes the lock; kFailedPrecondition naming the holder's pid when another process has it.
  static Expected<std::unique_ptr<DataDirLock>> acquire(const std::string& data_dir);
  ~DataDirLock();
  DataDirLock(const DataDirLock&) = delete;
  DataDirLock& operator=(const DataDirLock&) = delete;

 private:
  explicit DataDirLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace rfgrasp::daemon
