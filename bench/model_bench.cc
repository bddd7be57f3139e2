// Batch-1 inference latency of the Gesture2Path network through Predictor (random weights).
// Run: build/<dir>/bench/model_bench --benchmark_filter=Predict
// Arguments: resolution (image = grid side), k, intra-op threads.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "g2p/model/predictor.h"

namespace {

void BM_Predict(benchmark::State& state) {
  g2p::model::NetConfig net;
  net.image_size = net.grid_size = int(state.range(0));
  net.k = int(state.range(1));
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("g2p_model_bench_" + std::to_string(state.range(0)) + ".pt"))
                               .string();
  g2p::model::WriteRandomCheckpoint(path, net, 0);
  g2p::model::PredictorOptions options;
  options.threads = int(state.range(2));
  g2p::model::Predictor predictor(path, options);
  std::filesystem::remove(path);
  const size_t frame = size_t(net.image_size) * net.image_size * 3;
  const size_t cells = size_t(net.grid_size) * net.grid_size;
  std::vector<uint8_t> rgb(frame * net.k, 90);
  std::vector<int8_t> grid(cells * net.k, 0);
  for (size_t i = 0; i < rgb.size(); i += 7) rgb[i] = 200;
  for (size_t i = 0; i < grid.size(); i += 11) grid[i] = 100;
  std::vector<const uint8_t*> frames;
  std::vector<const int8_t*> grids;
  for (int t = 0; t < net.k; ++t) {
    frames.push_back(rgb.data() + size_t(t) * frame);
    grids.push_back(grid.data() + size_t(t) * cells);
  }
  std::vector<float> out(size_t(net.l) * 2);
  for (int i = 0; i < 5; ++i)
    predictor.Predict(frames.data(), grids.data(), {3.f, 0.f}, out.data());
  for (auto _ : state) {
    predictor.Predict(frames.data(), grids.data(), {3.f, 0.f}, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Predict)
    ->ArgNames({"res", "k", "threads"})
    ->Args({64, 10, 1})
    ->Args({64, 10, 2})
    ->Args({256, 10, 1})
    ->Args({256, 10, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
