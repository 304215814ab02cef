#pragma once
// The engine's inside (not installed with its public header): the state of one task run and
// the steps of mechanical search, one file per phase.
//
//   mechanical_search.cpp  the task kinds (retrieve, sort, inventory) and one target's search:
//                          explore, decide, grasp, verify, place, again until the limits
//   sensing.cpp            frames (into the task's elevation memory) and RF fixes
//   motion.cpp             executing trajectories, backing out of contact, straight tcp paths,
//                          IK on the home elbow, travel accounting (Leg)
//   explore.cpp            the RF-visual servo loop until the planner's stop test (Eq. 2)
//   grasp_decision.cpp     the grasp view, the site view and the policy's decision
//   grasp_execution.cpp    approach, lean, descent, close and the lift with RF read cycles
//   verify.cpp             which tag rose with the gripper (or, for the colour baseline, whether
//                          the target's colour did), and what becomes of what rose
//   carry.cpp              over-the-top carries with what is held, looks along the way, home
//   place.cpp              bins, place positions, setting aside and putting back
//
// Every step that moves or senses returns std::optional<Halt> (empty: it went as planned); a
// halt for which fatal() holds ends the task, any other the caller may take as "not there".

#include <functional>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "core/engine/crossing.hpp"
#include "core/engine/events.hpp"
#include "core/engine/halt.hpp"
#include "core/engine/mechanical_search.hpp"
#include "core/engine/place_goal.hpp"
#include "core/geometry/top_down.hpp"
#include "core/hw/trajectory.hpp"
#include "core/mapping/elevation_memory.hpp"
#include "core/vision/heightmap.hpp"

namespace rfgrasp::engine {

// The phases' files share these names.
using geometry::graspPose;
using geometry::kPi;
using geometry::Pose;
using geometry::topDownPose;
using geometry::Vec3;
using geometry::yawOf;

// Carrying: what the gripper holds crosses the highest thing seen by this much, plus, where the
// arm reaches that high, kHangTilt of its hang: held off its centre of mass (an open box by one
// wall) it tilts, and its lowest corner hangs lower than the grasp was above the table.
inline constexpr double kCarryClearance_m = 0.04;
inline constexpr double kHangTilt = 0.15;
// What the gripper holds spans at least this far from the fingers sideways, and at most the
// larger (an open box lifted by one wall: up to its diagonal); see heldRadius. It is measured
// on the surface the grasp closes on, down to kHeldSurfaceDrop_m below its top, plus a margin.
inline constexpr double kHeldRadiusMin_m = 0.08;
inline constexpr double kHeldRadiusMax_m = 0.45;
inline constexpr double kHeldSurfaceDrop_m = 0.04;
inline constexpr double kHeldRadiusMargin_m = 0.02;
// Straight tcp motions (movePath): the tool turns at most this much between two waypoints, and
// none of the arm's first five joints may turn more (that is a change of IK branch).
inline constexpr double kMaxTurnStep_rad = 0.25;
inline constexpr double kMaxArmJointStep_rad = 0.6;
// The cell's bins stand within this of their drop points (EngineConfig::bins).
inline constexpr double kBinRadius_m = 0.2;
// A placed tag's fix may lie this many of its rms sigmas beyond the place's reach and still
// count as there.
inline constexpr double kPlaceSigmas = 3.0;
// A tag put down at a place position is found this far from it at most (the item's size).
inline constexpr double kPlacePositionReach_m = 0.1;

// The state of one task run.
struct MechanicalSearch::Run {
  MechanicalSearch& e;
  const TaskSpec& spec;
  TaskObserver& obs;
  const std::atomic<bool>& cancel;
  TaskReport report;
  double t0_s = 0.0;  ///< e.clock_ when the run began
  Phase phase = Phase::kQueued;
  bool target_grasped = false;
  // The part of report.until_grasp the arm's motions count to now (Leg).
  double* counting = nullptr;
  // What the gripper holds may hang this far below the tcp (from the grasp down to the table,
  // the most it can); 0 with empty fingers.
  double held_hang_m = 0.0;
  // ... and may reach this far sideways from the fingers (what it spans: see heldRadius).
  double held_radius_m = 0.0;
  // Protective stops this task may still back out of (EngineConfig::contact_recoveries).
  int contacts_left = 0;
  // What the arm said of the latest contact it was let off (a grasp's descent or lift).
  std::string last_contact;
  // What every frame of this task saw of the table, for carrying and setting aside what the
  // gripper holds: the grasp decision's heightmaps show only the latest views.
  mapping::ElevationMemory seen;

  Run(MechanicalSearch& engine, const TaskSpec& s, TaskObserver& o, const std::atomic<bool>& c);

  double elapsed() const { return e.clock_() - t0_s; }
  // RF-Grasp (EngineConfig::Guidance::kRf), or the colour baseline with no RF in its run.
  bool rfGuided() const { return e.config_.guidance == EngineConfig::Guidance::kRf; }
  void enter(Phase p);
  void event(Event ev) { obs.onEvent(ev); }
  std::optional<Halt> checkCancel() const {
    if (cancel.load()) return Halt{TaskState::kCanceled, "canceled by request", false};
    return std::nullopt;
  }

