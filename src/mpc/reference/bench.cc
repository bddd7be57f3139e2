#include "g2p/mpc/reference/bench.h"

#include <chrono>
#include <cstdio>

#include "g2p/core/percentile.h"
#include "g2p/grid/distance_field.h"
#include "g2p/mpc/reference/compare.h"

namespace g2p::mpc::reference {
namespace {

// what one scene adds to the benchmark's samples
struct Samples {
  std::vector<double> warm_ms, warm_cpu_ms, cold_ms, ipopt_ms, ilqr_ms, gaps, warm_iterations,
      capped_path_gaps;
  int reached = 0, compared = 0, capped = 0, candidate_cycles = 0;
  double min_clearance = 1e9;
};

// the controller's own closed loop (warm cycles, a cold solve every sample_every cycles)
void TimeCycles(const Scene& scene, const MpcConfig& config, const RobotDescription& robot,
                int sample_every, Samples* s) {
  const grid::DistanceField field(scene.grid);
  MpcController warm(config, robot), cold(config, robot);
  ClosedLoopOptions loop;
  loop.max_steps = 600;
  const auto observe = [&](const ClosedLoopCycle& c) {
    const MpcResult& r = *c.result;
    if (c.cycle > 0) {
      s->warm_ms.push_back(c.wall_ms);
      s->warm_cpu_ms.push_back(c.cpu_ms);
      s->warm_iterations.push_back(r.solver.iterations);
      s->capped += r.status == MpcStatus::kNotConverged;
      s->candidate_cycles += r.solves > 1;
    }
    if (c.cycle % sample_every == 0) {
      cold.Reset();
      const auto t1 = std::chrono::steady_clock::now();
      cold.Solve(*c.pose, *c.velocity, scene.goal, field);
      s->cold_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
    }
    return true;
  };
  const ClosedLoopResult r = RunClosedLoop(warm, scene.start, scene.goal, field, loop, observe);
  s->min_clearance = std::min(
      s->min_clearance, ExactMinClearance(scene, warm.cost().collision().footprint(), r.poses));
  s->reached += r.reached;
}

}  // namespace

nlohmann::ordered_json BenchMpc(const MpcConfig& config, const MpcBenchOptions& o,
                                const RobotDescription& robot) {
  Require(o.scenes >= 1 && o.sample_every >= 1, "--scenes and --sample-every must be >= 1");
  Samples s;
  for (int i = 0; i < o.scenes; ++i) {
    const Scene scene = MakeRandomScene(o.seed, i);
    TimeCycles(scene, config, robot, o.sample_every, &s);
    // iLQR vs IPOPT from the same warm starts, both solvers run to convergence. The guesses are
    // taken along the closed loop of a controller without the warm-cycle cap (the solver-quality
    // question), and again along the capped controller's own loop (the guesses it really meets).
    MpcConfig converged = config;
    converged.warm_max_iterations = config.solver.max_iterations;
    converged.candidates.max_iterations = config.solver.max_iterations;
    const SceneComparison c = CompareOnScene(scene, converged, o.sample_every, {}, {}, 0, robot);
    for (const auto& cc : c.cycles) {
      s.ipopt_ms.push_back(cc.ipopt_ms);
      s.ilqr_ms.push_back(cc.ilqr_ms);
      s.gaps.push_back(cc.gap_pct);
      ++s.compared;
    }
    const SceneComparison c_capped = CompareOnScene(scene, config, o.sample_every, {}, {}, 0, robot);
    for (const auto& cc : c_capped.cycles) s.capped_path_gaps.push_back(cc.gap_pct);
    if (o.progress)
      std::fprintf(stderr, "scene %d: %zu obstacles, gap max %.4f%% (on the capped loop %.4f%%)\n",
                   i, scene.obstacles.size(), c.gap_pct_max, c_capped.gap_pct_max);
  }
  double load[3] = {0, 0, 0};
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = -1;
    std::fclose(f);
  }
  nlohmann::ordered_json j;
  j["horizon"] = config.horizon;
  j["scenes"] = o.scenes;
  j["warm_cycles"] = s.warm_ms.size();
  j["warm_ms_p50"] = Percentile(s.warm_ms, 0.5);
  j["warm_ms_p99"] = Percentile(s.warm_ms, 0.99);
  j["warm_ms_max"] = Percentile(s.warm_ms, 1.0);
  j["warm_cpu_ms_p50"] = Percentile(s.warm_cpu_ms, 0.5);
  j["warm_cpu_ms_p99"] = Percentile(s.warm_cpu_ms, 0.99);
  j["warm_max_iterations"] = config.warm_max_iterations;
  j["warm_iterations_p50"] = Percentile(s.warm_iterations, 0.5);
  j["warm_iterations_p99"] = Percentile(s.warm_iterations, 0.99);
  j["warm_capped_fraction"] =
      s.warm_ms.empty() ? 0.0 : double(s.capped) / double(s.warm_ms.size());
  j["warm_candidate_cycles"] = s.candidate_cycles;
  j["cold_ms_p50"] = Percentile(s.cold_ms, 0.5);
  j["cold_ms_p99"] = Percentile(s.cold_ms, 0.99);
  j["ilqr_same_guess_ms_p50"] = Percentile(s.ilqr_ms, 0.5);
  j["ipopt_ms_p50"] = Percentile(s.ipopt_ms, 0.5);
  j["speedup_ipopt_over_warm_p50"] = Percentile(s.ipopt_ms, 0.5) / Percentile(s.warm_ms, 0.5);
  j["speedup_ipopt_over_ilqr_same_guess_p50"] =
      Percentile(s.ipopt_ms, 0.5) / Percentile(s.ilqr_ms, 0.5);
  j["cost_gap_pct_max"] = Percentile(s.gaps, 1.0);
  j["cost_gap_pct_p50"] = Percentile(s.gaps, 0.5);
  j["cost_gap_pct_min"] = Percentile(s.gaps, 0.0);
  j["cost_gap_pct_max_capped_loop"] = Percentile(s.capped_path_gaps, 1.0);
  j["cost_gap_pct_p99_capped_loop"] = Percentile(s.capped_path_gaps, 0.99);
  j["compared_cycles"] = s.compared;
  j["reached"] = s.reached;
  j["min_clearance_m"] = s.min_clearance;
  j["margin_m"] = config.costs.collision.margin;
  j["load_average_1m"] = load[0];
  return j;
}

}  // namespace g2p::mpc::reference
