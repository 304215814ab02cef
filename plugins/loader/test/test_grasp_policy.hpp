#pragma once
// The bases of the engine's test grasp policies: nothing to configure, nothing to self-test;
// each test policy says only how it decides (or, for a FixedGraspPolicy, which grasp).

#include <fmt/format.h>

#include <algorithm>

#include "plugins/sdk/grasp_policy.hpp"

namespace rfgrasp::plugin::test {

class TestGraspPolicy : public GraspPolicy {
 public:
  Expected<void> configure(const GraspContext&, const std::string&) override { return {}; }
  Expected<void> selfTest() override { return {}; }
};

/// A test policy that decides the same grasp (`grasp()`) every time until the engine has shown
/// it a grasp as immovable, and then refuses, saying how many ("test: shown N immovable grasps
/// of M").
class FixedGraspPolicy : public TestGraspPolicy {
 public:
  Expected<GraspDecision> decide(const GraspRequest& request) final {
    const auto immovable = std::count_if(request.failed.begin(), request.failed.end(),
                                         [](const TriedGrasp& t) { return t.immovable; });
    if (immovable > 0) {
      return fail(ErrorCode::kUnreachable, fmt::format("test: shown {} immovable grasps of {}",
                                                       immovable, request.failed.size()));
    }
    return grasp();
  }

 protected:
  virtual GraspDecision grasp() const = 0;
};

}  // namespace rfgrasp::plugin::test
