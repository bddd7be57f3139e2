#pragma once
/// The receding-horizon controller: at every 10 Hz cycle it solves the iLQR problem from the
/// robot's pose towards a goal point over a distance field, sends the first control, and keeps the
/// plan to warm-start the next cycle (shifted by one step).
///
/// Frames: the pose X_PR (robot R in frame P) and the goal p_PG are given in P, the parent frame
/// of the distance field's grid: `map` for a map_server map, or the robot's own frame at the time
/// the grid was taken for an egocentric LiDAR grid (then X_PR is the identity, or the robot's
/// motion since). The returned Twist is in the robot frame (v forward, w counter-clockwise).
///
/// Usage:
///   mpc::MpcController mpc(config);            // allocates the workspace once
///   const mpc::MpcResult& r = mpc.Solve(X_PR, measured_twist, p_PG, field);
///   robot.Send(r.command);                     // always finite, always inside the limits

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "g2p/core/pose2.h"
#include "g2p/grid/global_planner.h"
#include "g2p/mpc/costs.h"
#include "g2p/mpc/global_path.h"
#include "g2p/mpc/ilqr.h"
#include "g2p/mpc/model.h"

namespace g2p::grid {
class DistanceField;
}

namespace g2p::mpc {

/// Extra solves from swerving initial guesses, run in a cycle whose warm-started plan touches the
/// collision term. iLQR is a local method: on a symmetric scene (an obstacle dead ahead) the
/// straight plan is a saddle it cannot leave, and the shifted warm start keeps feeding it back.
/// The candidates start from "turn left" and "turn right" guesses; the lowest-cost plan wins
/// (the warm one unless a candidate is better by `hysteresis`, so the robot does not flip sides).
/// They run on the first such cycle and then every `period` cycles while the plan stays near an
/// obstacle (once the robot has picked a side the warm start keeps it, so this is rarely needed).
struct CandidatesConfig {
  bool enabled = true;
  double turn_fraction = 0.5;  // candidate yaw rate, as a fraction of w_max
  int turn_steps = 10;         // steps of turning in the candidate guess, then straight
  double hysteresis = 0.01;    // a candidate must be this much (relative) cheaper to win
  int period = 10;             // cycles between candidate runs while near obstacles (1 s)
  int max_iterations = 12;     // iteration cap of each candidate solve (a candidate only has to
                               // show it is clearly cheaper; the warm cycles polish the winner)

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "solve from swerving guesses when near obstacles");
    v("max_iterations", max_iterations, "iteration cap of each candidate solve");
    v("turn_fraction", turn_fraction, "candidate yaw rate as a fraction of w_max");
    v("turn_steps", turn_steps, "steps of turning in a candidate guess");
    v("hysteresis", hysteresis, "relative cost advantage a candidate needs to win");
    v("period", period, "cycles between candidate runs while near obstacles");
  }
  void Validate() const {
    Require(turn_fraction > 0 && turn_fraction < 1, "turn_fraction must be in (0, 1)");
    Require(turn_steps >= 1 && hysteresis >= 0 && period >= 1,
            "need turn_steps >= 1, hysteresis >= 0, period >= 1");
    Require(max_iterations >= 1, "candidates.max_iterations must be >= 1, got {}", max_iterations);
  }
};

/// The `mpc:` config section (configs/mpc.yaml is an example).
///
/// Iteration budget (a real-time iteration scheme): a cold cycle (no previous plan) runs up to
/// solver.max_iterations; a warm-started cycle runs at most warm_max_iterations, because the
/// shifted plan is already close to the optimum and whatever is left is carried into the next
/// cycle's warm start. This bounds a cycle's time (the 10 Hz loop's p99) without changing the
/// converged answer: a plan that keeps hitting the cap keeps improving cycle after cycle.
///
/// The robot it plans for (its limits, footprint and control period dt) is not here: it is the
/// one RobotDescription (g2p/core/robot.h) the controller is constructed with.
struct MpcConfig {
  int horizon = 30;   // steps (3 s at the robot's dt = 0.1 s)
  int warm_max_iterations = 20;  // iteration cap of a warm-started cycle (<= solver's cap)
  bool accel_limits = false;     // also bound each step's change by the robot's a_max, alpha_max
  int footprint_circles = 3;     // circles covering the robot's base (1..8)
  CostsConfig costs;
  IlqrOptions solver;
  CandidatesConfig candidates;
  GlobalPathConfig global_path;  // read by whoever runs the loop (RunClosedLoopOnMap, policies)

