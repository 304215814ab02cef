#pragma once
// What several end-to-end task tests check, shared by the simulated and the emulated cell's: the
// scenario files' ground truth, tasks run over HTTP with their events, and a whole retrieve.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/scene/scene.hpp"
#include "tests/e2e/daemon_fixture.hpp"

namespace rfgrasp::e2e {

std::string scenarioPath(const std::string& file);
sim::Scene loadScene(const std::string& file);

/// Whether p_W lies over the footprint of `bin` (an upright bin: yaw only) and below its rim
/// plus a margin for the item's height.
::testing::AssertionResult insideBin(const Eigen::Vector3d& p_W, const sim::Occluder& bin);

/// Runs an inventory and returns GET /v1/tags by EPC.
std::map<std::string, nlohmann::json> inventory(const Daemon& d);
Eigen::Vector3d position(const nlohmann::json& tag);
std::vector<std::string> phaseNames(const nlohmann::json& task);

/// A finished task and the events recorded while it ran.
struct TaskRun {
  nlohmann::json task;
  std::vector<client::Event> events;
};

/// Submits `request` and waits for the task to finish, recording the events meanwhile.
TaskRun runTask(const Daemon& d, const nlohmann::json& request);

/// An event's data (the envelope's "data"); an empty object where it has none.
nlohmann::json eventData(const client::Event& e);

/// A retrieve of the target of open-block.yaml, checked end to end: it succeeds through every
/// phase, its report adds up, and the reader finds the tag in the bin afterwards.
void expectRetrieveIntoTheBin(const Daemon& d);

}  // namespace rfgrasp::e2e
