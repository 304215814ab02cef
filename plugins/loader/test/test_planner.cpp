// A minimal planner for loader and engine tests: stands still (u = 0) by default; with step_rad
// its waypoints turn the base joint by step_rad more each, and with steps it terminates after
// that many plans. With fault_file, each plan() reads that file: "throw" makes it throw,
// "hang" makes it block (for an hour), anything else or no file plans as usual, so that a test
// can make a loaded planner misbehave and behave again.
#include <chrono>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/config/yaml_reader.hpp"
#include "plugins/sdk/planner.hpp"
#include "plugins/sdk/plugin_abi.hpp"

namespace {

class TestPlanner final : public rfgrasp::plugin::Planner {
 public:
  rfgrasp::Expected<void> configure(const rfgrasp::plugin::PlannerContext&,
                                    const std::string& params_yaml) override {
    auto doc = rfgrasp::config::parseYaml(params_yaml, "params");
    if (!doc) return std::unexpected(doc.error());
    rfgrasp::config::ErrorSink sink("params");
    rfgrasp::config::MapReader r(sink, *doc, "");
    horizon_ = r.integer("horizon", horizon_, rfgrasp::config::inRange(1, 50));
    step_rad_ = r.number("step_rad", step_rad_, rfgrasp::config::inRange(-0.1, 0.1));
    steps_ = r.integer("steps", steps_, rfgrasp::config::inRange(0, 1000));
    fault_file_ = r.string("fault_file", fault_file_);
    r.finish();
    if (sink.error) return std::unexpected(*sink.error);
    return {};
  }
  rfgrasp::plugin::PlanResult plan(const rfgrasp::plugin::PlanRequest& request) override {
    if (!fault_file_.empty()) {
      std::ifstream f(fault_file_);
      std::string fault;
      f >> fault;
      if (fault == "throw") throw std::runtime_error("test planner fault");
      if (fault == "hang") std::this_thread::sleep_for(std::chrono::hours(1));
    }
    rfgrasp::plugin::PlanResult r;
    if (steps_ > 0 && planned_ >= steps_) {
      r.outcome = rfgrasp::plugin::PlanOutcome::kTerminated;
      r.termination = rfgrasp::plugin::Termination::kTagVisible;
      return r;
    }
    ++planned_;
    r.outcome = rfgrasp::plugin::PlanOutcome::kStep;
    r.waypoints.assign(horizon_, request.snapshot->q);
    for (int k = 0; k < horizon_; ++k) r.waypoints[k][0] += (k + 1) * step_rad_;
    r.message = TEST_PLANNER_VERSION;
    return r;
  }
  rfgrasp::Expected<void> selfTest() override {
#ifdef TEST_PLANNER_FAIL_SELF_TEST
    return rfgrasp::fail(rfgrasp::ErrorCode::kInternal, "canned problem gave a wrong answer");
#else
    return {};
#endif
  }

 private:
  int horizon_ = 5;
  double step_rad_ = 0.0;
  int steps_ = 0;
  int planned_ = 0;  // plans that returned a step
  std::string fault_file_;
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_PLANNER, TestPlanner, rfgrasp::plugin::Planner,
                      "test_planner", TEST_PLANNER_VERSION)