  // While one lives, the arm's motions count to `part` of report.until_grasp; nested, the
  // innermost counts, and the one before it again once it ends.
  struct Leg {
    Run& r;
    double* before;
    Leg(Run& run, double TravelBreakdown::*part) : r(run), before(run.counting) {
      r.counting = &(r.report.until_grasp.*part);
    }
    ~Leg() { r.counting = before; }
    Leg(const Leg&) = delete;
    Leg& operator=(const Leg&) = delete;
  };

  // --- motion.cpp ---------------------------------------------------------------------------
  Expected<JointVector> currentQ();
  Halt noJointState(const Error& e) const;
  double pathLength(const hw::JointTrajectory& traj) const;
  // Executes a trajectory; a fault ends the task (cell fault) unless `tolerate_contact`, in
  // which case a protective stop is reset and reported as `contact` (a blocked grasp approach).
  // Otherwise a protective stop, while the task may still back out of one, is backed out of
  // (backOut): a halt without a fault, marked `contact`.
  std::optional<Halt> execute(const hw::JointTrajectory& traj, bool tolerate_contact = false,
                              bool* contact = nullptr);
  std::optional<Halt> backOut(const std::vector<JointVector>& way, const std::string& why);
  std::optional<Halt> moveJoints(const JointVector& goal);
  robot::RobotModel::ElbowSide elbowSide() const;
  Expected<JointVector> ik(const geometry::Pose& T, const JointVector& seed) const;
  // A straight line of the tcp to `target` (IK at each waypoint, nearest to the previous).
  std::optional<Halt> moveLinear(const geometry::Pose& target, bool tolerate_contact = false,
                                 bool* contact = nullptr, int steps = 12);
  // Straight lines of the tcp through `targets` in turn, `steps` waypoints each, in one motion.
  std::optional<Halt> movePath(std::span<const geometry::Pose> targets,
                               bool tolerate_contact = false, bool* contact = nullptr,
                               int steps = 12);
  // Joint-space move to a pose (used for big moves: to pre-grasp, to the bin).
  std::optional<Halt> moveTo(const geometry::Pose& target);

  // --- sensing.cpp --------------------------------------------------------------------------
  std::expected<hw::RgbdFrame, Halt> capture(JointVector& q_out);
  Expected<std::vector<hw::TagRead>> read(double duration_s);
  void located(const hw::Epc& epc, const rf::Fix& fix);
  void relocalize(const hw::Epc& epc, rf::TagEstimate& est);
  Expected<rf::Fix> localize(const hw::Epc& epc);
  belief::TagBelief belief(const rf::TagEstimate& t) const;

  // --- one target (mechanical_search.cpp) ---------------------------------------------------
  using PlaceFn = std::function<std::optional<Halt>(const hw::Epc&)>;
  struct Attempt {
    bool placed = false;
    int attempts = 0;
    std::string reason;
    std::optional<Halt> halt;
  };
  // One target's search: what every phase of it reads and updates.
  struct Search {
    Search(const hw::Epc& t, const std::vector<hw::Epc>& a, const PlaceFn& p, const PlaceGoal& g,
           std::set<std::string>& placed)
        : target(t), also(a), place(p), goal(g), placed_epcs(placed) {}
    hw::Epc target;
    std::vector<hw::Epc> also;  ///< sort: the other targets, placed too when they come up
    PlaceFn place;
    PlaceGoal goal;
    std::set<std::string>& placed_epcs;
    rf::TagEstimate est;
    std::shared_ptr<plugin::Planner> planner;
    std::optional<mapping::WorldMap> map;
    int episode_step = 0;
    // This target's grasps that lifted nothing since the scene last changed
    // (GraspRequest::failed).
    std::vector<plugin::TriedGrasp> failed_grasps;
    std::string last_refusal;  ///< the grasp policy's last "no safe grasp from here"
    // Grasp views turn a quarter about the target after each refusal and each grasp that got
    // nothing out (from the same view the policy would see the same); after a lift the scene
    // changed and the view stays.
    int view_turn = 0;
    std::optional<geometry::Pose> last_view;  ///< the tcp where the decision's frame was taken
    std::vector<hw::RgbdFrame> frames;        ///< the latest frames, for the decision
    /// The colour baseline: where the latest frame that showed the target's colour saw it.
    std::optional<geometry::Vec3> color_seen_W;
    Attempt out;

    // A grasp that got nothing out goes on the record, and the next view turns.
    void gotNothing(const plugin::TriedGrasp& t) {
      failed_grasps.push_back(t);
      ++view_turn;
    }
  };
  // Explores and grasps until `target` (or, for sort, any of `also`) is in hand and placed.
  Attempt retrieveOne(const hw::Epc& target, const std::vector<hw::Epc>& also, const PlaceFn& place,
                      const PlaceGoal& goal, std::set<std::string>& placed_epcs);
  std::optional<Halt> startSearch(Search& s);
  // After a refusal or a grasp: the map afresh, and the tag located again (RF-Grasp).
  void searchAgain(Search& s);

