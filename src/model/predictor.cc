#include "g2p/model/predictor.h"

#include <ATen/autocast_mode.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "convert.h"
#include "g2p/core/error.h"
#include "g2p/model/bench.h"
#include "g2p/model/net.h"

namespace g2p::model {

using internal::ConvertFrame;
using internal::ConvertGrid;

struct Predictor::Impl {
  Gesture2PathNet net{nullptr};
  CheckpointInfo info;
  // preallocated, already-normalized network inputs (batch 1)
  torch::Tensor rgb_n, grid_n, tau;
  InputMaps maps;  // raw value -> normalized value
};

Predictor::Predictor(const std::string& checkpoint_path, const PredictorOptions& options,
                     const NetConfig* expected)
    : impl_(std::make_unique<Impl>()) {
  if (options.tune_malloc) TuneMalloc();
  at::globalContext().setFlushDenormal(true);  // denormals are very slow on the CPU
  torch::set_num_threads(std::max(1, options.threads));
  LoadedCheckpoint loaded = LoadCheckpoint(checkpoint_path, expected);
  Impl& m = *impl_;
  m.net = loaded.net;
  m.info = loaded.info;
  m.net->eval();
  const NetConfig& c = m.info.net;
  m.rgb_n = torch::zeros({1, 3, c.k, c.image_size, c.image_size});
  m.grid_n = torch::zeros({1, 1, c.k, c.grid_size, c.grid_size});
  m.tau = torch::zeros({1, 2});
  m.maps = m.net->Maps();  // the maps of NormalizeRgb / NormalizeGrid
  if (options.warm_up) {
    c10::InferenceMode guard;
    m.net->ForwardNormalized(m.rgb_n, m.grid_n, m.tau);
  }
}

Predictor::~Predictor() = default;
Predictor::Predictor(Predictor&&) noexcept = default;
Predictor& Predictor::operator=(Predictor&&) noexcept = default;

const NetConfig& Predictor::net_config() const { return impl_->info.net; }
const CheckpointInfo& Predictor::info() const { return impl_->info; }

data::WindowShape Predictor::shape() const {
  const NetConfig& c = impl_->info.net;
  return {c.k, c.l, c.image_size, c.grid_size};
}

void Predictor::Predict(const uint8_t* const* rgb_frames, const int8_t* const* grids,
                        std::array<float, 2> tau, float* deltas_out) {
  Impl& m = *impl_;
  const NetConfig& c = m.info.net;
  c10::InferenceMode guard;
  if (!c.blind) {
    // HWC uint8 frames -> normalized (3, k, H, W) planes
    const size_t hw = size_t(c.image_size) * c.image_size;
    float* dst = m.rgb_n.data_ptr<float>();
    for (int t = 0; t < c.k; ++t)
      ConvertFrame(rgb_frames[t], hw, m.maps.rgb_scale, m.maps.rgb_offset,
                   dst + (size_t(0) * c.k + t) * hw, dst + (size_t(1) * c.k + t) * hw,
                   dst + (size_t(2) * c.k + t) * hw);
    // int8 grids -> normalized (1, k, G, G)
    const size_t gg = size_t(c.grid_size) * c.grid_size;
    float* gdst = m.grid_n.data_ptr<float>();
    for (int t = 0; t < c.k; ++t)
      ConvertGrid(grids[t], gg, m.maps.grid_free, m.maps.grid_occupied, m.maps.grid_unknown,
                  gdst + size_t(t) * gg);
  }
  float* tau_p = m.tau.data_ptr<float>();
  tau_p[0] = tau[0];
  tau_p[1] = tau[1];
  const torch::Tensor out = m.net->ForwardNormalized(m.rgb_n, m.grid_n, m.tau).contiguous();
  std::memcpy(deltas_out, out.data_ptr<float>(), sizeof(float) * size_t(c.l) * 2);
}

std::vector<float> Predictor::Predict(const data::Window& window) {
  const NetConfig& c = impl_->info.net;
  const size_t frame = size_t(c.image_size) * c.image_size * 3;
  const size_t cells = size_t(c.grid_size) * c.grid_size;
  Require(window.rgb.size() == frame * c.k,
          "window rgb has {} bytes, the network needs k * {} * {} * 3 = {}", window.rgb.size(),
          c.image_size, c.image_size, frame * c.k);
  Require(window.occupancy.size() == cells * c.k,
          "window occupancy has {} cells, the network needs k * {} * {} = {}",
          window.occupancy.size(), c.grid_size, c.grid_size, cells * c.k);
  std::vector<const uint8_t*> frames(size_t(c.k));
  std::vector<const int8_t*> grids(size_t(c.k));
  for (int t = 0; t < c.k; ++t) {
    frames[size_t(t)] = window.rgb.data() + size_t(t) * frame;
    grids[size_t(t)] = window.occupancy.data() + size_t(t) * cells;
  }
  std::vector<float> out(size_t(c.l) * 2);
  Predict(frames.data(), grids.data(), window.tau, out.data());
  return out;
}

void WriteRandomCheckpoint(const std::string& path, const NetConfig& net, uint64_t seed) {
  torch::manual_seed(seed);
  Gesture2PathNet model(net);
  SaveCheckpoint(path, *model, CheckpointMeta{});
}

BenchResult BenchModel(const BenchOptions& o) {
  using Clock = std::chrono::steady_clock;
  auto ms_since = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  BenchResult r;
  r.resolution = o.resolution;
  r.k = o.k;
  r.l = o.l;
  r.threads = o.threads;
  r.train_threads = o.train_threads;
  NetConfig net = o.net;
  net.k = o.k;
  net.l = o.l;
  net.image_size = net.grid_size = o.resolution;
  net.Validate();
  TuneMalloc();

  // a random network through the real checkpoint + Predictor path
  torch::manual_seed(0);
  Gesture2PathNet model(net);
  r.parameters = model->ParameterCount();
  const std::string tmp =
      (std::filesystem::temp_directory_path() / fmt::format("g2p_bench_model_{}.pt", ::getpid()))
          .string();
  SaveCheckpoint(tmp, *model, CheckpointMeta{});
  PredictorOptions po;
  po.threads = o.threads;
  po.warm_up = false;
  Predictor predictor(tmp, po);
  std::filesystem::remove(tmp);

  // random frames and grids
  const size_t frame = size_t(o.resolution) * o.resolution * 3;
  const size_t cells = size_t(o.resolution) * o.resolution;
  std::vector<uint8_t> rgb(frame * o.k);
  std::vector<int8_t> grid(cells * o.k);
  uint32_t state = 12345;
  for (auto& v : rgb) v = uint8_t((state = state * 1664525u + 1013904223u) >> 24);
  for (auto& v : grid)
    v = int8_t(((state = state * 1664525u + 1013904223u) >> 24) % 3 == 0 ? 100 : 0);
  std::vector<const uint8_t*> frames;
  std::vector<const int8_t*> grids;
  for (int t = 0; t < o.k; ++t) {
    frames.push_back(rgb.data() + size_t(t) * frame);
    grids.push_back(grid.data() + size_t(t) * cells);
  }
  std::vector<float> out(size_t(o.l) * 2);

  // cold call, warm-up, then timed batch-1 predictions
  Require(o.precision == "fp32" || o.precision == "bf16",
          "bench model: precision must be fp32 or bf16, got '{}'", o.precision);
  r.precision = o.precision;
  at::autocast::set_cpu_enabled(o.precision == "bf16");
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  auto t0 = Clock::now();
  predictor.Predict(frames.data(), grids.data(), {3.f, 0.5f}, out.data());
  r.first_call_ms = ms_since(t0);
  for (int i = 0; i < 10; ++i)
    predictor.Predict(frames.data(), grids.data(), {3.f, 0.5f}, out.data());
  // wall time, and the calling thread's CPU time (what an idle core would take with 1 thread)
  auto thread_cpu_ms = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  };
  std::vector<double> ms, cpu_ms;
  for (int i = 0; i < std::max(1, o.iterations); ++i) {
    const double c0 = thread_cpu_ms();
    t0 = Clock::now();
    predictor.Predict(frames.data(), grids.data(), {3.f, 0.5f}, out.data());
    ms.push_back(ms_since(t0));
    cpu_ms.push_back(thread_cpu_ms() - c0);
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu_ms.begin(), cpu_ms.end());
  auto pct = [](const std::vector<double>& v, double p) {
    return v[std::min(v.size() - 1, size_t(p * double(v.size())))];
  };
  r.infer_ms_p50 = pct(ms, 0.5);
  r.infer_ms_p99 = pct(ms, 0.99);
  r.infer_cpu_ms_p50 = pct(cpu_ms, 0.5);
  r.infer_cpu_ms_p99 = pct(cpu_ms, 0.99);
  double sum = 0;
  for (double v : ms) sum += v;
  r.infer_ms_mean = sum / double(ms.size());
  at::autocast::set_cpu_enabled(false);
  at::autocast::clear_cache();

