// Google Benchmark for the simulated room: World::Step at 64x64 and 256x256, and its stages.
// The `gesture2path bench sim --json` command reports percentiles of the same loop.

#include <benchmark/benchmark.h>

#include "g2p/sim/lidar.h"
#include "g2p/sim/world.h"

namespace {

using namespace g2p::sim;

void BM_WorldStep(benchmark::State& state) {
  SimConfig cfg;
  // 0: camera off (LiDAR, occupancy, person and robot only)
  cfg.camera.enabled = state.range(0) > 0;
  if (cfg.camera.enabled) cfg.camera.resolution = static_cast<int>(state.range(0));
  World w = World::Create(cfg);
  const Scenario sc = MakeScenario(ScenarioConfig{}, cfg.room, Gesture::kLeft, 0, Pool::kTrain, 7);
  w.Reset(sc, 7);
  int i = 0;
  double render = 0, lidar = 0;
  for (auto _ : state) {
    // keep the robot in the room: reset every 200 steps (outside the timing)
    if (++i % 200 == 0) {
      state.PauseTiming();
      w.Reset(sc, 7);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(w.Step({0.2, i % 40 < 20 ? 0.3 : -0.3}).rgb.data());
    render += w.timings().render_ms;
    lidar += w.timings().lidar_ms;
  }
  state.counters["render_ms"] = benchmark::Counter(render / state.iterations());
  state.counters["lidar_ms"] = benchmark::Counter(lidar / state.iterations());
}
BENCHMARK(BM_WorldStep)->Arg(0)->Arg(64)->Arg(256)->Unit(benchmark::kMillisecond);

void BM_ScanToOccupancy(benchmark::State& state) {
  g2p::grid::OccupancyGrid g = MakeEgocentricGrid(OccupancyConfig{});
  std::vector<double> ranges(720);
  for (size_t i = 0; i < ranges.size(); ++i) ranges[i] = 2.0 + 4.0 * ((i * 37) % 100) / 100.0;
  for (auto _ : state) {
    ScanToOccupancy(ranges, 2, 360, 10.0, 0.0, &g);
    benchmark::DoNotOptimize(g.data().data());
  }
}
BENCHMARK(BM_ScanToOccupancy)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
