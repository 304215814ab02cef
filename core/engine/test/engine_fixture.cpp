#include "core/engine/test/engine_fixture.hpp"

#include "core/engine/engine_config.hpp"
#include "sim/scene/scenario_yaml.hpp"

namespace rfgrasp::engine::testing {

void RecordingObserver::onPhase(Phase phase) {
  phases.push_back(phase);
  if (on_phase) on_phase(phase);
}

void RecordingObserver::onEvent(const Event& event) { events.push_back(event); }

std::vector<std::string> RecordingObserver::types() const {
  std::vector<std::string> out;
  for (const auto& e : events) out.emplace_back(eventType(e));
  return out;
}

// The simulated reader, with the test's rewrite of every cycle.
class EngineTest::Reader final : public hw::RfReader {
 public:
  Reader(hw::RfReader& inner, EngineTest& test) : inner_(inner), test_(test) {}
  [[nodiscard]] std::vector<hw::AntennaInfo> antennas() const override { return inner_.antennas(); }
  Expected<std::vector<hw::TagRead>> readCycle(double duration_s) override {
    auto reads = inner_.readCycle(duration_s);
    if (reads && test_.rewrite_reads) test_.rewrite_reads(*reads);
    return reads;
  }

 private:
  hw::RfReader& inner_;
  EngineTest& test_;
};

namespace {
const char* kCellYaml = R"(cell: {name: engine-test, hardware: sim}
robot:
  urdf: @SRC@/configs/robots/ur5e_cell.urdf
  home_q_rad: [3.14159, -1.2, 1.0, -1.37, -1.57, 0.0]
rf:
  reference_tags:
    - {epc: "E28011700000020000000001", p_W: [0.30, -0.55, 0.0]}
    - {epc: "E28011700000020000000002", p_W: [0.95, 0.45, 0.12]}
    - {epc: "E28011700000020000000003", p_W: [0.55, 0.15, 0.22]}
)";
}  // namespace

EngineConfig EngineTest::engineConfigOfCell() const {
  return engineConfig(sim::withSceneBins(config_, sim_->scene()));
}

void EngineTest::build(const std::string& scenario, std::shared_ptr<plugin::Planner> planner,
                       std::shared_ptr<plugin::GraspPolicy> policy) {
  std::string yaml = kCellYaml;
  yaml.replace(yaml.find("@SRC@"), 5, RFGRASP_SOURCE_DIR);
  auto cfg = config::parseCellConfig(yaml, "engine-test.yaml", RFGRASP_SOURCE_DIR);
  ASSERT_TRUE(cfg) << cfg.error().message;
  config_ = *cfg;
  auto robot = loadRobot(config_);
  ASSERT_TRUE(robot) << robot.error().message;
  robot_ = *robot;
  auto scene =
      sim::loadScenarioFile(std::string(RFGRASP_SOURCE_DIR) + "/configs/scenarios/" + scenario);
  ASSERT_TRUE(scene) << scene.error().message;
  auto sim = sim::SimCell::create(*scene, *robot_, sim::simCellOptions(config_));
  ASSERT_TRUE(sim) << sim.error().message;
  sim_ = std::move(*sim);
  reader_ = std::make_unique<Reader>(sim_->rfReader(), *this);

  // Installation: the reference tags are read and the antennas calibrated; the posts go.
  auto localizer = localizerFor(config_, *reader_);
  ASSERT_TRUE(localizer) << localizer.error().message;
  sim_->removeReferenceTags();

  Devices dev{sim_->arm(), sim_->gripper(), sim_->camera(), *reader_};
  EngineConfig ec = engineConfigOfCell();
  if (configure) configure(ec);
  engine_ = std::make_unique<MechanicalSearch>(
      dev, robot_, std::move(*localizer), rf::ClassCatalog{}, std::move(ec),
      [planner] { return planner; }, [policy] { return policy; }, clock_.clock());
}

TaskReport EngineTest::run(const TaskSpec& spec) { return engine_->run(spec, observer_, cancel_); }

TaskSpec EngineTest::retrieve(const std::string& epc, int max_attempts) {
  TaskSpec s;
  s.kind = TaskKind::kRetrieve;
  s.epc_hex = epc;
  s.max_grasp_attempts = max_attempts;
  return s;
}

}  // namespace rfgrasp::engine::testing
