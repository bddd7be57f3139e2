#include "g2p/sim/benchmark.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "g2p/core/error.h"
#include "g2p/core/percentile.h"
#include "g2p/sim/world.h"

namespace g2p::sim {

std::vector<SimBenchRow> BenchSim(const SimConfig& base, const SimBenchOptions& o) {
  Require(o.steps > 0 && o.warmup >= 0, "bench sim: steps must be > 0 and warmup >= 0");
  std::vector<SimBenchRow> rows;
  for (int res : o.resolutions) {
    SimConfig cfg = base;
    cfg.camera.resolution = res;
    World world = World::Create(cfg);
    const Scenario sc = MakeScenario(ScenarioConfig{}, cfg.room, Gesture::kLeft, 0, Pool::kTrain, 7);
    const auto t0 = std::chrono::steady_clock::now();
    world.Reset(sc, 7);
    SimBenchRow row;
    row.resolution = res;
    row.steps = o.steps;
    row.reset_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                       .count();
    std::vector<double> step, render, lidar, occ, person, cpu;
    for (int i = 0; i < o.warmup + o.steps; ++i) {
      // slow enough that the robot stays in the room for the whole run
      world.Step({0.2, i % 40 < 20 ? 0.3 : -0.3});
      if (i < o.warmup) continue;
      const StepTimings& t = world.timings();
      step.push_back(t.total_ms);
      render.push_back(t.render_ms);
      lidar.push_back(t.lidar_ms);
      occ.push_back(t.occupancy_ms);
      person.push_back(t.person_ms);
      cpu.push_back(t.cpu_ms);
    }
    row.step_ms_p50 = Percentile(step, 0.5);
    row.step_ms_p99 = Percentile(step, 0.99);
    row.render_ms_p50 = Percentile(render, 0.5);
    row.render_ms_p99 = Percentile(render, 0.99);
    row.lidar_ms_p50 = Percentile(lidar, 0.5);
    row.lidar_ms_p99 = Percentile(lidar, 0.99);
    row.occupancy_ms_p50 = Percentile(occ, 0.5);
    row.occupancy_ms_p99 = Percentile(occ, 0.99);
    row.person_ms_p50 = Percentile(person, 0.5);
    row.step_cpu_ms_p50 = Percentile(cpu, 0.5);
    row.step_cpu_ms_p99 = Percentile(cpu, 0.99);
    double load[1] = {0};
    if (getloadavg(load, 1) == 1) row.load_average = load[0];
    rows.push_back(row);
  }
  return rows;
}

nlohmann::ordered_json ToJson(const std::vector<SimBenchRow>& rows) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const SimBenchRow& r : rows) {
    out.push_back({{"resolution", r.resolution},
                   {"steps", r.steps},
                   {"step_ms_p50", r.step_ms_p50},
                   {"step_ms_p99", r.step_ms_p99},
                   {"render_ms_p50", r.render_ms_p50},
                   {"render_ms_p99", r.render_ms_p99},
                   {"lidar_ms_p50", r.lidar_ms_p50},
                   {"lidar_ms_p99", r.lidar_ms_p99},
                   {"occupancy_ms_p50", r.occupancy_ms_p50},
                   {"occupancy_ms_p99", r.occupancy_ms_p99},
                   {"person_ms_p50", r.person_ms_p50},
                   {"step_cpu_ms_p50", r.step_cpu_ms_p50},
                   {"step_cpu_ms_p99", r.step_cpu_ms_p99},
                   {"load_average", r.load_average},
                   {"reset_ms", r.reset_ms}});
  }
  return out;
}

}  // namespace g2p::sim
