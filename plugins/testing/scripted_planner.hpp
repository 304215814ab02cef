#pragma once
// A scripted planner for the engine's and the loader's tests, in-process and as a plugin
// (plugins/test_planner.cpp): stands still (u = 0) by default; with step_rad its waypoints turn
// the base joint by step_rad more each, and with steps it terminates (tag visible) after that
// many plans. With fault_file, each plan() reads that file: "throw" makes it throw, "hang"
// makes it block (for an hour), "fail" makes it fail, anything else or no file plans as usual,
// so that a test can make a loaded planner misbehave and behave again.

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "plugins/sdk/planner.hpp"

namespace rfgrasp::plugin::testing {

struct PlannerScript {
  int horizon = 5;
  double step_rad = 0.0;
  int steps = 0;  ///< plans before it terminates (0: never)
  std::string fault_file = {};
};

class ScriptedPlanner : public Planner {
 public:
  explicit ScriptedPlanner(PlannerScript script = {}, std::string version = "1.0.0")
      : script_(std::move(script)), version_(std::move(version)) {}

  Expected<void> configure(const PlannerContext&, const std::string&) override { return {}; }
  PlanResult plan(const PlanRequest& request) override {
    PlanResult r;
    if (!script_.fault_file.empty()) {
      std::ifstream f(script_.fault_file);
      std::string fault;
      f >> fault;
      if (fault == "throw") throw std::runtime_error("test planner fault");
      if (fault == "hang") std::this_thread::sleep_for(std::chrono::hours(1));
      if (fault == "fail") {
        r.outcome = PlanOutcome::kFailed;
        r.message = "test planner failure";
        return r;
      }
    }
    ++plans_;
    if (script_.steps > 0 && planned_ >= script_.steps) {
      r.outcome = PlanOutcome::kTerminated;
      r.termination = Termination::kTagVisible;
      return r;
    }
    ++planned_;
    r.outcome = PlanOutcome::kStep;
    r.waypoints.assign(script_.horizon, request.snapshot->q);
    for (int k = 0; k < script_.horizon; ++k) r.waypoints[k][0] += (k + 1) * script_.step_rad;
    r.message = version_;
    return r;
  }
  Expected<void> selfTest() override { return {}; }

  [[nodiscard]] int plans() const { return plans_; }

 protected:
  PlannerScript script_;
  std::string version_;

 private:
  int planned_ = 0;  // plans that returned a step
  int plans_ = 0;    // plan() calls that got past the fault file
};

}  // namespace rfgrasp::plugin::testing
