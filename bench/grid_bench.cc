// Google Benchmark for the grid module: DistanceField::Update (exact signed EDT) and Evaluate.
//   build/release/bench/grid_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include "g2p/grid/benchmark.h"
#include "g2p/grid/distance_field.h"

namespace g2p::grid {
namespace {

// Update on a size x size map (range(0)); range(1): 0 room, 1 5% noise
void BM_DistanceFieldUpdate(benchmark::State& state) {
  const int size = int(state.range(0));
  const BenchMap kind = state.range(1) == 0 ? BenchMap::kRoom : BenchMap::kNoise;
  const OccupancyGrid grid = MakeBenchmarkGrid(kind, size, size);
  DistanceField field(grid);
  for (auto _ : state) {
    field.Update(grid);
    benchmark::DoNotOptimize(field.values().data());
  }
  state.SetItemsProcessed(state.iterations() * int64_t(grid.size()));
  state.SetLabel(kind == BenchMap::kRoom ? "room" : "noise");
}
BENCHMARK(BM_DistanceFieldUpdate)
    ->ArgsProduct({{64, 128, 256, 512}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// value + gradient + Hessian at scattered points (what the MPC's collision cost calls)
void BM_DistanceFieldEvaluate(benchmark::State& state) {
  const OccupancyGrid grid = MakeBenchmarkGrid(BenchMap::kRoom, 256, 256);
  const DistanceField field(grid);
  Eigen::Vector2d p(0.3, 0.4), gradient;
  Eigen::Matrix2d hessian;
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.Evaluate(p, &gradient, &hessian));
    benchmark::DoNotOptimize(gradient);
    p.x() = p.x() > 12.5 ? 0.1 : p.x() + 0.0371;
    p.y() = p.y() > 12.5 ? 0.1 : p.y() + 0.0213;
  }
}
BENCHMARK(BM_DistanceFieldEvaluate);

}  // namespace
}  // namespace g2p::grid

BENCHMARK_MAIN();
