// The scripted planner (scripted_planner.hpp) as a plugin for the loader's and the daemon's
// tests, configured from its params (horizon, step_rad, steps, fault_file); the build sets its
// version (TEST_PLANNER_VERSION) and, with TEST_PLANNER_FAIL_SELF_TEST, a failing self-test.
#include "core/config/yaml_reader.hpp"
#include "plugins/sdk/plugin_abi.hpp"
#include "plugins/testing/scripted_planner.hpp"

namespace {

class TestPlanner final : public rfgrasp::plugin::testing::ScriptedPlanner {
 public:
  TestPlanner() : ScriptedPlanner({}, TEST_PLANNER_VERSION) {}
  rfgrasp::Expected<void> configure(const rfgrasp::plugin::PlannerContext&,
                                    const std::string& params_yaml) override {
    auto doc = rfgrasp::config::parseYaml(params_yaml, "params");
    if (!doc) return std::unexpected(doc.error());
    rfgrasp::config::ErrorSink sink("params");
    rfgrasp::config::MapReader r(sink, *doc, "");
    script_.horizon = r.integer("horizon", script_.horizon, rfgrasp::config::inRange(1, 50));
    script_.step_rad = r.number("step_rad", script_.step_rad, rfgrasp::config::inRange(-0.1, 0.1));
    script_.steps = r.integer("steps", script_.steps, rfgrasp::config::inRange(0, 1000));
    script_.fault_file = r.string("fault_file", script_.fault_file);
    r.finish();
    if (sink.error) return std::unexpected(*sink.error);
    return {};
  }
  rfgrasp::Expected<void> selfTest() override {
#ifdef TEST_PLANNER_FAIL_SELF_TEST
    return rfgrasp::fail(rfgrasp::ErrorCode::kInternal, "canned problem gave a wrong answer");
#else
    return {};
#endif
  }
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_PLANNER, TestPlanner, rfgrasp::plugin::Planner, "test_planner",
                      TEST_PLANNER_VERSION)
