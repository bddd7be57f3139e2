#include "g2p/mpc/reference/compare.h"

#include <algorithm>
#include <limits>

#include "g2p/grid/distance_field.h"

namespace g2p::mpc::reference {

SceneComparison CompareOnScene(const Scene& scene, const MpcConfig& config, int sample_every,
                               const IpoptOptions& ipopt, const ClosedLoopOptions& loop,
                               int max_samples, const RobotDescription& robot) {
  Require(sample_every >= 1, "CompareOnScene: sample_every must be >= 1");
  const grid::DistanceField field(scene.grid);
  MpcController mpc(config, robot);
  IlqrSolver solver(config.horizon);
  Trajectory traj(config.horizon);
  const Footprint& footprint = mpc.cost().collision().footprint();
  SceneComparison out;
  out.gap_pct_max = -std::numeric_limits<double>::infinity();
  // the same problem from the same warm start, by both solvers, every sample_every cycles
  const auto compare = [&](const ClosedLoopCycle& cycle) {
    const MpcResult& r = *cycle.result;
    if (cycle.cycle % sample_every == 0 && r.status != MpcStatus::kInvalidInput) {
      CycleComparison c;
      c.cycle = cycle.cycle;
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
    return max_samples <= 0 || int(out.cycles.size()) < max_samples;
  };
  out.closed_loop = RunClosedLoop(mpc, scene.start, scene.goal, field, loop, compare);
  out.exact_min_clearance = ExactMinClearance(scene, footprint, out.closed_loop.poses);
  return out;
}

double ExactMinClearance(const Scene& scene, const Footprint& footprint,
                         const std::vector<Pose2>& poses) {
  double m = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < poses.size(); ++i)
    m = std::min(m, scene.FootprintClearance(footprint, State(poses[i].x, poses[i].y, poses[i].theta)));
  return m;
}

}  // namespace g2p::mpc::reference
