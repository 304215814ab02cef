// End to end on the emulated real cell, the suite the simulated cell runs (task_suite.hpp):
// inventory, sort, cancel mid-motion and a protective stop backed out of, every device behind
// its protocol. Then the faults a real cell's devices have, injected at the emulators'
// protocols: a reader that goes off the network mid-task and a camera that stops publishing;
// each fails its task saying why, leaves the arm still, and /readyz names the device.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/e2e/daemon_fixture.hpp"
#include "tests/e2e/task_suite.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;

class EmulatedSuiteE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override { return emulatedRealCell(); }
};

TEST_F(EmulatedSuiteE2eTest, InventoryLocatesTheTagsThroughTheLlrpReader) {
  auto ready = daemon_->get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 200) << ready->body;
  expectInventoryOfOpenBlock(*daemon_);
}

TEST_F(EmulatedSuiteE2eTest, CancelWhileTheArmMovesStopsItThroughTheControlProgram) {
  expectCancelStopsTheArm(*daemon_);
}

TEST_F(EmulatedSuiteE2eTest, AProtectiveStopIsUnlockedBackedOutOfAndTheTaskGoesOn) {
  expectAProtectiveStopBackedOutOf(*daemon_);
}

class EmulatedSortE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o = emulatedRealCell();
    o.scenario = "sort-open-table.yaml";
    o.catalog = scenarioPath("sort-open-table.catalog.yaml");
    return o;
  }
};

TEST_F(EmulatedSortE2eTest, SortPlacesEveryItemOfTheClassAndLeavesTheOthers) {
  expectSortOfTheGreenBlocks(*daemon_);
}

struct EmulatedFault {
  const char* name;
  const char* sim_faults;  ///< the sim.faults map
  const char* reason;      ///< in the task's failure_reason
  const char* not_ready;   ///< in /readyz's detail afterwards
};

class EmulatedFaultE2eTest : public DaemonE2eTest,
                             public ::testing::WithParamInterface<EmulatedFault> {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o = emulatedRealCell();
    o.sim_extra = std::string("faults: ") + GetParam().sim_faults;
    return o;
  }
};

TEST_P(EmulatedFaultE2eTest, TheTaskFailsSayingWhyTheArmStopsAndReadyzNamesTheDevice) {
  const std::string id =
      daemon_->submit({{"kind", "retrieve"}, {"epc", kTargetEpc}, {"max_grasp_attempts", 3}});
  ASSERT_FALSE(id.empty());
  const json t = daemon_->waitTask(id, 240, finished);
  EXPECT_EQ(t.value("state", ""), "failed") << t.dump(2);
  EXPECT_NE(t.value("failure_reason", "").find(GetParam().reason), std::string::npos)
      << t.value("failure_reason", "");
  const json a = json::parse(daemon_->get("/v1/cell")->body);
  EXPECT_FALSE(a.contains("running_task")) << a.dump();
  expectArmStill(*daemon_, a, "the fault");
  // Not ready, and (once the camera has been silent past its staleness limit) naming the
  // device rather than the cell's fault.
  std::string detail;
  for (int i = 0; i < 50 && detail.find(GetParam().not_ready) == std::string::npos; ++i) {
    auto ready = daemon_->get("/readyz");
    ASSERT_TRUE(ready);
    ASSERT_EQ(ready->status, 503) << ready->body;
    detail = ready->body;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_NE(detail.find(GetParam().not_ready), std::string::npos) << detail;
  EXPECT_EQ(daemon_->get("/healthz")->status, 200);  // alive: the daemon serves on
}

INSTANTIATE_TEST_SUITE_P(
    EmulatorFaults, EmulatedFaultE2eTest,
    ::testing::Values(EmulatedFault{"ReaderGoesOffTheNetwork", "{reader_after_cycles: 6}",
                                    "RF reader", "RF reader: not connected"},
                      EmulatedFault{"CameraStopsPublishing", "{camera_after_frames: 0}", "camera",
                                    "camera: no frame"}),
    [](const ::testing::TestParamInfo<EmulatedFault>& param_info) {
      return std::string(param_info.param.name);
    });

}  // namespace
}  // namespace rfgrasp::e2e
