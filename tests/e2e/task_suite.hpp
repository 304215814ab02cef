#pragma once
// The end-to-end task suite that runs on the simulated cell and again on the emulated real cell
// (every device behind its protocol): an inventory, a sort, a cancel while the arm moves and a
// protective stop backed out of. Each takes a daemon started on the scenario it names.

#include <nlohmann/json.hpp>
#include <string>

#include "tests/e2e/daemon_fixture.hpp"
#include "tests/e2e/task_checks.hpp"

namespace rfgrasp::e2e {

/// Hot-reloads the grasp policy slot with a test plugin of the build's plugin folder.
void useGraspPolicy(const Daemon& d, const std::string& library);
/// A retrieve of `epc` with the grasp policy `library` and at most `max_attempts`.
TaskRun retrieveWithPolicy(const Daemon& d, const std::string& library, int max_attempts,
                           const std::string& epc = kTargetEpc);
/// The cell is idle and not in a fault: it takes the next task without a reset.
void expectIdleWithoutFault(const Daemon& d);
/// The arm's joints in `cell` (a GET /v1/cell) are where they are 0.5 s later, to 1e-6 rad.
void expectArmStill(const Daemon& d, const nlohmann::json& cell, const std::string& after);
/// Whether a task is finished or running a phase that moves the arm.
bool inMotion(const nlohmann::json& t);

/// open-block.yaml: an inventory finds the target's and the can's tags within 3 cm.
void expectInventoryOfOpenBlock(const Daemon& d);
/// sort-open-table.yaml with its catalog: both green blocks go into the bin, the can stays.
void expectSortOfTheGreenBlocks(const Daemon& d);
/// open-block.yaml: a retrieve canceled while the arm moves ends canceled with the arm still
/// and the cell idle; the next task runs.
void expectCancelStopsTheArm(const Daemon& d);
/// open-block.yaml: a grasp below the bin's rim stops the arm on the rim; the engine backs out
/// and the task ends at its grasp limit with the cell idle, not in a fault.
void expectAProtectiveStopBackedOutOf(const Daemon& d);

}  // namespace rfgrasp::e2e