  template <class V>
  void Visit(V& v) {
    v("horizon", horizon, "planning steps of the robot's dt");
    v("warm_max_iterations", warm_max_iterations,
      "iteration cap of a warm-started cycle (cold cycles use solver.max_iterations)");
    v("accel_limits", accel_limits, "also bound the change from the current velocity");
    v("footprint_circles", footprint_circles, "circles covering the robot's base (1..8)");
    v("costs", costs, "cost terms");
    v("solver", solver, "iLQR options");
    v("candidates", candidates, "swerving restarts near obstacles");
    v("global_path", global_path,
      "a global path to follow (A* on the inflated grid); off: the MPC alone");
  }
  void Validate() const {
    Require(horizon >= 2 && horizon <= 1000, "horizon must be in 2..1000, got {}", horizon);
    Require(footprint_circles >= 1 && footprint_circles <= 8,
            "footprint_circles must be in 1..8, got {}", footprint_circles);
    Require(warm_max_iterations >= 1, "warm_max_iterations must be >= 1, got {}",
            warm_max_iterations);
  }
};

enum class MpcStatus {
  kOk,            // solver converged; command is the plan's first control
  kNotConverged,  // iteration limit or line search stop; the command is still the plan's first
  kInvalidInput,  // non-finite pose, velocity or goal; command is a stop
  kSolveFailed,   // non-finite cost or failed backward pass; command is a stop, warm start reset
};
std::string_view ToString(MpcStatus status);

/// One cycle's outcome. The spans point into the controller and stay valid until the next Solve.
struct MpcResult {
  Twist command;                         // robot frame, inside the limits, never NaN
  MpcStatus status = MpcStatus::kInvalidInput;
  IlqrResult solver;                     // the chosen plan's termination, iterations, cost
  double solve_ms = 0.0;                 // the whole cycle (all solves), ms
  int solves = 0;                        // 1, or 3 when the candidates ran
  bool candidate_won = false;            // a swerving candidate replaced the warm plan
  std::span<const State> planned_states;    // x_0..x_T in frame P
  std::span<const Control> planned_controls; // u_0..u_{T-1}
  TermCosts term_costs{};                // each term's part of the plan's cost (kCostTermNames)
  double min_clearance = 0.0;            // m, smallest footprint clearance along the plan
};

class MpcController {
 public:
  /// A controller for `robot` (its limits, footprint and dt). Throws g2p::Error on an invalid
  /// config or robot (it re-runs each block's Validate()).
  explicit MpcController(const MpcConfig& config, const RobotDescription& robot = {});

  /// One control cycle. `velocity` is the twist the robot has now (used as the first reference
  /// of the smoothness term and, with accel_enabled, to bound the first command); `p_PG` any goal
  /// point (final goal or waypoint). Allocates nothing. Never throws for runtime trouble: see
  /// MpcResult::status.
  const MpcResult& Solve(const Pose2& X_PR, const Twist& velocity, const Eigen::Vector2d& p_PG,
                         const grid::DistanceField& field);

  /// Forgets the previous plan: the next Solve starts cold (u = 0, clamped into the boxes).
  void Reset();
  /// Adds a cost term (e.g. SocialCost) to every following Solve.
  void AddTerm(std::unique_ptr<StageCost> term) { cost_.Add(std::move(term)); }
  /// The people the following Solves plan around (planning frame; copied; empty: nobody). Terms
  /// that read CostContext::people see them; the others and their callers are unaffected.
  void SetPeople(std::span<const PersonState> people) {
    people_.assign(people.begin(), people.end());
    cost_.context().people = people_;
  }
  /// Caps the forward speed of the following Solves below the robot's v_max (m/s; +inf: no cap, the
  /// default). A negative or NaN cap counts as 0.
  void SetSpeedCap(double v_cap) { speed_cap_ = std::isnan(v_cap) ? 0.0 : std::max(0.0, v_cap); }

  const MpcConfig& config() const { return config_; }
  const RobotDescription& robot() const { return robot_; }
  const Limits& limits() const { return limits_; }
  const UnicycleModel& model() const { return model_; }
  const CostSum& cost() const { return cost_; }
  /// The last problem (for the IPOPT reference and for tests); valid after a Solve.
  const Problem& last_problem() const { return problem_; }
  /// The warm start the last Solve began from (physical controls, T).
  std::span<const Control> last_initial_guess() const { return initial_guess_; }

