// `gesture2path mpc plan` and `gesture2path bench mpc`.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "g2p/core/percentile.h"
#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/grid/distance_field.h"
#include "g2p/grid/map_io.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/plot.h"
#ifdef G2P_HAVE_MPC_REFERENCE
#include "g2p/mpc/reference/compare.h"
#endif

namespace g2p::apps {
namespace {

// the `mpc:` section of a config file
struct MpcFile {
  mpc::MpcConfig mpc;
  template <class V>
  void Visit(V& v) {
    v("mpc", mpc, "model-predictive controller");
  }
};

std::vector<double> ParseNumbers(const std::string& text, size_t count, const char* flag) {
  const std::vector<double> out = ParseNumberList(text, flag);
  Require(out.size() == count, "{}: expected {} comma-separated numbers, got '{}'", flag, count,
          text);
  return out;
}

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct PlanArgs {
  ConfigArgs config;
  std::string map, start, goal, out = "plan.png";
  int max_steps = 600;
  double tolerance = 0.1;
};

void RunPlan(const PlanArgs& args) {
  const mpc::MpcConfig config = LoadConfig<MpcFile>(args.config.configs, args.config.overrides).mpc;
  const std::vector<double> s = ParseNumbers(args.start, 3, "--start");
  const std::vector<double> g = ParseNumbers(args.goal, 2, "--goal");
  const grid::OccupancyGrid map = grid::LoadMap(args.map);
  const grid::DistanceField field(map);
  mpc::MpcController controller(config);
  const Pose2 start(s[0], s[1], s[2]);
  const Eigen::Vector2d goal(g[0], g[1]);
  mpc::ClosedLoopOptions loop;
  loop.max_steps = args.max_steps;
  loop.goal_tolerance = args.tolerance;
  const mpc::ClosedLoopResult r = mpc::RunClosedLoop(controller, start, goal, field, loop);
  // the figure, the resolved config beside it, and a one-line summary
  mpc::PlanFigure fig;
  fig.path = r.poses;
  fig.goal = goal;
  fig.title = fmt::format("mpc plan: {} -> ({:.2f}, {:.2f}): {} in {:.1f} s, min clearance {:.3f} m",
                          std::filesystem::path(args.map).filename().string(), goal.x(), goal.y(),
                          r.reached ? "reached" : "NOT reached", 0.1 * r.commands.size(),
                          r.min_clearance);
  mpc::WritePlanFigure(args.out, map, field, controller.cost().collision().footprint(), fig);
  MpcFile resolved{config};
  WriteConfig(resolved, args.out + ".config.yaml");
  int failures = 0;
  for (const mpc::MpcStatus st : r.statuses)
    failures += st == mpc::MpcStatus::kSolveFailed || st == mpc::MpcStatus::kInvalidInput;
  nlohmann::ordered_json j;
  j["reached"] = r.reached;
  j["steps"] = r.commands.size();
  j["time_s"] = 0.1 * r.commands.size();
  j["final_distance_m"] = r.final_distance;
  j["min_clearance_m"] = r.min_clearance;
  j["solve_ms_max"] = r.solve_ms_max;
  j["failed_cycles"] = failures;
  j["figure"] = args.out;
  std::printf("%s\n", j.dump().c_str());
}

struct BenchArgs {
  ConfigArgs config;
  bool json = false;
  int scenes = 20;
  int sample_every = 10;
  uint64_t seed = 7;
};

void RunBench(const BenchArgs& args) {
#ifndef G2P_HAVE_MPC_REFERENCE
  Fail("bench mpc needs the IPOPT reference (g2p_mpc_reference), which was not built");
#else
  const mpc::MpcConfig config = LoadConfig<MpcFile>(args.config.configs, args.config.overrides).mpc;
  Require(args.scenes >= 1 && args.sample_every >= 1, "--scenes and --sample-every must be >= 1");
  std::vector<double> warm_ms, warm_cpu_ms, cold_ms, ipopt_ms, ilqr_ms, gaps, warm_iterations,
      capped_path_gaps;
  int reached = 0, samples = 0, capped = 0, candidate_cycles = 0;
  double min_clearance = 1e9;
  for (int i = 0; i < args.scenes; ++i) {
    const mpc::reference::Scene scene = mpc::reference::MakeRandomScene(args.seed, i);
    const grid::DistanceField field(scene.grid);
    // warm: one full 10 Hz cycle (Solve) along the closed loop; cold: the same cycle from scratch
    mpc::MpcController warm(config), cold(config);
    Pose2 pose = scene.start;
    Twist velocity;
    const mpc::Footprint fp = warm.cost().collision().footprint();
    bool done = false;
    for (int cycle = 0; cycle < 600 && !done; ++cycle) {
      const double c0 = ThreadCpuMs();
      const auto t0 = std::chrono::steady_clock::now();
      const mpc::MpcResult& r = warm.Solve(pose, velocity, scene.goal, field);
      const double wall =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const double cpu = ThreadCpuMs() - c0;
      if (cycle > 0) {
        warm_ms.push_back(wall);
        warm_cpu_ms.push_back(cpu);
        warm_iterations.push_back(r.solver.iterations);
        capped += r.status == mpc::MpcStatus::kNotConverged;
        candidate_cycles += r.solves > 1;
      }
      if (cycle % args.sample_every == 0) {
        cold.Reset();
        const auto t1 = std::chrono::steady_clock::now();
        cold.Solve(pose, velocity, scene.goal, field);
        cold_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1)
                .count());
      }
      const mpc::State next = warm.model().Step(mpc::State(pose.x, pose.y, pose.theta),
                                                mpc::Control(r.command.v, r.command.w));
      pose = Pose2(next[0], next[1], WrapAngle(next[2]));
      velocity = r.command;
      min_clearance = std::min(min_clearance, scene.FootprintClearance(fp, next));
      done = (pose.translation() - scene.goal).norm() <= 0.1;
    }
    reached += done;
    // iLQR vs IPOPT from the same warm starts, both solvers run to convergence. The guesses are
    // taken along the closed loop of a controller without the warm-cycle cap (the solver-quality
    // question), and again along the capped controller's own loop (the guesses it really meets).
    mpc::MpcConfig converged = config;
    converged.warm_max_iterations = config.solver.max_iterations;
    converged.candidates.max_iterations = config.solver.max_iterations;
    const mpc::reference::SceneComparison c =
        mpc::reference::CompareOnScene(scene, converged, args.sample_every);
    for (const auto& cc : c.cycles) {
      ipopt_ms.push_back(cc.ipopt_ms);
      ilqr_ms.push_back(cc.ilqr_ms);
      gaps.push_back(cc.gap_pct);
      ++samples;
    }
    const mpc::reference::SceneComparison c_capped =
        mpc::reference::CompareOnScene(scene, config, args.sample_every);
    for (const auto& cc : c_capped.cycles) capped_path_gaps.push_back(cc.gap_pct);
    if (!args.json)
      std::fprintf(stderr,
                   "scene %d: %zu obstacles, gap max %.4f%% (on the capped loop %.4f%%), "
                   "reached %d\n",
                   i, scene.obstacles.size(), c.gap_pct_max, c_capped.gap_pct_max, int(done));
  }
  double load[3] = {0, 0, 0};
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = -1;
    std::fclose(f);
  }
  nlohmann::ordered_json j;
  j["horizon"] = config.horizon;
  j["scenes"] = args.scenes;
  j["warm_cycles"] = warm_ms.size();
  j["warm_ms_p50"] = Percentile(warm_ms, 0.5);
  j["warm_ms_p99"] = Percentile(warm_ms, 0.99);
  j["warm_ms_max"] = Percentile(warm_ms, 1.0);
  j["warm_cpu_ms_p50"] = Percentile(warm_cpu_ms, 0.5);
  j["warm_cpu_ms_p99"] = Percentile(warm_cpu_ms, 0.99);
  j["warm_max_iterations"] = config.warm_max_iterations;
  j["warm_iterations_p50"] = Percentile(warm_iterations, 0.5);
  j["warm_iterations_p99"] = Percentile(warm_iterations, 0.99);
  j["warm_capped_fraction"] = warm_ms.empty() ? 0.0 : double(capped) / double(warm_ms.size());
  j["warm_candidate_cycles"] = candidate_cycles;
  j["cold_ms_p50"] = Percentile(cold_ms, 0.5);
  j["cold_ms_p99"] = Percentile(cold_ms, 0.99);
  j["ilqr_same_guess_ms_p50"] = Percentile(ilqr_ms, 0.5);
  j["ipopt_ms_p50"] = Percentile(ipopt_ms, 0.5);
  j["speedup_ipopt_over_warm_p50"] = Percentile(ipopt_ms, 0.5) / Percentile(warm_ms, 0.5);
  j["speedup_ipopt_over_ilqr_same_guess_p50"] = Percentile(ipopt_ms, 0.5) / Percentile(ilqr_ms, 0.5);
  j["cost_gap_pct_max"] = Percentile(gaps, 1.0);
  j["cost_gap_pct_p50"] = Percentile(gaps, 0.5);
  j["cost_gap_pct_min"] = Percentile(gaps, 0.0);
  j["cost_gap_pct_max_capped_loop"] = Percentile(capped_path_gaps, 1.0);
  j["cost_gap_pct_p99_capped_loop"] = Percentile(capped_path_gaps, 0.99);
  j["compared_cycles"] = samples;
  j["reached"] = reached;
  j["min_clearance_m"] = min_clearance;
  j["margin_m"] = config.costs.collision.margin;
  j["load_average_1m"] = load[0];
  if (args.json)
    std::printf("%s\n", j.dump().c_str());
  else
    std::printf("%s\n", j.dump(2).c_str());
