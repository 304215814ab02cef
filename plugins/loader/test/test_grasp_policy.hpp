#pragma once
// The base of the engine's test grasp policies: nothing to configure, nothing to self-test;
// each test policy says only how it decides.

#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "plugins/sdk/grasp_policy.hpp"

namespace rfgrasp::plugin::test {

/// A test policy's refusal once the engine has shown it a grasp as immovable ("test: shown N
/// immovable grasps of M"); none before.
inline std::optional<Error> refusalOnceImmovable(const GraspRequest& request) {
  const auto immovable = std::count_if(request.failed.begin(), request.failed.end(),
                                       [](const TriedGrasp& t) { return t.immovable; });
  if (immovable == 0) return std::nullopt;
  return fail(ErrorCode::kUnreachable,
              fmt::format("test: shown {} immovable grasps of {}", immovable,
                          request.failed.size()))
      .error();
}

class TestGraspPolicy : public GraspPolicy {
 public:
  Expected<void> configure(const GraspContext&, const std::string&) override { return {}; }
  Expected<void> selfTest() override { return {}; }
};

}  // namespace rfgrasp::plugin::test
