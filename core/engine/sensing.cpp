// Sensing for the engine: frames with their camera pose (into the task's elevation memory) and
// RF fixes of a tag, each reported as a tag_located event.
#include <utility>

#include "core/engine/run.hpp"
#include "core/rf/epc.hpp"

namespace rfgrasp::engine {

namespace {
// Frames taken with something held leave this much around what is held out of the memory.
constexpr double kHeldViewMargin_m = 0.03;
}  // namespace

// A frame with its camera pose from the joint state at capture (whatever the driver set).
std::expected<hw::RgbdFrame, Halt> Run::capture(JointVector& q_out) {
  auto frame = e.dev_.camera.capture();
  if (!frame) return std::unexpected(faultHalt("camera without frames", frame.error()));
  auto q = currentQ();
  if (!q) return std::unexpected(noJointState(q.error()));
  q_out = *q;
  frame->T_W_C = e.robot_->cameraPose(*q);
  // What the gripper holds hangs in view below the fingers; the cells under it keep what was
  // seen of them before.
  std::optional<mapping::ElevationMemory::Disc> held;
  if (held_hang_m > 0.0) {
    held = mapping::ElevationMemory::Disc{e.robot_->tcpPose(*q).translation(),
                                          heldRadius() + kHeldViewMargin_m};
  }
  if (auto ok = seen.observe(*frame, held); !ok) {
    return std::unexpected(faultHalt("camera frame unusable", ok.error()));
  }
  return std::move(*frame);
}

Expected<std::vector<hw::TagRead>> Run::read(double duration_s) {
  auto reads = e.dev_.reader.readCycle(duration_s);
  if (!reads) return std::unexpected(reads.error());
  return reads;
}

void Run::located(const hw::Epc& epc, const rf::Fix& fix) {
  const rf::TagEstimate& est = fix.estimate;
  event(events::TagLocated{rf::toHex(epc), est.p_W, rf::rmsSigma(est), fix.windows, est.read_count,
                           fix.read_s, fix.solve_s});
}

// Locates `epc` again into `est` (a tag_located event); where it has no reads now, `est` stays
// as it was.
void Run::relocalize(const hw::Epc& epc, rf::TagEstimate& est) {
  if (auto again = localize(epc)) {
    est = again->estimate;
    located(epc, *again);
  }
}

// Gathers reads of `epc` into a fix as the read plan says.
Expected<rf::Fix> Run::localize(const hw::Epc& epc) {
  return rf::locateTag(
      e.localizer_, epc, [&](double duration_s) { return read(duration_s); }, e.config_.localize,
      &cancel);
}

// What the planner and the policy are told of the tag: nothing in the colour baseline.
belief::TagBelief Run::belief(const rf::TagEstimate& t) const {
  if (!rfGuided()) return {};
  return belief::TagBelief{true, t.p_W, t.Sigma_p};
}

}  // namespace rfgrasp::engine