#endif
}

}  // namespace

void AddMpcCommands(CLI::App& app, CLI::App& bench) {
  CLI::App* mpc = app.add_subcommand("mpc", "iLQR model-predictive controller");
  mpc->require_subcommand(1);

  auto plan_args = std::make_shared<PlanArgs>();
  CLI::App* plan = mpc->add_subcommand(
      "plan", "closed loop (kinematic robot) on a map_server map; writes a PNG of map, distance "
              "field and path, and prints a JSON summary");
  plan->add_option("--map", plan_args->map, "map_server YAML")->required();
  plan->add_option("--start", plan_args->start, "x,y,yaw in the map frame (m, rad)")->required();
  plan->add_option("--goal", plan_args->goal, "x,y in the map frame (m)")->required();
  plan->add_option("--out", plan_args->out, "PNG path (the resolved config goes to OUT.config.yaml)")
      ->capture_default_str();
  plan->add_option("--max-steps", plan_args->max_steps, "cycles of 0.1 s")->capture_default_str();
  plan->add_option("--tolerance", plan_args->tolerance, "m, goal reached within")
      ->capture_default_str();
  AddConfigOptions(plan, &plan_args->config);
  plan->callback([plan_args] { RunPlan(*plan_args); });

  auto bench_args = std::make_shared<BenchArgs>();
  CLI::App* b = bench.add_subcommand(
      "mpc", "warm/cold cycle times on seeded random scenes, and iLQR vs IPOPT (cost gap, speed)");
  b->add_flag("--json", bench_args->json, "print one JSON object");
  b->add_option("--scenes", bench_args->scenes, "random scenes")->capture_default_str();
  b->add_option("--sample-every", bench_args->sample_every,
                "compare with IPOPT / time a cold solve every N cycles")
      ->capture_default_str();
  b->add_option("--seed", bench_args->seed, "scene seed")->capture_default_str();
  AddConfigOptions(b, &bench_args->config);
  b->callback([bench_args] { RunBench(*bench_args); });
}

}  // namespace g2p::apps
