// `gesture2path sim` (demo run with pictures) and `gesture2path bench sim`.

#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "g2p/core/canvas.h"
#include "g2p/core/config.h"
#include "g2p/core/fileio.h"
#include "g2p/sim/benchmark.h"
#include "g2p/sim/figures.h"

namespace g2p::apps {

namespace {

// the file layout of configs/sim.yaml: a `sim:` section and a `scenario:` section
struct SimFileConfig {
  sim::SimConfig sim;
  sim::ScenarioConfig scenario;
  template <class V>
  void Visit(V& v) {
    v("sim", sim, "the simulated study room");
    v("scenario", scenario, "scenario randomization");
  }
};

// sim --pool-sheet N: participants 0..N-1 of --pool in the held pose of --scenario
void WritePoolSheet(const SimFileConfig& cfg, const sim::DemoOptions& o, int count) {
  const std::string path = o.out_dir + "/pool_sheet.png";
  MakeDirs(o.out_dir);
  WritePng(path, sim::PoolSheet(cfg.sim, cfg.scenario, o.gesture, o.pool, count, o.seed));
  const std::string csv = o.out_dir + "/pool_sheet.csv";
  WriteFileAtomic(csv, sim::ParticipantsCsv(o.pool, cfg.scenario.participants.Of(o.pool), count));
  std::printf("%s: participants 0-%d of the %s pool, %s (their drawn styles: %s)\n", path.c_str(),
              count - 1, std::string(sim::PoolName(o.pool)).c_str(),
              std::string(sim::GestureName(o.gesture)).c_str(), csv.c_str());
}

}  // namespace

namespace {

// `gesture2path sim`: one episode with pictures, or a pool sheet
void AddSimCommand(CLI::App& app) {
  auto cmd = app.add_subcommand(
      "sim", "drive through the simulated room and write camera frames, occupancy grids, a "
             "gesture contact sheet and a top-down picture");
  auto args = std::make_shared<ConfigArgs>();
  auto gesture = std::make_shared<std::string>("left");
  auto pool = std::make_shared<std::string>("train");
  auto opts = std::make_shared<sim::DemoOptions>();
  AddConfigOptions(cmd, args.get());
  cmd->add_option("--scenario,--gesture", *gesture, "none|circle|follow|left|right")
      ->capture_default_str();
  cmd->add_option("--participant", opts->participant, "participant id")->capture_default_str();
  cmd->add_option("--pool", *pool, "participant pool: train|eval|hard (scenario.participants)")->capture_default_str();
  cmd->add_option("--out", opts->out_dir, "output folder")->required();
  cmd->add_option("--steps", opts->steps, "steps to run (0: until the goal, at most 400)")
      ->capture_default_str();
  cmd->add_option("--seed", opts->seed, "episode seed")->capture_default_str();
  cmd->add_option("--speed", opts->speed, "constant forward command, m/s")
      ->capture_default_str();
  auto bvh = std::make_shared<std::string>();
  auto units = std::make_shared<std::string>("auto");
  cmd->add_option("--bvh", *bvh,
                  "play this BVH motion-capture clip on the person (sim.person.bvh; implies "
                  "--scenario none): gesture_sheet.png shows the clip");
  cmd->add_option("--bvh-units", *units, "units of the clip: auto, cm or m")->capture_default_str();
  auto bystanders = std::make_shared<int>(-1);
  cmd->add_option("--bystanders", *bystanders,
                  "people in the room besides the gesturing one (scenario.bystanders.count): "
                  "top_down.png shows their tracks, drive_sheet.png the camera and the grid");
  auto sheet = std::make_shared<int>(0);
  cmd->add_option("--pool-sheet", *sheet,
                  "instead of an episode: write DIR/pool_sheet.png, participants 0..N-1 of "
                  "--pool doing --scenario, as the camera sees them in the held pose, and "
                  "DIR/pool_sheet.csv, each one's drawn height, colours, timing and motion");
  cmd->callback([=] {
    SimFileConfig cfg = LoadConfig<SimFileConfig>(args->configs, args->overrides);
    if (!bvh->empty()) {
      cfg.sim.person.bvh = *bvh;
      cfg.sim.person.bvh_units = *units;
      cfg.sim.person.Validate();
      *gesture = "none";
    }
    if (*bystanders >= 0) {
      cfg.scenario.bystanders.count = *bystanders;
      cfg.scenario.bystanders.Validate();
    }
    opts->gesture = sim::ParseGesture(*gesture);
    opts->pool = sim::ParsePool(*pool);
    if (*sheet > 0) return WritePoolSheet(cfg, *opts, *sheet);
    const sim::DemoResult r = sim::RunSimDemo(cfg.sim, cfg.scenario, *opts);
    std::printf("steps %d  collided %s  reached_goal %s\n  %s\n  %s\n  %s\n", r.steps,
                r.collided ? "yes" : "no", r.reached_goal ? "yes" : "no",
                r.frames_dir.c_str(), r.contact_sheet.c_str(), r.top_down.c_str());
    if (!r.drive_sheet.empty()) std::printf("  %s\n", r.drive_sheet.c_str());
  });
}

}  // namespace

void AddSimCommands(CLI::App& app, CLI::App& bench) {
  AddSimCommand(app);
  {
    auto cmd = bench.add_subcommand("sim", "time World::Step (render, LiDAR, occupancy, person)");
    auto args = std::make_shared<ConfigArgs>();
    auto opts = std::make_shared<sim::SimBenchOptions>();
    auto json = std::make_shared<bool>(false);
    AddConfigOptions(cmd, args.get());
    cmd->add_option("--resolutions", opts->resolutions, "camera resolutions to time")
        ->capture_default_str();
    cmd->add_option("--steps", opts->steps, "timed steps per resolution")->capture_default_str();
    cmd->add_flag("--json", *json, "print JSON");
    cmd->callback([=] {
      const SimFileConfig cfg = LoadConfig<SimFileConfig>(args->configs, args->overrides);
      const auto rows = sim::BenchSim(cfg.sim, *opts);
      if (*json) {
        std::printf("%s\n", sim::ToJson(rows).dump(2).c_str());
        return;
      }
      for (const auto& r : rows)
        std::printf("%4dx%-4d step p50 %.3f ms p99 %.3f | render p50 %.3f p99 %.3f | lidar p50 "
                    "%.3f p99 %.3f | occupancy p50 %.3f | person p50 %.3f ms | cpu p50 %.3f ms | load %.1f\n",
                    r.resolution, r.resolution, r.step_ms_p50, r.step_ms_p99, r.render_ms_p50,
                    r.render_ms_p99, r.lidar_ms_p50, r.lidar_ms_p99, r.occupancy_ms_p50,
                    r.person_ms_p50, r.step_cpu_ms_p50, r.load_average);
    });
  }
}

}  // namespace g2p::apps
