#include <sys/resource.h>

#include <ATen/autocast_mode.h>
#include <algorithm>
#include <chrono>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>

#include "g2p/core/clock.h"
#include "g2p/core/error.h"
#include "g2p/model/bench.h"
#include "g2p/model/net.h"
#include "g2p/model/synthetic.h"
#include "g2p/model/train.h"

namespace g2p::model {

namespace {

using Clock = std::chrono::steady_clock;

// FLOPs of one branch's forward pass for one sample; *stem gets the stem's share
double BranchFlops(int in_channels, const std::vector<int>& channels, int patch, int k, int size,
                   const NetConfig& c, double* stem) {
  int depth = k, side = size / patch;
  double flops = 2.0 * in_channels * patch * patch * channels[0] * depth * side * side;
  *stem = flops;
  for (size_t i = 1; i < channels.size(); ++i) {
    depth = (depth + 2 - 3) / 2 + 1;
    side = (side + 2 - 4) / 2 + 1;
    flops += 2.0 * channels[i - 1] * 3 * 4 * 4 * channels[i] * depth * side * side;
  }
  return flops + 2.0 * channels.back() * c.pool_depth * c.pool_size * c.pool_size * c.embed_dim;
}

// forward + backward FLOPs per sample: backward is twice the forward, less the stems' input
// gradients (the raw inputs need none)
double TrainFlopsPerSample(const NetConfig& c) {
  double rgb_stem = 0, grid_stem = 0;
  const double forward =
      BranchFlops(3, c.rgb_channels, ResolvedPatch(c.rgb_patch, c.image_size), c.k, c.image_size,
                  c, &rgb_stem) +
      BranchFlops(1, c.grid_channels, ResolvedPatch(c.grid_patch, c.grid_size), c.k, c.grid_size,
                  c, &grid_stem) +
      2.0 * (2 * c.embed_dim + c.embed_dim * c.hidden + c.hidden * c.hidden + c.hidden * c.l * 2);
  return 3 * forward - rgb_stem - grid_stem;
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

// the batches of one path, in the order training draws them (the same for both paths)
std::vector<std::vector<int64_t>> DrawBatches(const data::WindowSource& source, int count,
                                              int batch_size, int shuffle_demos) {
  TrainConfig c;
  c.seed = 1;
  c.shuffle_demos = shuffle_demos;
  std::vector<int64_t> pool(size_t(source.size()));
  for (int64_t i = 0; i < source.size(); ++i) pool[size_t(i)] = i;
  const std::vector<int64_t> order =
      EpochWindowOrder(c, source, pool, 1, int64_t(count) * batch_size);
  std::vector<std::vector<int64_t>> batches;
  for (int b = 0; b < count; ++b)
    batches.emplace_back(order.begin() + long(b) * batch_size,
                         order.begin() + long(b + 1) * batch_size);
  return batches;
}

struct PathResult {
  double samples_per_s = 0, loss = 0;
  TrainPhases phases;
};

// one path: a fresh net from the same seed, `warmup` + `steps` steps of the training loop as
// Train() runs it (prefetching the next batch), then the same steps again phase by phase
PathResult RunPath(const TrainBenchOptions& o, const NetConfig& net_config,
                   const data::WindowSource& source, bool baseline) {
  TuneMalloc(baseline ? MallocMode::kMmapLarge : MallocMode::kHeapOnly);
  torch::manual_seed(1);
  Gesture2PathNet net(net_config);
  net->UseReferenceNormalization(baseline);
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(1e-3));
  const bool bf16 = o.precision == "bf16";
  auto forward_loss = [&](const torch::Tensor& rgb_n, const torch::Tensor& grid_n,
                          const Batch& batch) {
    at::autocast::set_cpu_enabled(bf16);
    if (bf16) at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
    torch::Tensor loss =
        DeltaL2(net->ForwardNormalized(rgb_n, grid_n, batch.tau, batch.inputs).to(torch::kFloat), batch.deltas);
    at::autocast::set_cpu_enabled(false);
    at::autocast::clear_cache();
    return loss;
  };
  // the loop's batches, then as many new ones for the phase-by-phase pass (fresh windows, so a
  // frame cache does not meet the same windows twice)
  const int n = o.warmup + o.steps;
  const auto drawn = DrawBatches(source, 2 * n, o.batch_size, o.shuffle_demos);
  const std::vector<std::vector<int64_t>> batches(drawn.begin(), drawn.begin() + n);
  const std::vector<std::vector<int64_t>> phase_batches(drawn.begin() + n, drawn.end());
  auto assemble = [&source](const std::vector<int64_t>& idx) { return AssembleBatch(source, idx); };

  // the loop as Train() runs it
  PathResult r;
  std::future<Batch> next = std::async(std::launch::async, assemble, batches[0]);
  Clock::time_point t0 = Clock::now();
  double loss_sum = 0;
  for (size_t b = 0; b < batches.size(); ++b) {
    if (int(b) == o.warmup) t0 = Clock::now();
    Batch batch = next.get();
    if (b + 1 < batches.size()) next = std::async(std::launch::async, assemble, batches[b + 1]);
    optimizer.zero_grad();
    const torch::Tensor loss =
        forward_loss(net->NormalizeRgb(batch.rgb), net->NormalizeGrid(batch.grid), batch);
    loss.backward();
    optimizer.step();
    const double value = loss.item<double>();
    Require(std::isfinite(value), "bench train: the loss is not finite ({})", value);
    if (int(b) >= o.warmup) loss_sum += value;
  }
  r.samples_per_s = double(o.steps) * o.batch_size / (MsSince(t0) / 1000.0);
  r.loss = loss_sum / o.steps;

  // as many steps again, each phase timed on its own (data in this thread)
  for (size_t b = 0; b < phase_batches.size(); ++b) {
    const bool timed = int(b) >= o.warmup;
    auto tick = [&](double* into, Clock::time_point since) {
      if (timed) *into += MsSince(since);
    };
    Clock::time_point t = Clock::now();
    const Batch batch = assemble(phase_batches[b]);
    tick(&r.phases.data_ms, t);
    t = Clock::now();
    const torch::Tensor rgb_n = net->NormalizeRgb(batch.rgb), grid_n = net->NormalizeGrid(batch.grid);
    tick(&r.phases.normalize_ms, t);
    t = Clock::now();
    const torch::Tensor loss = forward_loss(rgb_n, grid_n, batch);
    tick(&r.phases.forward_ms, t);
    t = Clock::now();
    loss.backward();
    tick(&r.phases.backward_ms, t);
    t = Clock::now();
    optimizer.step();
    optimizer.zero_grad();
    tick(&r.phases.optimizer_ms, t);
  }
  for (double* v : {&r.phases.data_ms, &r.phases.normalize_ms, &r.phases.forward_ms,
                    &r.phases.backward_ms, &r.phases.optimizer_ms})
    *v /= o.steps;
  return r;
}

nlohmann::ordered_json PhasesJson(const TrainPhases& p) {
  nlohmann::ordered_json j;
  j["data_ms"] = p.data_ms;
  j["normalize_ms"] = p.normalize_ms;
  j["forward_ms"] = p.forward_ms;
  j["backward_ms"] = p.backward_ms;
  j["optimizer_ms"] = p.optimizer_ms;
  j["total_ms"] = p.total_ms();
  return j;
}

}  // namespace

std::string CpuIsa() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("flags", 0) != 0) continue;
    std::istringstream words(line.substr(line.find(':') + 1));
    std::vector<std::string> flags;
    for (std::string w; words >> w;) flags.push_back(w);
    auto has = [&](const char* f) { return std::find(flags.begin(), flags.end(), f) != flags.end(); };
    std::string isa = has("avx512_bf16") ? "avx512_bf16"
                      : has("avx512f")   ? "avx512f"
                      : has("avx2")      ? "avx2"
                                         : "baseline";
    return has("amx_tile") ? "amx+" + isa : isa;
  }
  return "unknown";
}

