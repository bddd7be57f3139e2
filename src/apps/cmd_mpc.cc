// `gesture2path mpc plan` and `gesture2path bench mpc`.

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/grid/distance_field.h"
#include "g2p/grid/map_io.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/plot.h"
#ifdef G2P_HAVE_MPC_REFERENCE
#include "g2p/mpc/reference/bench.h"
#endif

namespace g2p::apps {
namespace {

// the robot and the `mpc:` section of a config file (configs/mpc.yaml)
struct MpcFile {
  RobotDescription robot;
  mpc::MpcConfig mpc;
  template <class V>
  void Visit(V& v) {
    v("robot", robot, "the robot planned for: base, limits, control period");
    v("mpc", mpc, "model-predictive controller");
  }
};

std::vector<double> ParseNumbers(const std::string& text, size_t count, const char* flag) {
  const std::vector<double> out = ParseNumberList(text, flag);
  Require(out.size() == count, "{}: expected {} comma-separated numbers, got '{}'", flag, count,
          text);
  for (const double x : out) Require(std::isfinite(x), "{}: '{}' is not finite", flag, text);
  return out;
}

// `mpc plan`'s config: as MpcFile, but the global path is on by default (maps are where a
// global route matters; the policies keep mpc.global_path off unless their config turns it on)
struct PlanFile : MpcFile {
  PlanFile() { mpc.global_path.enabled = true; }
};

// a start or goal the plan can use: on the map, in a known cell (unless unknown cells are
// allowed), clear of the walls
void RequireFreePoint(const grid::OccupancyGrid& map, const grid::DistanceField& field,
                      const Eigen::Vector2d& p, const char* flag, const std::string& map_path,
                      bool allow_unknown) {
  int cx = 0, cy = 0;
  Require(map.WorldToCell(p, &cx, &cy), "{}: ({}, {}) is outside the map {}", flag, p.x(), p.y(),
          map_path);
  Require(allow_unknown || map.at(cx, cy) != grid::OccupancyGrid::kUnknown,
          "{}: ({}, {}) is in an unknown cell of {} (unknown cells are lethal; --allow-unknown "
          "plans through them)",
          flag, p.x(), p.y(), map_path);
  Require(field.Distance(p) > 0.0, "{}: ({}, {}) is inside an obstacle of {}", flag, p.x(), p.y(),
          map_path);
}

struct PlanArgs {
  ConfigArgs config;
  std::string map, start, goal, out = "plan.png";
  int max_steps = 600;
  double tolerance = 0.1;
  bool no_global_path = false, allow_unknown = false;
  int panel_px = 700;
};

// the figure, the resolved config beside it, and a one-line JSON summary
void ReportPlan(const PlanArgs& args, const PlanFile& file, const grid::OccupancyGrid& map,
                const grid::DistanceField& field, const mpc::MpcController& controller,
                const mpc::MapRunResult& run, const Eigen::Vector2d& goal) {
  const mpc::ClosedLoopResult& r = run.loop;
  mpc::PlanFigure fig;
  fig.path = r.poses;
  fig.goal = goal;
  fig.panel_px = args.panel_px;
  fig.title = fmt::format("mpc plan: {} -> ({:.2f}, {:.2f}): {} in {:.1f} s, min clearance {:.3f} m",
                          std::filesystem::path(args.map).filename().string(), goal.x(), goal.y(),
                          r.reached ? "reached" : "NOT reached", file.robot.dt * r.commands.size(),
                          r.min_clearance);
  if (run.followed_path) {
    fig.global_path = run.path.points;
    fig.title += fmt::format(", global path {:.1f} m", run.path.length);
  }
  mpc::WritePlanFigure(args.out, map, field, controller.cost().collision().footprint(), fig);
  WriteConfig(file, args.out + ".config.yaml");
  int failures = 0;
  for (const mpc::MpcStatus st : r.statuses)
    failures += st == mpc::MpcStatus::kSolveFailed || st == mpc::MpcStatus::kInvalidInput;
  double driven = 0.0;
  for (size_t i = 1; i < r.poses.size(); ++i)
    driven += (r.poses[i].translation() - r.poses[i - 1].translation()).norm();
  nlohmann::ordered_json j;
  j["reached"] = r.reached;
  j["steps"] = r.commands.size();
  j["time_s"] = file.robot.dt * r.commands.size();
  j["final_distance_m"] = r.final_distance;
  j["min_clearance_m"] = r.min_clearance;
  j["solve_ms_max"] = r.solve_ms_max;
  j["failed_cycles"] = failures;
  j["figure"] = args.out;
  j["global_path"] = run.followed_path;
  j["global_path_length_m"] = run.followed_path ? nlohmann::ordered_json(run.path.length) : nullptr;
  j["global_path_ms"] = run.followed_path ? nlohmann::ordered_json(run.plan_ms) : nullptr;
  j["driven_length_m"] = driven;
  std::printf("%s\n", j.dump().c_str());
}

void RunPlan(const PlanArgs& args) {
  PlanFile file = LoadConfig<PlanFile>(args.config.configs, args.config.overrides);
  if (args.no_global_path) file.mpc.global_path.enabled = false;
  if (args.allow_unknown) file.mpc.global_path.allow_unknown = true;
  const bool allow_unknown = file.mpc.global_path.allow_unknown;
  const std::vector<double> s = ParseNumbers(args.start, 3, "--start");
  const std::vector<double> g = ParseNumbers(args.goal, 2, "--goal");
  const grid::OccupancyGrid map = grid::LoadMap(args.map);
  // a map file: unknown cells are obstacles for the MPC and the planner unless allowed
  const grid::DistanceField field(map, grid::MapFieldOptions(allow_unknown));
  mpc::MpcController controller(file.mpc, file.robot);
  const Pose2 start(s[0], s[1], s[2]);
  const Eigen::Vector2d goal(g[0], g[1]);
  RequireFreePoint(map, field, start.translation(), "--start", args.map, allow_unknown);
  RequireFreePoint(map, field, goal, "--goal", args.map, allow_unknown);
  Require(args.max_steps >= 1, "--max-steps must be >= 1, got {}", args.max_steps);
  Require(std::isfinite(args.tolerance) && args.tolerance > 0,
          "--tolerance must be finite and > 0, got {}", args.tolerance);
  mpc::ClosedLoopOptions loop;
  loop.max_steps = args.max_steps;
  loop.goal_tolerance = args.tolerance;
  const mpc::MapRunResult run = mpc::RunClosedLoopOnMap(controller, map, field, start, goal, loop);
  Require(!file.mpc.global_path.enabled || run.followed_path,
          "global path: {} (mpc.global_path.inflation {} m; --no-global-path drives the MPC "
          "alone)",
          run.path.message, file.mpc.global_path.inflation);
  ReportPlan(args, file, map, field, controller, run, goal);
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
  const MpcFile file = LoadConfig<MpcFile>(args.config.configs, args.config.overrides);
  mpc::reference::MpcBenchOptions o;
  o.scenes = args.scenes;
  o.sample_every = args.sample_every;
  o.seed = args.seed;
  o.progress = !args.json;
  const nlohmann::ordered_json j = mpc::reference::BenchMpc(file.mpc, o, file.robot);
  std::printf("%s\n", args.json ? j.dump().c_str() : j.dump(2).c_str());
#endif
}

}  // namespace

void AddMpcCommands(CLI::App& app, CLI::App& bench) {
  CLI::App* mpc = app.add_subcommand("mpc", "iLQR model-predictive controller");
  mpc->require_subcommand(1);

  auto plan_args = std::make_shared<PlanArgs>();
  CLI::App* plan = mpc->add_subcommand(
      "plan", "closed loop (kinematic robot) on a map_server map, following a global A* path "
              "(mpc.global_path); writes a PNG of map, distance field and paths, and prints a "
              "JSON summary");
  plan->add_option("--map", plan_args->map, "map_server YAML")->required();
  plan->add_option("--start", plan_args->start, "x,y,yaw in the map frame (m, rad)")->required();
  plan->add_option("--goal", plan_args->goal, "x,y in the map frame (m)")->required();
  plan->add_option("--out", plan_args->out, "PNG path (the resolved config goes to OUT.config.yaml)")
      ->capture_default_str();
  plan->add_option("--max-steps", plan_args->max_steps, "cycles of 0.1 s")->capture_default_str();
  plan->add_option("--tolerance", plan_args->tolerance, "m, goal reached within")
      ->capture_default_str();
  plan->add_option("--panel-px", plan_args->panel_px, "width of each of the figure's two panels")
      ->check(CLI::Range(100, 4000))
      ->capture_default_str();
  plan->add_flag("--no-global-path", plan_args->no_global_path,
                 "the MPC alone, straight at the goal (mpc.global_path.enabled=false)");
  plan->add_flag("--allow-unknown", plan_args->allow_unknown,
                 "plan through unknown cells (mpc.global_path.allow_unknown=true); else lethal");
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
