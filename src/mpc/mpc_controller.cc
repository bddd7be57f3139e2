#include "g2p/core/clock.h"
#include "g2p/mpc/mpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "g2p/grid/distance_field.h"

namespace g2p::mpc {

std::string_view ToString(MpcStatus status) {
  switch (status) {
    case MpcStatus::kOk: return "ok";
    case MpcStatus::kNotConverged: return "not_converged";
    case MpcStatus::kInvalidInput: return "invalid_input";
    case MpcStatus::kSolveFailed: return "solve_failed";
  }
  return "unknown";
}

namespace {

MpcConfig Validated(const MpcConfig& config) {
  config.Validate();
  config.candidates.Validate();
  config.solver.Validate();
  return config;
}

RobotDescription Validated(const RobotDescription& robot) {
  robot.Validate();
  return robot;
}

}  // namespace

MpcController::MpcController(const MpcConfig& config, const RobotDescription& robot)
    : config_(Validated(config)),
      robot_(Validated(robot)),
      limits_(Limits::Of(robot, config.accel_limits)),
      model_(robot.dt),
      cost_(config.costs, Footprint::Of(robot, config.footprint_circles)),
      solver_(config.horizon),
      plan_(config.horizon),
      candidate_(config.horizon),
      lower_(config.horizon),
      upper_(config.horizon),
      u_ref_(config.horizon),
      initial_guess_(config.horizon) {
  problem_.model = &model_;
  problem_.cost = &cost_;
  problem_.lower = lower_;
  problem_.upper = upper_;
  cost_.context().horizon = config.horizon;
  cost_.context().dt = robot.dt;
  cost_.context().u_ref = u_ref_;
  warm_options_ = config_.solver;
  warm_options_.max_iterations =
      std::min(config_.solver.max_iterations, config_.warm_max_iterations);
  candidate_options_ = config_.solver;
  candidate_options_.max_iterations =
      std::min(config_.solver.max_iterations, config_.candidates.max_iterations);
  Reset();
}

void MpcController::Reset() {
  has_plan_ = false;
  cycles_since_candidates_ = config_.candidates.period;
}

void MpcController::ResultStop(MpcStatus status) {
  // the safe command is a stop; the plan is forgotten so the next cycle starts cold
  has_plan_ = false;
  result_.command = Twist{};
  result_.status = status;
  result_.term_costs = {};
  result_.min_clearance = 0.0;
  result_.planned_states = {};
  result_.planned_controls = {};
}

Control MpcController::SetBoxes(const Twist& velocity) {
  const int T = config_.horizon;
  const Limits& lim = limits_;
  // per-step boxes: velocity limits, narrowed to what acceleration can reach from now
  const Control v_now(std::clamp(velocity.v, lim.v_min, lim.v_max),
                      std::clamp(velocity.w, -lim.w_max, lim.w_max));
  const double v_top = std::max(lim.v_min, std::min(lim.v_max, speed_cap_));
  for (int t = 0; t < T; ++t) {
    lower_[t] = {lim.v_min, -lim.w_max};
    upper_[t] = {v_top, lim.w_max};
    if (lim.accel_enabled) {
      const double reach = robot_.dt * (t + 1);
      lower_[t] = lower_[t].cwiseMax(v_now - Control(lim.a_max, lim.alpha_max) * reach);
      upper_[t] = upper_[t].cwiseMin(v_now + Control(lim.a_max, lim.alpha_max) * reach);
      // above the speed cap now: brake as hard as the deceleration limit allows (never an empty
      // box, never a jump below what braking can reach)
      upper_[t] = upper_[t].cwiseMax(lower_[t]);
    }
  }
  return v_now;
}

void MpcController::SetWarmStart(const Control& v_now) {
  const int T = config_.horizon;
  // warm start: the previous plan shifted by one step (its last control repeated), else cold
  // (standing still)
  for (int t = 0; t < T; ++t) {
    if (has_plan_) {
      initial_guess_[t] = plan_.u[std::min(t + 1, T - 1)];
      u_ref_[t] = t == 0 ? v_now : initial_guess_[t];
    } else {
      initial_guess_[t] = Control::Zero().cwiseMax(lower_[t]).cwiseMin(upper_[t]);
      u_ref_[t] = v_now;
    }
  }
  std::copy(initial_guess_.begin(), initial_guess_.end(), plan_.u.begin());
}

void MpcController::TryCandidates() {
  const int T = config_.horizon;
  const Limits& lim = limits_;
  const CostContext& ctx = cost_.context();
  // near obstacles, also try swerving left and right; keep a clearly cheaper plan
  const CandidatesConfig& cand = config_.candidates;
  bool near_obstacle = false;
  for (int t = 0; t <= T && cand.enabled && !near_obstacle; ++t)
    near_obstacle = cost_.collision().Value(plan_.x[t], Control::Zero(), t, ctx) > 0.0;
  if (!near_obstacle) cycles_since_candidates_ = cand.period;
  if (near_obstacle && ++cycles_since_candidates_ > cand.period) {
    cycles_since_candidates_ = 1;
    for (const double side : {1.0, -1.0}) {
      for (int t = 0; t < T; ++t)
        candidate_.u[t] = Control(0.5 * lim.v_max,
                                  t < cand.turn_steps ? side * cand.turn_fraction * lim.w_max : 0.0);
      const IlqrResult r = solver_.Solve(candidate_options_, problem_, &candidate_);
      ++result_.solves;
      if (Usable(r.termination) && std::isfinite(r.cost) && candidate_.u[0].allFinite() &&
          r.cost < result_.solver.cost * (1.0 - cand.hysteresis)) {
        std::swap(plan_, candidate_);
        result_.solver = r;
        result_.candidate_won = true;
      }
    }
  }
}

void MpcController::ReportPlan() {
  const int T = config_.horizon;
  const CostContext& ctx = cost_.context();
  // per-term report and clearance along the plan
  result_.term_costs = {};
  result_.min_clearance = std::numeric_limits<double>::infinity();
  for (int t = 0; t <= T; ++t) {
    cost_.Value(plan_.x[t], t < T ? plan_.u[t] : Control::Zero(), t, &result_.term_costs);
    result_.min_clearance =
        std::min(result_.min_clearance, cost_.collision().Clearance(plan_.x[t], ctx));
  }
}

const MpcResult& MpcController::Solve(const Pose2& X_PR, const Twist& velocity,
                                      const Eigen::Vector2d& p_PG,
                                      const grid::DistanceField& field) {
  const auto start = std::chrono::steady_clock::now();
  result_.solver = IlqrResult{};
  result_.solves = 0;
  result_.candidate_won = false;
  result_.solve_ms = 0.0;
  if (!X_PR.IsFinite() || !velocity.IsFinite() || !p_PG.allFinite()) {
    ResultStop(MpcStatus::kInvalidInput);
    return result_;
  }

  const Control v_now = SetBoxes(velocity);
  SetWarmStart(v_now);

  // solve from the current pose
  CostContext& ctx = cost_.context();
  ctx.goal = p_PG;
  ctx.field = &field;
  problem_.x0 = State(X_PR.x, X_PR.y, X_PR.theta);
  result_.solver = solver_.Solve(has_plan_ ? warm_options_ : config_.solver, problem_, &plan_);
  result_.solves = 1;
  if (!Usable(result_.solver.termination) || !std::isfinite(result_.solver.cost) ||
      !plan_.u[0].allFinite()) {
    ResultStop(MpcStatus::kSolveFailed);
    result_.solve_ms = MsSince(start);
    return result_;
  }
  has_plan_ = true;

  TryCandidates();

  // first control, clamped into its box as a last safety net
  const Control u0 = plan_.u[0].cwiseMax(lower_[0]).cwiseMin(upper_[0]);
  result_.command = Twist{u0[0], u0[1]};
  result_.status = result_.solver.termination == Termination::kMaxIterations
                       ? MpcStatus::kNotConverged
                       : MpcStatus::kOk;

  ReportPlan();
  result_.planned_states = plan_.x;
  result_.planned_controls = plan_.u;
  result_.solve_ms = MsSince(start);
  return result_;
}

ClosedLoopResult RunClosedLoop(MpcController& controller, const Pose2& start,
                               const Eigen::Vector2d& p_PG, const grid::DistanceField& field,
                               const ClosedLoopOptions& options,
                               const ClosedLoopObserver& observer) {
  controller.Reset();
  if (options.follower != nullptr) options.follower->Reset();
  ClosedLoopResult out;
  out.poses.reserve(options.max_steps + 1);
  out.commands.reserve(options.max_steps);
  out.statuses.reserve(options.max_steps);
  CostContext ctx;
  ctx.field = &field;
  const CollisionCost& collision = controller.cost().collision();
  Pose2 pose = start;
  Twist velocity;
  out.poses.push_back(pose);
  out.min_clearance = collision.Clearance(State(pose.x, pose.y, pose.theta), ctx);
  for (int step = 0; step < options.max_steps; ++step) {
    if ((pose.translation() - p_PG).norm() <= options.goal_tolerance) {
      out.reached = true;
      break;
    }
    // one cycle: solve (towards the goal, or the carrot on the path), then the kinematic robot
    // executes the command for dt
    const Eigen::Vector2d target =
        options.follower != nullptr ? options.follower->Target(pose.translation()) : p_PG;
    const double c0 = observer ? ThreadCpuMs() : 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    const MpcResult& r = controller.Solve(pose, velocity, target, field);
    bool go_on = true;
    if (observer)
      go_on = observer({step, &pose, &velocity, &r, MsSince(t0), ThreadCpuMs() - c0, target});
    out.commands.push_back(r.command);
    out.statuses.push_back(r.status);
    out.solve_ms_max = std::max(out.solve_ms_max, r.solve_ms);
    const State next = controller.model().Step(State(pose.x, pose.y, pose.theta),
                                               Control(r.command.v, r.command.w));
    pose = Pose2(next[0], next[1], WrapAngle(next[2]));
    velocity = r.command;
    out.poses.push_back(pose);
    out.min_clearance = std::min(out.min_clearance, collision.Clearance(next, ctx));
    if (!go_on) break;
  }
  out.final_distance = (pose.translation() - p_PG).norm();
  out.reached = out.reached || out.final_distance <= options.goal_tolerance;
  return out;
}

}  // namespace g2p::mpc