TrainBenchResult BenchTrain(const TrainBenchOptions& o, const data::WindowSource* source) {
  Require(o.precision == "fp32" || o.precision == "bf16",
          "bench train: precision must be fp32 or bf16, got '{}'", o.precision);
  Require(o.steps >= 1 && o.warmup >= 0 && o.batch_size >= 1 && o.threads >= 1,
          "bench train: steps, batch size and threads must be >= 1 (got {}, {}, {})", o.steps,
          o.batch_size, o.threads);
  NetConfig net = o.net;
  std::optional<data::InMemoryWindows> synthetic;
  if (source == nullptr) {
    // enough distinct windows that batches differ; each is ~2 MB at 256x256
    synthetic.emplace(
        MakeSyntheticWindows({o.k, o.l, o.resolution, o.resolution}, 2 * o.batch_size, 3));
    source = &*synthetic;
  }
  const data::WindowShape shape = source->shape();
  net.k = shape.k;
  net.l = shape.l;
  net.image_size = shape.image_size;
  net.grid_size = shape.grid_size;
  net.Validate();
  at::globalContext().setFlushDenormal(true);
  torch::set_num_threads(o.threads);

  TrainBenchResult r;
  r.resolution = shape.image_size;
  r.k = shape.k;
  r.l = shape.l;
  r.threads = o.threads;
  r.batch_size = o.batch_size;
  r.steps = o.steps;
  r.precision = o.precision;
  r.isa = CpuIsa();
  r.gflop_per_sample = TrainFlopsPerSample(net) / 1e9;
  r.parameters = Gesture2PathNet(net)->ParameterCount();
  if (o.baseline) {
    const PathResult base = RunPath(o, net, *source, true);
    r.baseline_samples_per_s = base.samples_per_s;
    r.baseline_loss = base.loss;
    r.baseline_phases = base.phases;
  }
  const PathResult now = RunPath(o, net, *source, false);
  r.samples_per_s = now.samples_per_s;
  r.loss = now.loss;
  r.phases = now.phases;
  r.speedup = r.baseline_samples_per_s > 0 ? r.samples_per_s / r.baseline_samples_per_s : 0;
  r.gflops_achieved = r.gflop_per_sample * r.samples_per_s;
  r.peak_rss_mb = PeakRssMb();
  return r;
}

std::string ToJsonString(const TrainBenchResult& r) {
  nlohmann::ordered_json j;
  j["resolution"] = r.resolution;
  j["k"] = r.k;
  j["l"] = r.l;
  j["threads"] = r.threads;
  j["batch_size"] = r.batch_size;
  j["steps"] = r.steps;
  j["data"] = r.data.empty() ? "synthetic" : r.data;
  j["precision"] = r.precision;
  j["isa"] = r.isa;
  j["samples_per_s"] = r.samples_per_s;
  j["baseline_samples_per_s"] = r.baseline_samples_per_s;
  j["speedup"] = r.speedup;
  j["gflop_per_sample"] = r.gflop_per_sample;
  j["gflops_achieved"] = r.gflops_achieved;
  j["loss"] = r.loss;
  j["baseline_loss"] = r.baseline_loss;
  j["phases"] = PhasesJson(r.phases);
  j["baseline_phases"] = PhasesJson(r.baseline_phases);
  j["peak_rss_mb"] = r.peak_rss_mb;
  j["parameters"] = r.parameters;
  return j.dump();
}

}  // namespace g2p::model