  // training throughput: Adam steps on random batches
  if (o.train_batches > 0) {
    torch::set_num_threads(std::max(1, o.train_threads));
    model->train();
    torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(1e-3));
    const int64_t b = o.train_batch_size;
    Batch batch;
    batch.rgb = torch::randint(0, 256, {b, o.k, o.resolution, o.resolution, 3}).to(torch::kUInt8);
    batch.grid = (torch::randint(0, 3, {b, o.k, o.resolution, o.resolution}) * 50).to(torch::kInt8);
    batch.tau = torch::randn({b, 2});
    batch.deltas = torch::randn({b, o.l, 2}) * 0.05;
    auto step = [&] {
      optimizer.zero_grad();
      DeltaL2(model->forward(batch.rgb, batch.grid, batch.tau), batch.deltas).backward();
      optimizer.step();
    };
    step();
    t0 = Clock::now();
    for (int i = 0; i < o.train_batches; ++i) step();
    r.train_samples_per_s = double(o.train_batches * b) / (ms_since(t0) / 1000.0);
    torch::set_num_threads(std::max(1, o.threads));
  }
  return r;
}

std::string ToJsonString(const BenchResult& r) {
  nlohmann::ordered_json j;
  j["resolution"] = r.resolution;
  j["k"] = r.k;
  j["l"] = r.l;
  j["threads"] = r.threads;
  j["train_threads"] = r.train_threads;
  j["precision"] = r.precision;
  j["infer_ms_p50"] = r.infer_ms_p50;
  j["infer_ms_p99"] = r.infer_ms_p99;
  j["infer_ms_mean"] = r.infer_ms_mean;
  j["infer_cpu_ms_p50"] = r.infer_cpu_ms_p50;
  j["infer_cpu_ms_p99"] = r.infer_cpu_ms_p99;
  j["first_call_ms"] = r.first_call_ms;
  j["train_samples_per_s"] = r.train_samples_per_s;
  j["parameters"] = r.parameters;
  return j.dump();
}

}  // namespace g2p::model
