#pragma once
/// Speed of World::Step (the `gesture2path bench sim` command).

#include <nlohmann/json.hpp>
#include <vector>

#include "g2p/sim/config.h"

namespace g2p::sim {

struct SimBenchOptions {
  std::vector<int> resolutions = {64, 256};
  int steps = 200;                // timed steps per resolution (after warm-up)
  int warmup = 10;
};

struct SimBenchRow {
  int resolution = 0;
  int steps = 0;
  double step_ms_p50 = 0, step_ms_p99 = 0;       // whole Step: robot, person, LiDAR, grid, render
  double render_ms_p50 = 0, render_ms_p99 = 0;   // mjv_updateScene + mjr_render + readPixels
  double lidar_ms_p50 = 0, lidar_ms_p99 = 0;     // mj_ray casts
  double occupancy_ms_p50 = 0, occupancy_ms_p99 = 0;
  double person_ms_p50 = 0;
  double step_cpu_ms_p50 = 0, step_cpu_ms_p99 = 0;  // process CPU time per Step (all threads)
  double load_average = 0;                          // 1-minute load average during the run
  double reset_ms = 0;
};

/// Runs a left-gesture episode per resolution with a constant command and reports percentiles.
std::vector<SimBenchRow> BenchSim(const SimConfig& base, const SimBenchOptions& options);
nlohmann::ordered_json ToJson(const std::vector<SimBenchRow>& rows);

}  // namespace g2p::sim
