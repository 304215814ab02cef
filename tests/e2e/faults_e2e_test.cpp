// End to end: faults inside the cell, each ending in a defined state: the task failed with its
// reason, the arm still, the daemon serving. Devices of the simulated cell fail on cue
// (sim.faults); a planner that throws fails its task and nothing else; one that hangs fails its
// task at the call budget, marks its slot unhealthy (GET /v1/plugins, /readyz) and is replaced
// by a reload.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/e2e/daemon_fixture.hpp"

namespace rfgrasp::e2e {
namespace {

using nlohmann::json;

class PlannerFaultE2eTest : public DaemonE2eTest {
 protected:
  std::filesystem::path faultFile() const { return dir_ / "planner.fault"; }
  CellOptions cellOptions() const override {
    CellOptions o;
    o.planner = "test_planner_v1";
    o.planner_params = "{fault_file: " + faultFile().string() + ", steps: 2}";
    o.plugins_extra = "call_budget_s: 1.0";
    return o;
  }
  void setFault(const std::string& fault) const { std::ofstream(faultFile()) << fault << "\n"; }
  json runRetrieve() const {
    const std::string id =
        daemon_->submit({{"kind", "retrieve"}, {"epc", kTargetEpc}, {"max_grasp_attempts", 3}});
    EXPECT_FALSE(id.empty());
    return daemon_->waitTask(id, 240, finished);
  }
  json plannerSlot() const {
    const json all = json::parse(daemon_->get("/v1/plugins")->body);
    for (const auto& p : all["plugins"]) {
      if (p["slot"] == "planner") return p;
    }
    return json::object();
  }
};

TEST_F(PlannerFaultE2eTest, APlannerThatThrowsFailsItsTaskAndTheCellServesOn) {
  setFault("throw");
  const json failed = runRetrieve();
  EXPECT_EQ(failed.value("state", ""), "failed") << failed.dump(2);
  EXPECT_EQ(failed.value("failure_reason", ""),
            "planner: planner plan() threw: test planner fault");
  EXPECT_EQ(json::parse(daemon_->get("/v1/cell")->body)["mode"], "idle");
  EXPECT_TRUE(plannerSlot()["healthy"].get<bool>());
  setFault("none");
  const json ok = runRetrieve();
  EXPECT_EQ(ok.value("state", ""), "succeeded") << ok.dump(2);
}

TEST_F(PlannerFaultE2eTest, APlannerThatHangsFailsAtItsBudgetUntilAReloadReplacesIt) {
  setFault("hang");
  const json failed = runRetrieve();
  EXPECT_EQ(failed.value("state", ""), "failed") << failed.dump(2);
  EXPECT_EQ(failed.value("failure_reason", ""),
            "planner: planner plan() ran past its budget of 1 s; the slot is marked unhealthy "
            "until a reload");
  const json slot = plannerSlot();
  EXPECT_FALSE(slot["healthy"].get<bool>()) << slot.dump();
  EXPECT_EQ(slot.value("problem", ""), "plan() ran past its budget of 1 s");
  EXPECT_EQ(daemon_->get("/readyz")->status, 503);
  EXPECT_EQ(daemon_->get("/healthz")->status, 200);  // alive: only the slot is unhealthy
  // Until a reload, a task meets the unhealthy slot at once.
  setFault("none");
  const json refused = runRetrieve();
  EXPECT_EQ(refused.value("failure_reason", ""),
            "planner: the planner slot is unhealthy (plan() ran past its budget of 1 s); "
            "reload it");
  auto reload = daemon_->post("/v1/plugins/planner/reload");
  ASSERT_TRUE(reload);
  ASSERT_EQ(reload->status, 200) << reload->body;
  EXPECT_TRUE(plannerSlot()["healthy"].get<bool>());
  EXPECT_EQ(daemon_->get("/readyz")->status, 200);
  const json ok = runRetrieve();
  EXPECT_EQ(ok.value("state", ""), "succeeded") << ok.dump(2);
}

struct DeviceFault {
  const char* name;
  const char* sim_faults;  ///< the sim.faults map
  const char* reason;      ///< what the task's failure_reason says
  const char* mode;        ///< the cell's mode after it
};

class DeviceFaultE2eTest : public DaemonE2eTest, public ::testing::WithParamInterface<DeviceFault> {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o;
    o.sim_extra = std::string("faults: ") + GetParam().sim_faults;
    return o;
  }
};

TEST_P(DeviceFaultE2eTest, TheTaskFailsSayingWhyTheArmStaysStillAndTheDaemonServes) {
  const std::string id =
      daemon_->submit({{"kind", "retrieve"}, {"epc", kTargetEpc}, {"max_grasp_attempts", 3}});
  ASSERT_FALSE(id.empty());
  const json t = daemon_->waitTask(id, 240, finished);
  EXPECT_EQ(t.value("state", ""), "failed") << t.dump(2);
  EXPECT_NE(t.value("failure_reason", "").find(GetParam().reason), std::string::npos)
      << t.value("failure_reason", "");
  const json a = json::parse(daemon_->get("/v1/cell")->body);
  EXPECT_EQ(a["mode"], GetParam().mode) << a.dump();
  EXPECT_FALSE(a.contains("running_task")) << a.dump();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const json b = json::parse(daemon_->get("/v1/cell")->body);
  EXPECT_EQ(a["q_rad"], b["q_rad"]);  // the arm does not move on its own
  auto health = daemon_->get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

INSTANTIATE_TEST_SUITE_P(
    SimFaults, DeviceFaultE2eTest,
    ::testing::Values(DeviceFault{"CameraGivesNoFrames", "{camera_after_frames: 0}",
                                  "camera delivered no frame", "fault"},
                      DeviceFault{"ReaderDisconnects", "{reader_after_cycles: 0}",
                                  "RF reader did not answer", "fault"},
                      DeviceFault{"ReaderHearsNothing", "{reader_after_cycles: 0, reader: silent}",
                                  "3034257BF400B7800000002A", "idle"},
                      DeviceFault{"GripperFaults", "{gripper_after_closes: 0}", "gripper fault",
                                  "fault"}),
    [](const ::testing::TestParamInfo<DeviceFault>& param_info) {
      return std::string(param_info.param.name);
    });

}  // namespace
}  // namespace rfgrasp::e2e
