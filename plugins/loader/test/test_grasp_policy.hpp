#pragma once
// The base of the engine's test grasp policies: nothing to configure, nothing to self-test;
// each test policy says only how it decides.

#include "plugins/sdk/grasp_policy.hpp"

namespace rfgrasp::plugin::test {

class TestGraspPolicy : public GraspPolicy {
 public:
  Expected<void> configure(const GraspContext&, const std::string&) override { return {}; }
  Expected<void> selfTest() override { return {}; }
};

}  // namespace rfgrasp::plugin::test