  // --- explore.cpp --------------------------------------------------------------------------
  // Servoes the camera with the planner until its stop test fires, it is stuck, a motion meets
  // something the map does not hold, or max_servo_steps: then the task grasps from there.
  std::optional<Halt> explore(Search& s);

  // --- grasp_decision.cpp -------------------------------------------------------------------
  struct Decision {
    std::optional<Halt> halt;            ///< the task ends
    std::optional<std::string> refusal;  ///< no safe grasp from this view
    plugin::GraspDecision grasp;         ///< otherwise: the grasp to make
    vision::Heightmaps maps;             ///< what it was decided on
    double decide_s = 0.0;               ///< wall time of the policy's decide() calls
  };
  Decision decideGrasp(Search& s, plugin::GraspPolicy& policy);
  std::optional<Halt> moveToGraspView(const geometry::Vec3& p, int turn);

  // --- grasp_execution.cpp ------------------------------------------------------------------
  struct GraspResult {
    std::optional<Halt> halt;
    std::string note;        ///< non-empty: nothing held (why)
    bool immovable = false;  ///< the lift was stopped: the fingers closed on something fixed
    std::vector<rf::HeldCycle> cycles;
    double grip_width_m = 0.0;  ///< the fingers' opening on what they hold
  };
  GraspResult graspAt(const geometry::Vec3& p, double yaw, const geometry::Lean& lean,
                      double reach);

  // --- verify.cpp ---------------------------------------------------------------------------
  struct Rose {
    std::optional<hw::Epc> held;   ///< a wanted tag between the fingers
    std::optional<hw::Epc> along;  ///< a wanted tag in or under what was lifted
  };
  Rose whatRose(const Search& s, const GraspResult& result) const;
  geometry::Aabb heldVolume_E() const;
  // What becomes of a lift: placed, put back, or set aside. Done: the target is placed (or the
  // search must start over from where the tag fell: `again`).
  struct AfterLift {
    std::optional<Halt> halt;
    bool done = false;
    bool again = false;
  };
  AfterLift dealWithLift(Search& s, const GraspResult& result,
                         const plugin::GraspDecision& decision, const geometry::Vec3& p,
                         const geometry::Lean& lean);
  // The colour baseline's: the target is held where its colour shows in what the fingers hold
  // (a frame after the lift); it is placed, anything else set aside.
  AfterLift dealWithLiftByColor(Search& s, const plugin::GraspDecision& decision,
                                const geometry::Vec3& p, const geometry::Lean& lean);
  std::expected<int, Halt> colorInHand();
  // Whatever was lifted that is not wanted goes aside, away from `target_W`, or back where it
  // was where it cannot be carried anywhere.
  std::optional<Halt> setAsideOrPutBack(Search& s, const geometry::Vec3& target_W,
                                        const plugin::GraspDecision& decision,
                                        const geometry::Vec3& p, const geometry::Lean& lean);

  // --- carry.cpp ----------------------------------------------------------------------------
  std::optional<Halt> carryTo(const geometry::Vec3& p, double yaw = 0.0);
  Crossing crossWay(const geometry::Vec3& from, double yaw_from, const geometry::Vec3& to,
                    double yaw_to, const JointVector& q) const;
  std::expected<bool, Halt> lookAlongTheWay(const geometry::Vec3& p);
  double heldRadius() const;
  double heightUnder(const mapping::ElevationMemory::Area& area) const;
  double heldCarryHeight(const mapping::ElevationMemory::Area& area, bool tilt) const;
  std::optional<Halt> backToView(const std::optional<geometry::Pose>& view);
  std::optional<Halt> goHome();

  // --- place.cpp ----------------------------------------------------------------------------
  std::optional<Halt> putBack(const geometry::Vec3& p, double yaw, const geometry::Lean& lean);
  std::optional<Halt> dropAt(const geometry::Vec3& p, bool unseen_as_tallest = false);
  double underDrop(const geometry::Vec3& p, bool unseen_as_tallest) const;
  geometry::Vec3 releasePoint(const geometry::Vec3& p, double under) const;
  std::optional<Halt> setAside(const geometry::Vec3& target_W);
  std::optional<Halt> setDown(const geometry::Vec3& p, bool unseen_as_tallest = false);
  bool nearBin(const geometry::Vec3& spot, double radius) const;
  const std::string& binNameOf(const std::string& bin_name) const;
  PlaceGoal binGoalOf(const std::string& bin_name) const;
  std::optional<Halt> noBin(const std::string& bin_name) const;
  std::optional<Halt> placeInBin(const std::string& bin_name);
  std::optional<Halt> placeAt(const geometry::Vec3& p);

  // --- task kinds (mechanical_search.cpp) ---------------------------------------------------
  std::optional<Halt> retrieve();
  std::optional<Halt> sort();
  std::optional<Halt> inventory();
};

using Run = MechanicalSearch::Run;

}  // namespace rfgrasp::engine
