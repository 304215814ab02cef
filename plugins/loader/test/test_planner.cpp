// A minimal planner for loader tests: stands still (u = 0), with a parameter to validate.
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
    r.finish();
    if (sink.error) return std::unexpected(*sink.error);
    return {};
  }
  rfgrasp::plugin::PlanResult plan(const rfgrasp::plugin::PlanRequest& request) override {
    rfgrasp::plugin::PlanResult r;
    r.outcome = rfgrasp::plugin::PlanOutcome::kStep;
    r.waypoints.assign(horizon_, request.snapshot->q);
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
};

}  // namespace

RFGRASP_EXPORT_PLUGIN(RFGRASP_PLUGIN_PLANNER, TestPlanner, rfgrasp::plugin::Planner,
                      "test_planner", TEST_PLANNER_VERSION)