 private:
  void ResultStop(MpcStatus status);
  // the per-step control boxes from the limits, the speed cap and (accel_limits) the current
  // velocity; returns that velocity clamped into the limits
  Control SetBoxes(const Twist& velocity);
  // the first guess: the previous plan shifted by one step, else standing still
  void SetWarmStart(const Control& v_now);
  // near obstacles, swerving left and right from scratch; a clearly cheaper plan replaces it
  void TryCandidates();
  // the plan's per-term costs, clearance, states and controls into result_
  void ReportPlan();

  MpcConfig config_;
  RobotDescription robot_;
  Limits limits_;
  UnicycleModel model_;
  CostSum cost_;
  IlqrSolver solver_;
  Problem problem_;
  IlqrOptions warm_options_, candidate_options_;  // solver options with the per-cycle caps
  Trajectory plan_, candidate_;
  bool has_plan_ = false;
  int cycles_since_candidates_ = 0;
  std::vector<Control> lower_, upper_, u_ref_, initial_guess_;
  std::vector<PersonState> people_;
  MpcResult result_;
  double speed_cap_ = std::numeric_limits<double>::infinity();
};

/// Closed-loop simulation with the kinematic model (the robot executes each command exactly).
struct ClosedLoopOptions {
  int max_steps = 600;          // 60 s at 10 Hz
  double goal_tolerance = 0.1;  // m, stop when the position is this close to the goal
  // when set, each cycle's MPC target is its carrot (reset first); reaching still means p_PG
  PathFollower* follower = nullptr;
};

struct ClosedLoopResult {
  std::vector<Pose2> poses;     // including the start
  std::vector<Twist> commands;  // one per step
  std::vector<MpcStatus> statuses;
  bool reached = false;
  double final_distance = 0.0;  // m, to the goal at the end
  double min_clearance = 0.0;   // m, smallest footprint clearance met (distance field)
  double solve_ms_max = 0.0;
};

/// One cycle of the closed loop as the observer sees it: after Solve, before the robot moves.
struct ClosedLoopCycle {
  int cycle = 0;
  const Pose2* pose = nullptr;      // where the robot is
  const Twist* velocity = nullptr;  // its current velocity (the last command)
  const MpcResult* result = nullptr;
  double wall_ms = 0.0, cpu_ms = 0.0;  // this Solve's wall time and the thread's CPU time
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  // the MPC's target (goal or carrot)
};
/// Called once per cycle; returning false ends the loop after this cycle's step.
using ClosedLoopObserver = std::function<bool(const ClosedLoopCycle&)>;

/// The one MPC closed loop (the controller tests, `mpc plan`, `bench mpc` and the IPOPT
/// comparison): from `start` towards `p_PG` until within tolerance or max_steps, the kinematic
/// robot executing each command for dt. Calls controller.Reset() first. `observer`, when given,
/// sees every cycle (and may stop the loop).
ClosedLoopResult RunClosedLoop(MpcController& controller, const Pose2& start,
                               const Eigen::Vector2d& p_PG, const grid::DistanceField& field,
                               const ClosedLoopOptions& options = {},
                               const ClosedLoopObserver& observer = {});

/// The closed loop on a map (`mpc plan`, the tests): with controller.config().global_path
/// enabled, first a grid::GlobalPlanner path from start to goal on (map, field) with the block's
/// options, then RunClosedLoop following it (a PathFollower's carrot each cycle); else
/// RunClosedLoop alone. `field` is the map's distance field: for a map file
/// grid::MapFieldOptions(global_path.allow_unknown), so that the MPC too keeps out of unknown
/// space. When no path is found, `path` says why (status, message) and the loop does not run
/// (loop.poses holds only the start, reached is false).
struct MapRunResult {
  grid::GlobalPath path;       // the global path (status kInvalidInput and empty when disabled)
  bool followed_path = false;  // a path was planned and followed
  double plan_ms = 0.0;        // wall time of the global planner
  ClosedLoopResult loop;
};
MapRunResult RunClosedLoopOnMap(MpcController& controller, const grid::OccupancyGrid& map,
                                const grid::DistanceField& field, const Pose2& start,
                                const Eigen::Vector2d& goal, const ClosedLoopOptions& options = {},
                                const ClosedLoopObserver& observer = {});

}  // namespace g2p::mpc
