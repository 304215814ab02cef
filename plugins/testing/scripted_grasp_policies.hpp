#pragma once
// Scripted grasp policies for the engine's tests, in-process (core/engine/test) and as plugins
// (plugins/*.cpp export each for the daemon's e2e tests): nothing to configure, nothing to
// self-test; each says only how it decides. The fixed grasps name places in the scenarios of
// configs/scenarios that they were made for.

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <vector>

#include "core/geometry/pose.hpp"
#include "plugins/sdk/grasp_policy.hpp"

namespace rfgrasp::plugin::testing {

class TestGraspPolicy : public GraspPolicy {
 public:
  Expected<void> configure(const GraspContext&, const std::string&) override { return {}; }
  Expected<void> selfTest() override { return {}; }
};

/// Decides the same grasp (`grasp()`) every time until the engine has shown it a grasp as
/// immovable, and then refuses, saying how many ("test: shown N immovable grasps of M").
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

/// Never finds a safe grasp (kUnreachable), and says how many grasps of this task's record it
/// was shown.
class RefusingGraspPolicy final : public TestGraspPolicy {
 public:
  Expected<GraspDecision> decide(const GraspRequest& request) override {
    return fail(
        ErrorCode::kUnreachable,
        fmt::format("test refusal (the request carried {} failed grasps)", request.failed.size()));
  }
};

/// Decides its script's grasps in turn, the last again and again: each a point (yaw 0, straight
/// down) or, where empty, the located tag `below_tag_m` under it (at least 8 mm above the
/// table).
class SequenceGraspPolicy final : public TestGraspPolicy {
 public:
  explicit SequenceGraspPolicy(std::vector<std::optional<geometry::Vec3>> sites,
                               double below_tag_m = 0.02)
      : sites_(std::move(sites)), below_tag_m_(below_tag_m) {}
  Expected<GraspDecision> decide(const GraspRequest& request) override {
    const auto& site = sites_.at(std::min(next_, sites_.size() - 1));
    ++next_;
    GraspDecision d;
    d.p_W = site ? *site : request.tag.p_W - geometry::Vec3(0.0, 0.0, below_tag_m_);
    d.p_W.z() = std::max(d.p_W.z(), 0.008);
    return d;
  }

 private:
  std::vector<std::optional<geometry::Vec3>> sites_;
  double below_tag_m_;
  std::size_t next_ = 0;
};

/// Grasps the wall of the place bin of the open-block scenario (open-block.yaml: its +x wall,
/// at x = 0.497, runs along y), the fingers closing across it, so that the lift is stopped by
/// something fixed. Once the engine reports that grasp as immovable, it refuses.
class BinWallGraspPolicy final : public FixedGraspPolicy {
 protected:
  GraspDecision grasp() const override {
    GraspDecision d;
    // 3 cm below the rim (0.15 m), the pads straddling the 6 mm wall; the fingers close along
    // the tcp's y axis, which a yaw of a quarter turn points along world x, across the wall.
    d.p_W = geometry::Vec3(0.497, -0.44, 0.12);
    d.yaw_rad = geometry::kPi / 2;
    return d;
  }
};

/// A grasp 1 cm above the table inside the +x wall of the open-block scenario's place bin
/// (x = 0.497, rim at 0.15 m), the fingers lined up along the wall, so that the approach's last
/// straight descent, to 12 cm above the grasp, puts both fingertips onto the rim: a protective
/// stop on the way to the grasp. Once the engine reports any failed grasp, it refuses.
class BelowRimGraspPolicy final : public TestGraspPolicy {
 public:
  Expected<GraspDecision> decide(const GraspRequest& request) override {
    if (!request.failed.empty()) {
      return fail(ErrorCode::kUnreachable,
                  fmt::format("test: shown {} failed grasps", request.failed.size()));
    }
    GraspDecision d;
    // A yaw of 0 closes the fingers along world y: both lie over the wall's line.
    d.p_W = geometry::Vec3(0.497, -0.44, 0.01);
    d.yaw_rad = 0.0;
    return d;
  }
};

/// Grasps the -x wall of the open box that holds the target, beside the target, the fingers
/// closing across the wall: the box comes up with the target in it. Once the engine reports
/// that grasp as immovable, it refuses.
/// - high (in-box.yaml: box_0, 0.2 m tall, 0.3 m along x, its wall at x = 0.533 along y): 3 cm
///   below the rim, 8 cm along the wall from the target, whose tag rises with the box far from
///   the fingers;
/// - low (in-low-box.yaml: the same box 0.15 m tall): 5 cm below the rim, the gripper's body
///   above it, 2.5 cm along the wall from the target, whose tag rises 3 cm beside the fingers
///   and 1.6 cm above them, as near as a held item's, while the fingers hold 6 mm of cardboard.
class BoxWallGraspPolicy : public FixedGraspPolicy {
 public:
  explicit BoxWallGraspPolicy(bool low) : low_(low) {}

 protected:
  GraspDecision grasp() const override {
    GraspDecision d;
    // The fingers close along the tcp's y axis, which a yaw of a quarter turn points along
    // world x.
    d.p_W = low_ ? geometry::Vec3(0.533, 0.025, 0.10) : geometry::Vec3(0.533, 0.08, 0.17);
    d.yaw_rad = geometry::kPi / 2;
    return d;
  }

 private:
  bool low_;
};

/// A grasp leaning further than the engine executes (plugin::kMaxGraspTilt_rad), on the
/// open-block scenario's target. Its tilt and its pitch are each within the limit; together
/// they tip the tool's axis 0.69 rad from the vertical.
class OverleaningGraspPolicy final : public TestGraspPolicy {
 public:
  Expected<GraspDecision> decide(const GraspRequest&) override {
    GraspDecision d;
    d.p_W = geometry::Vec3(0.66, 0.0, 0.03);
    d.tilt_rad = 0.5;
    d.pitch_rad = 0.5;
    return d;
  }
};

/// Its first decision lies 20 cm off the located tag (on the table beside it, far from where the
/// camera looked down), and every later one refuses, saying which decision it was. The engine
/// is to look at that site from straight above and ask again before it makes such a grasp.
class FarGraspPolicy final : public TestGraspPolicy {
 public:
  Expected<GraspDecision> decide(const GraspRequest& request) override {
    ++decisions_;
    if (decisions_ > 1) {
      return fail(ErrorCode::kUnreachable, fmt::format("test: decision {} refused", decisions_));
    }
    GraspDecision d;
    d.p_W = request.tag.p_W + geometry::Vec3(0.0, 0.2, 0.0);
    d.p_W.z() = 0.02;
    return d;
  }
  [[nodiscard]] int decisions() const { return decisions_; }

 private:
  int decisions_ = 0;
};

}  // namespace rfgrasp::plugin::testing
