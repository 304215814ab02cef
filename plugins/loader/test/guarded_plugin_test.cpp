// The host's guard around plugin calls: a call that throws or hangs fails alone, the hang marks
// the slot unhealthy, and a healthy call goes through unchanged.
#include "plugins/loader/guarded_plugin.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <stdexcept>

namespace rfgrasp::plugin {
namespace {

// A planner that answers, throws or blocks (until released) as told.
class ScriptedPlanner final : public Planner {
 public:
  enum class Mode { kAnswer, kThrow, kHang };
  Expected<void> configure(const PlannerContext&, const std::string&) override { return {}; }
  Expected<void> selfTest() override { return {}; }
  PlanResult plan(const PlanRequest& request) override {
    if (mode == Mode::kThrow) throw std::runtime_error("solver blew up");
    if (mode == Mode::kHang) {
      std::unique_lock lock(mutex);
      cv.wait(lock, [&] { return released; });
    }
    PlanResult r;
    r.outcome = PlanOutcome::kStep;
    r.waypoints.push_back(request.snapshot->q);
    r.message = "ok";
    return r;
  }
  void release() {
    std::lock_guard lock(mutex);
    released = true;
    cv.notify_all();
  }
  std::atomic<Mode> mode{Mode::kAnswer};
  std::mutex mutex;
  std::condition_variable cv;
  bool released = false;
};

class ScriptedPolicy final : public GraspPolicy {
 public:
  Expected<void> configure(const GraspContext&, const std::string&) override { return {}; }
  Expected<void> selfTest() override { return {}; }
  Expected<GraspDecision> decide(const GraspRequest& request) override {
    if (throws) throw std::logic_error("index out of range");
    GraspDecision d;
    d.p_W = request.maps->origin_W;
    return d;
  }
  bool throws = false;
};

TEST(GuardedPluginTest, AHealthyCallGoesThroughOnItsOwnCopyOfTheRequest) {
  auto inner = std::make_shared<ScriptedPlanner>();
  auto health = std::make_shared<SlotHealth>("planner");
  GuardedPlanner guarded(inner, 5.0, health);
  belief::WorldSnapshot snap;
  snap.q[0] = 1.25;
  PlanRequest req;
  req.snapshot = &snap;
  const PlanResult r = guarded.plan(req);
  EXPECT_EQ(r.outcome, PlanOutcome::kStep);
  ASSERT_EQ(r.waypoints.size(), 1u);
  EXPECT_DOUBLE_EQ(r.waypoints[0][0], 1.25);
  EXPECT_FALSE(health->problem());
}

TEST(GuardedPluginTest, AThrowFailsTheCallAndLeavesTheSlotHealthy) {
  auto inner = std::make_shared<ScriptedPlanner>();
  inner->mode = ScriptedPlanner::Mode::kThrow;
  auto health = std::make_shared<SlotHealth>("planner");
  GuardedPlanner guarded(inner, 5.0, health);
  belief::WorldSnapshot snap;
  PlanRequest req;
  req.snapshot = &snap;
  const PlanResult r = guarded.plan(req);
  EXPECT_EQ(r.outcome, PlanOutcome::kFailed);
  EXPECT_EQ(r.message, "planner plan() threw: solver blew up");
  EXPECT_FALSE(health->problem());
  inner->mode = ScriptedPlanner::Mode::kAnswer;
  EXPECT_EQ(guarded.plan(req).outcome, PlanOutcome::kStep);
}

TEST(GuardedPluginTest, AHangFailsAtTheBudgetAndMarksTheSlotUntilCleared) {
  auto inner = std::make_shared<ScriptedPlanner>();
  inner->mode = ScriptedPlanner::Mode::kHang;
  auto health = std::make_shared<SlotHealth>("planner");
  GuardedPlanner guarded(inner, 0.2, health);
  PlanRequest req;
  {
    belief::WorldSnapshot snap;  // gone before the hung call returns: it has its own copy
    req.snapshot = &snap;
    const PlanResult r = guarded.plan(req);
    EXPECT_EQ(r.outcome, PlanOutcome::kFailed);
    EXPECT_EQ(r.message,
              "planner plan() ran past its budget of 0.2 s; the slot is marked unhealthy until a "
              "reload");
  }
  ASSERT_TRUE(health->problem());
  inner->mode = ScriptedPlanner::Mode::kAnswer;
  inner->release();
  belief::WorldSnapshot snap;
  req.snapshot = &snap;
  const PlanResult refused = guarded.plan(req);  // fails at once: the slot is unhealthy
  EXPECT_EQ(refused.outcome, PlanOutcome::kFailed);
  EXPECT_EQ(refused.message,
            "the planner slot is unhealthy (plan() ran past its budget of 0.2 s); reload it");
  health->clear();
  EXPECT_EQ(guarded.plan(req).outcome, PlanOutcome::kStep);
}

TEST(GuardedPluginTest, AGraspPolicyThatThrowsIsUnavailableForThatCall) {
  auto inner = std::make_shared<ScriptedPolicy>();
  auto health = std::make_shared<SlotHealth>("grasp_policy");
  GuardedGraspPolicy guarded(inner, 5.0, health);
  vision::Heightmaps maps;
  maps.origin_W = geometry::Vec3(0.5, 0.1, 0.0);
  GraspRequest req;
  req.maps = &maps;
  auto ok = guarded.decide(req);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_DOUBLE_EQ(ok->p_W.x(), 0.5);
  inner->throws = true;
  auto thrown = guarded.decide(req);
  ASSERT_FALSE(thrown);
  EXPECT_EQ(thrown.error().code, ErrorCode::kUnavailable);
  EXPECT_EQ(thrown.error().message, "grasp_policy decide() threw: index out of range");
}

}  // namespace
}  // namespace rfgrasp::plugin
