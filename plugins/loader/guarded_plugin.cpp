#include "plugins/loader/guarded_plugin.hpp"

#include <fmt/format.h>

#include <chrono>
#include <future>
#include <thread>

namespace rfgrasp::plugin {

void SlotHealth::markUnhealthy(const std::string& why) {
  std::lock_guard lock(mutex_);
  if (!problem_) problem_ = why;
}

void SlotHealth::clear() {
  std::lock_guard lock(mutex_);
  problem_.reset();
}

std::optional<std::string> SlotHealth::problem() const {
  std::lock_guard lock(mutex_);
  return problem_;
}

namespace {

// Runs `call` on a detached thread that owns `state` (the request's copies and the instance);
// the answer, or why there is none, within budget_s.
template <typename Result, typename State, typename Call>
Expected<Result> runGuarded(SlotHealth& health, const char* what, double budget_s,
                            std::shared_ptr<State> state, Call call) {
  if (auto problem = health.problem()) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("the {} slot is unhealthy ({}); reload it", health.slot(), *problem));
  }
  auto promise = std::make_shared<std::promise<Expected<Result>>>();
  auto future = promise->get_future();
  // The call's name as the error says it, made here: the thread may outlive `health`'s caller.
  const std::string call_name = fmt::format("{} {}()", health.slot(), what);
  std::thread([promise, state, call, call_name]() mutable {
    try {
      promise->set_value(call(*state));
    } catch (const std::exception& e) {
      promise->set_value(
          fail(ErrorCode::kUnavailable, fmt::format("{} threw: {}", call_name, e.what())));
    } catch (...) {
      promise->set_value(fail(ErrorCode::kUnavailable,
                              call_name + " threw an exception that is not a std::exception"));
    }
  }).detach();
  const auto budget = std::chrono::duration<double>(budget_s);
  if (future.wait_for(budget) != std::future_status::ready) {
    const std::string why = fmt::format("{}() ran past its budget of {:g} s", what, budget_s);
    health.markUnhealthy(why);
    return fail(
        ErrorCode::kUnavailable,
        fmt::format("{} {}; the slot is marked unhealthy until a reload", health.slot(), why));
  }
  return future.get();
}

}  // namespace

Expected<void> GuardedPlanner::configure(const PlannerContext& context,
                                         const std::string& params_yaml) {
  return inner_->configure(context, params_yaml);
}

Expected<void> GuardedPlanner::selfTest() { return inner_->selfTest(); }

PlanResult GuardedPlanner::plan(const PlanRequest& request) {
  struct State {
    std::shared_ptr<Planner> planner;
    belief::WorldSnapshot snapshot;
    PlanRequest request;
  };
  auto state = std::make_shared<State>();
  state->planner = inner_;
  if (request.snapshot) state->snapshot = *request.snapshot;
  state->request = request;
  state->request.snapshot = request.snapshot ? &state->snapshot : nullptr;
  auto r = runGuarded<PlanResult>(*health_, "plan", budget_s_, state, [](State& s) {
    return Expected<PlanResult>(s.planner->plan(s.request));
  });
  if (r) return *r;
  PlanResult failed;
  failed.outcome = PlanOutcome::kFailed;
  failed.message = r.error().message;
  return failed;
}

Expected<void> GuardedGraspPolicy::configure(const GraspContext& context,
                                             const std::string& params_yaml) {
  return inner_->configure(context, params_yaml);
}

Expected<void> GuardedGraspPolicy::selfTest() { return inner_->selfTest(); }

Expected<GraspDecision> GuardedGraspPolicy::decide(const GraspRequest& request) {
  struct State {
    std::shared_ptr<GraspPolicy> policy;
    vision::Heightmaps maps, surroundings;
    GraspRequest request;
  };
  auto state = std::make_shared<State>();
  state->policy = inner_;
  if (request.maps) state->maps = *request.maps;
  if (request.surroundings) state->surroundings = *request.surroundings;
  state->request = request;
  state->request.maps = request.maps ? &state->maps : nullptr;
  state->request.surroundings = request.surroundings ? &state->surroundings : nullptr;
  return runGuarded<GraspDecision>(*health_, "decide", budget_s_, state,
                                   [](State& s) { return s.policy->decide(s.request); });
}

}  // namespace rfgrasp::plugin
