#include "g2p/mpc/reference/compare.h"

#include <algorithm>
#include <limits>

#include "g2p/grid/distance_field.h"

namespace g2p::mpc::reference {

SceneComparison CompareOnScene(const Scene& scene, const MpcConfig& config, int sample_every,
                               const IpoptOptions& ipopt, const ClosedLoopOptions& loop,
                               int max_samples) {
  Require(sample_every >= 1, "CompareOnScene: sample_every must be >= 1");
  const grid::DistanceField field(scene.grid);
  MpcController mpc(config);
  IlqrSolver solver(config.horizon);
  Trajectory traj(config.horizon);
  const Footprint footprint = Footprint::FromConfig(config.footprint);
  SceneComparison out;
  out.gap_pct_max = -std::numeric_limits<double>::infinity();
  out.exact_min_clearance = std::numeric_limits<double>::infinity();
  Pose2 pose = scene.start;
  Twist velocity;
  out.closed_loop.poses.push_back(pose);
  out.closed_loop.min_clearance = std::numeric_limits<double>::infinity();
  for (int cycle = 0; cycle < loop.max_steps; ++cycle) {
    if ((pose.translation() - scene.goal).norm() <= loop.goal_tolerance) break;
    if (max_samples > 0 && int(out.cycles.size()) >= max_samples) break;
    const MpcResult& r = mpc.Solve(pose, velocity, scene.goal, field);
    // the same problem from the same warm start, by both solvers
    if (cycle % sample_every == 0 && r.status != MpcStatus::kInvalidInput) {
      CycleComparison c;
      c.cycle = cycle;
      const std::span<const Control> guess = mpc.last_initial_guess();
      std::copy(guess.begin(), guess.end(), traj.u.begin());
      const IlqrResult ir = solver.Solve(config.solver, mpc.last_problem(), &traj);
      const IpoptResult pr = SolveWithIpopt(mpc.last_problem(), guess, ipopt);
      c.ilqr_cost = ir.cost;
      c.initial_cost = ir.initial_cost;
      c.ilqr_ms = ir.solve_ms;
      c.ilqr_iterations = ir.iterations;
      c.ipopt_cost = pr.cost;
      c.ipopt_ms = pr.solve_ms;
      c.ipopt_iterations = pr.iterations;
      c.ipopt_success = pr.success;
      c.gap_pct = 100.0 * (ir.cost - pr.cost) / std::max(std::abs(pr.cost), 1e-9);
      TermCosts parts{};
      for (int t = 0; t <= config.horizon; ++t)
        mpc.cost().Value(traj.x[t], t < config.horizon ? traj.u[t] : Control::Zero(), t, &parts);
      c.collision_active = parts[int(CostTerm::kCollision)] > 0.0;
      out.gap_pct_max = std::max(out.gap_pct_max, c.gap_pct);
      out.cycles.push_back(c);
    }
    // the kinematic robot executes the command
    out.closed_loop.commands.push_back(r.command);
    out.closed_loop.statuses.push_back(r.status);
    out.closed_loop.solve_ms_max = std::max(out.closed_loop.solve_ms_max, r.solve_ms);
    const State next = mpc.model().Step(State(pose.x, pose.y, pose.theta),
                                        Control(r.command.v, r.command.w));
    pose = Pose2(next[0], next[1], WrapAngle(next[2]));
    velocity = r.command;
    out.closed_loop.poses.push_back(pose);
    out.exact_min_clearance =
        std::min(out.exact_min_clearance, scene.FootprintClearance(footprint, next));
  }
  out.closed_loop.final_distance = (pose.translation() - scene.goal).norm();
  out.closed_loop.reached = out.closed_loop.final_distance <= loop.goal_tolerance;
  return out;
}

}  // namespace g2p::mpc::reference
