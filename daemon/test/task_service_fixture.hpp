#pragma once
// The task service over a journal in a temporary folder, with the scripted runner, cell and
// plugins of fakes.hpp; open() again (after service_.reset()) is a daemon restart.

#include <gtest/gtest.h>

#include <filesystem>

#include "daemon/test/fakes.hpp"

namespace rfgrasp::daemon::testing {

inline engine::TaskSpec retrieve(const std::string& epc_suffix, int priority = 0) {
  engine::TaskSpec s;
  s.epc_hex = "3034257BF7194E400000000" + epc_suffix;
  s.priority = priority;
  return s;
}

class TaskServiceTest : public ::testing::Test {
 protected:
  /// The service's options: a test cell's, the rest as defaulted.
  virtual TaskServiceOptions options() const {
    TaskServiceOptions o;
    o.cell_name = "test-cell";
    return o;
  }
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("rfgrasp-svc-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    open();
  }
  void TearDown() override {
    service_.reset();
    journal_.reset();
    std::filesystem::remove_all(dir_);
  }
  void open() {
    journal_ = std::move(*Journal::open((dir_ / "journal.db").string()));
    service_ = std::make_unique<TaskService>(*journal_, runner_, cell_, plugins_, options());
    ASSERT_TRUE(service_->start());
  }
  api::TaskRecord waitFinal(const std::string& id) {
    for (int i = 0; i < 500; ++i) {
      auto t = service_->task(id);
      if (t && engine::isFinal(t->state)) return *t;
      service_->waitIdle(0.02);
    }
    return *service_->task(id);
  }
  std::filesystem::path dir_;
  testing::ScriptedRunner runner_;
  testing::FakeCell cell_;
  testing::FakePlugins plugins_;
  std::unique_ptr<Journal> journal_;
  std::unique_ptr<TaskService> service_;
};

}  // namespace rfgrasp::daemon::testing
