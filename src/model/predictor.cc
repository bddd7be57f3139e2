#include "g2p/core/clock.h"
#include "g2p/model/predictor.h"

#include <ATen/autocast_mode.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <caffe2/serialize/inline_container.h>
#include <torch/script.h>

#include "convert.h"
#include "g2p/core/config.h"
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
  torch::Tensor inputs;  // raw channel values (1, k, input_dim); undefined without inputs
  InputMaps maps;  // raw value -> normalized value
  // a TorchScript module instead of `net`: it takes the raw inputs (batch 1), preallocated
  std::optional<torch::jit::Module> script;
  torch::Tensor rgb_raw, grid_raw;
};

namespace {

constexpr const char* kScriptMeta = "g2p_meta.json";
constexpr const char* kScriptFormat = "gesture2path-torchscript-v1";

// the TorchScript module's arguments: rgb, grid, tau (and the inputs when the net has them)
std::vector<torch::jit::IValue> ScriptArgs(const torch::Tensor& rgb, const torch::Tensor& grid,
                                           const torch::Tensor& tau, const torch::Tensor& inputs) {
  std::vector<torch::jit::IValue> args{rgb, grid, tau};
  if (inputs.defined()) args.emplace_back(inputs);
  return args;
}

}  // namespace

// a TorchScript archive carries extra/g2p_meta.json; a project checkpoint does not
bool IsTorchScriptModel(const std::string& path) {
  if (!std::filesystem::exists(path)) return false;
  try {
    caffe2::serialize::PyTorchStreamReader reader(path);
    return reader.hasRecord(std::string("extra/") + kScriptMeta);
  } catch (const std::exception&) {
    return false;  // not a zip archive: LoadCheckpoint reports it
  }
}

void Predictor::LoadScript(const std::string& path, const NetConfig* expected) {
  Impl& m = *impl_;
  torch::jit::ExtraFilesMap extra{{kScriptMeta, ""}};
  try {
    m.script = torch::jit::load(path, c10::nullopt, extra);
  } catch (const std::exception& e) {
    const std::string what = e.what();
    Fail("TorchScript model '{}' cannot be loaded: {}", path, what.substr(0, what.find('\n')));
  }
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(extra[kScriptMeta]);
  } catch (const std::exception& e) {
    Fail("TorchScript model '{}': extra/{} is not JSON: {}", path, kScriptMeta, e.what());
  }
  Require(meta.value("format", "") == kScriptFormat,
          "TorchScript model '{}': extra/{} has format '{}', expected '{}'", path, kScriptMeta,
          meta.value("format", ""), kScriptFormat);
  Require(meta.contains("net"), "TorchScript model '{}': extra/{} has no 'net'", path, kScriptMeta);
  m.info.net = ParseConfigString<NetConfig>(meta["net"].dump(), path + ": extra/g2p_meta.json net");
  m.info.net.Validate();
  if (meta.contains("epoch")) m.info.epoch = meta["epoch"].get<int>();
  if (meta.contains("best_val_l2")) m.info.best_val_l2 = meta["best_val_l2"].get<double>();
  if (expected)
    Require(m.info.net == *expected, "TorchScript model '{}' was exported for a different network",
            path);
  m.script->eval();
  for (const auto& p : m.script->named_parameters())
    RequireFiniteTensor(p.value, p.name, path, "TorchScript model");
  const NetConfig& c = m.info.net;
  m.rgb_raw = torch::zeros({1, c.k, c.image_size, c.image_size, 3}, torch::kUInt8);
  m.grid_raw = torch::zeros({1, c.k, c.grid_size, c.grid_size}, torch::kInt8);
  m.tau = torch::zeros({1, 2});
  if (c.input_dim > 0) m.inputs = torch::zeros({1, c.k, c.input_dim});
  // one call checks the module's signature and output shape now, not at the first step
  torch::Tensor out;
  try {
    c10::InferenceMode guard;
    out = m.script->forward(ScriptArgs(m.rgb_raw, m.grid_raw, m.tau, m.inputs)).toTensor();
  } catch (const std::exception& e) {
    const std::string what = e.what();
    Fail("TorchScript model '{}': forward(rgb uint8 (1, {}, {}, {}, 3), grid int8 (1, {}, {}, {}), "
         "tau float (1, 2)) failed: {}", path, c.k, c.image_size, c.image_size, c.k, c.grid_size,
         c.grid_size, what.substr(0, what.find('\n')));
  }
  Require(out.numel() == int64_t(c.l) * 2 && out.scalar_type() == torch::kFloat,
          "TorchScript model '{}': forward must return float (1, {}, 2) deltas, got {} values of {}",
          path, c.l, out.numel(), std::string(c10::toString(out.scalar_type())));
}

void Predictor::PredictScript(const uint8_t* const* rgb_frames, const int8_t* const* grids,
                              std::array<float, 2> tau, float* deltas_out) {
  Impl& m = *impl_;
  const NetConfig& c = m.info.net;
  c10::InferenceMode guard;
  const size_t frame = size_t(c.image_size) * c.image_size * 3;
  const size_t cells = size_t(c.grid_size) * c.grid_size;
  uint8_t* rgb = m.rgb_raw.data_ptr<uint8_t>();
  int8_t* grid = m.grid_raw.data_ptr<int8_t>();
  for (int t = 0; t < c.k; ++t) {
    std::memcpy(rgb + size_t(t) * frame, rgb_frames[t], frame);
    std::memcpy(grid + size_t(t) * cells, grids[t], cells);
  }
  float* tau_p = m.tau.data_ptr<float>();
  tau_p[0] = tau[0];
  tau_p[1] = tau[1];
  const torch::Tensor out =
      m.script->forward(ScriptArgs(m.rgb_raw, m.grid_raw, m.tau, m.inputs)).toTensor().to(torch::kFloat).contiguous();
  std::memcpy(deltas_out, out.data_ptr<float>(), sizeof(float) * size_t(c.l) * 2);
}

Predictor::Predictor(const std::string& checkpoint_path, const PredictorOptions& options,
                     const NetConfig* expected)
    : impl_(std::make_unique<Impl>()) {
  if (options.tune_malloc) TuneMalloc();
  at::globalContext().setFlushDenormal(true);  // denormals are very slow on the CPU
  torch::set_num_threads(std::max(1, options.threads));
  if (IsTorchScriptModel(checkpoint_path)) {
    LoadScript(checkpoint_path, expected);
    return;
  }
  LoadedCheckpoint loaded = LoadCheckpoint(checkpoint_path, expected);
  Impl& m = *impl_;
  m.net = loaded.net;
  m.info = loaded.info;
  m.net->eval();
  const NetConfig& c = m.info.net;
  m.rgb_n = torch::zeros({1, 3, c.k, c.image_size, c.image_size});
  m.grid_n = torch::zeros({1, 1, c.k, c.grid_size, c.grid_size});
  m.tau = torch::zeros({1, 2});
  if (c.input_dim > 0) m.inputs = torch::zeros({1, c.k, c.input_dim});
  m.maps = m.net->Maps();  // the maps of NormalizeRgb / NormalizeGrid
  if (options.warm_up) {
    c10::InferenceMode guard;
    m.net->ForwardNormalized(m.rgb_n, m.grid_n, m.tau, m.inputs);
  }
}

Predictor::~Predictor() = default;
Predictor::Predictor(Predictor&&) noexcept = default;
Predictor& Predictor::operator=(Predictor&&) noexcept = default;

const NetConfig& Predictor::net_config() const { return impl_->info.net; }
const CheckpointInfo& Predictor::info() const { return impl_->info; }

data::WindowShape Predictor::shape() const {
  const NetConfig& c = impl_->info.net;
  return {c.k, c.l, c.image_size, c.grid_size, c.inputs,
          std::vector<float>(size_t(c.input_dim), 1.f)};
}

void Predictor::CopyInputs(const float* const* inputs) {
  Impl& m = *impl_;
  const NetConfig& c = m.info.net;
  if (c.input_dim == 0) return;
  Require(inputs != nullptr, "the network reads the input channels [{}]: Predict needs them",
          fmt::join(c.inputs, ", "));
  float* dst = m.inputs.data_ptr<float>();
  for (int t = 0; t < c.k; ++t)
    std::memcpy(dst + size_t(t) * c.input_dim, inputs[t], sizeof(float) * size_t(c.input_dim));
}

void Predictor::Predict(const uint8_t* const* rgb_frames, const int8_t* const* grids,
                        std::array<float, 2> tau, float* deltas_out, const float* const* inputs) {
  Impl& m = *impl_;
  CopyInputs(inputs);
  if (m.script) return PredictScript(rgb_frames, grids, tau, deltas_out);
  const NetConfig& c = m.info.net;
  c10::InferenceMode guard;
  FillInputs(rgb_frames, grids, tau);
  const torch::Tensor out =
      m.net->ForwardNormalized(m.rgb_n, m.grid_n, m.tau, m.inputs).contiguous();
  std::memcpy(deltas_out, out.data_ptr<float>(), sizeof(float) * size_t(c.l) * 2);
}

int Predictor::answer_classes() const {
  const NetConfig& c = impl_->info.net;
  return c.answer_heads && !impl_->script ? c.gesture_classes : 0;
}

void Predictor::PredictAnswers(const uint8_t* const* rgb_frames, const int8_t* const* grids,
                               std::array<float, 2> tau, float* answers_out, float* logits_out,
                               const float* const* inputs) {
  Impl& m = *impl_;
  const NetConfig& c = m.info.net;
  Require(!m.script && c.answer_heads,
          "PredictAnswers needs a checkpoint with answer heads (train.net.answer_heads)");
  CopyInputs(inputs);
  c10::InferenceMode guard;
  FillInputs(rgb_frames, grids, tau);
  torch::Tensor logits;
  const torch::Tensor out =
      m.net->ForwardAnswers(m.rgb_n, m.grid_n, m.tau, m.inputs, &logits).contiguous();
  logits = logits.contiguous();
  std::memcpy(answers_out, out.data_ptr<float>(),
              sizeof(float) * size_t(c.gesture_classes) * size_t(c.l) * 2);
  std::memcpy(logits_out, logits.data_ptr<float>(), sizeof(float) * size_t(c.gesture_classes));
}

void Predictor::FillInputs(const uint8_t* const* rgb_frames, const int8_t* const* grids,
                           std::array<float, 2> tau) {
  Impl& m = *impl_;
  const NetConfig& c = m.info.net;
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
  Require(window.inputs.size() == size_t(c.k) * size_t(c.input_dim),
          "window inputs have {} values, the network needs k * {} = {}", window.inputs.size(),
          c.input_dim, size_t(c.k) * size_t(c.input_dim));
  std::vector<const uint8_t*> frames(size_t(c.k));
  std::vector<const int8_t*> grids(size_t(c.k));
  std::vector<const float*> inputs(size_t(c.k));
  for (int t = 0; t < c.k; ++t) {
    frames[size_t(t)] = window.rgb.data() + size_t(t) * frame;
    grids[size_t(t)] = window.occupancy.data() + size_t(t) * cells;
    inputs[size_t(t)] = window.inputs.data() + size_t(t) * size_t(c.input_dim);
  }
  std::vector<float> out(size_t(c.l) * 2);
  Predict(frames.data(), grids.data(), window.tau, out.data(), inputs.data());
  return out;
}

void WriteRandomCheckpoint(const std::string& path, const NetConfig& net, uint64_t seed) {
  torch::manual_seed(seed);
  Gesture2PathNet model(net);
  SaveCheckpoint(path, *model, CheckpointMeta{});
}

namespace {

// the benchmark's network shape: o.net at o.k, o.l and o.resolution
NetConfig BenchNetConfig(const BenchOptions& o) {
  NetConfig net = o.net;
  net.k = o.k;
  net.l = o.l;
  net.image_size = net.grid_size = o.resolution;
  net.Validate();
  return net;
}

// `model` through the real checkpoint + Predictor path (a temporary checkpoint file)
Predictor BenchPredictor(Gesture2PathNet& model, int threads) {
  const std::string tmp =
      (std::filesystem::temp_directory_path() / fmt::format("g2p_bench_model_{}.pt", ::getpid()))
          .string();
  SaveCheckpoint(tmp, *model, CheckpointMeta{});
  PredictorOptions po;
  po.threads = threads;
  po.warm_up = false;
  Predictor predictor(tmp, po);
  std::filesystem::remove(tmp);
  return predictor;
}

// the benchmark's random frames and grids, and the per-step pointers Predict takes
struct BenchInputs {
  std::vector<uint8_t> rgb;
  std::vector<int8_t> grid;
  std::vector<const uint8_t*> frames;
  std::vector<const int8_t*> grids;
};

// fills `in` with k random frames and grids of o.resolution
void RandomInputs(const BenchOptions& o, BenchInputs* in) {
  const size_t frame = size_t(o.resolution) * o.resolution * 3;
  const size_t cells = size_t(o.resolution) * o.resolution;
  in->rgb.resize(frame * o.k);
  in->grid.resize(cells * o.k);
  uint32_t state = 12345;
  for (auto& v : in->rgb) v = uint8_t((state = state * 1664525u + 1013904223u) >> 24);
  for (auto& v : in->grid)
    v = int8_t(((state = state * 1664525u + 1013904223u) >> 24) % 3 == 0 ? 100 : 0);
  for (int t = 0; t < o.k; ++t) {
    in->frames.push_back(in->rgb.data() + size_t(t) * frame);
    in->grids.push_back(in->grid.data() + size_t(t) * cells);
  }
}

// cold call, warm-up, then timed batch-1 predictions: the inference fields of `r`
void TimeInference(const BenchOptions& o, Predictor& predictor, const BenchInputs& in,
                   BenchResult* r) {
  using Clock = std::chrono::steady_clock;
  std::vector<float> out(size_t(o.l) * 2);
  Require(o.precision == "fp32" || o.precision == "bf16",
          "bench model: precision must be fp32 or bf16, got '{}'", o.precision);
  r->precision = o.precision;
  at::autocast::set_cpu_enabled(o.precision == "bf16");
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  auto t0 = Clock::now();
  predictor.Predict(in.frames.data(), in.grids.data(), {3.f, 0.5f}, out.data());
  r->first_call_ms = MsSince(t0);
  for (int i = 0; i < 10; ++i)
    predictor.Predict(in.frames.data(), in.grids.data(), {3.f, 0.5f}, out.data());
  // wall time, and the calling thread's CPU time (what an idle core would take with 1 thread)
  std::vector<double> ms, cpu_ms;
  for (int i = 0; i < std::max(1, o.iterations); ++i) {
    const double c0 = ThreadCpuMs();
    t0 = Clock::now();
    predictor.Predict(in.frames.data(), in.grids.data(), {3.f, 0.5f}, out.data());
    ms.push_back(MsSince(t0));
    cpu_ms.push_back(ThreadCpuMs() - c0);
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu_ms.begin(), cpu_ms.end());
  auto pct = [](const std::vector<double>& v, double p) {
    return v[std::min(v.size() - 1, size_t(p * double(v.size())))];
  };
  r->infer_ms_p50 = pct(ms, 0.5);
  r->infer_ms_p99 = pct(ms, 0.99);
  r->infer_cpu_ms_p50 = pct(cpu_ms, 0.5);
  r->infer_cpu_ms_p99 = pct(cpu_ms, 0.99);
  double sum = 0;
  for (double v : ms) sum += v;
  r->infer_ms_mean = sum / double(ms.size());
  at::autocast::set_cpu_enabled(false);
  at::autocast::clear_cache();
}

// training throughput: samples per second of Adam steps on random batches
double TrainSamplesPerS(const BenchOptions& o, Gesture2PathNet& model) {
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
    DeltaL2(model->forward(batch.rgb, batch.grid, batch.tau, batch.inputs), batch.deltas).backward();
    optimizer.step();
  };
  step();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.train_batches; ++i) step();
  const double samples_per_s = double(o.train_batches * b) / (MsSince(t0) / 1000.0);
  torch::set_num_threads(std::max(1, o.threads));
  return samples_per_s;
}

}  // namespace

BenchResult BenchModel(const BenchOptions& o) {
  BenchResult r;
  r.resolution = o.resolution;
  r.k = o.k;
  r.l = o.l;
  r.threads = o.threads;
  r.train_threads = o.train_threads;
  const NetConfig net = BenchNetConfig(o);
  TuneMalloc();

  // a random network through the real checkpoint + Predictor path
  torch::manual_seed(0);
  Gesture2PathNet model(net);
  r.parameters = model->ParameterCount();
  Predictor predictor = BenchPredictor(model, o.threads);
  BenchInputs inputs;
  RandomInputs(o, &inputs);
  TimeInference(o, predictor, inputs, &r);
  if (o.train_batches > 0) r.train_samples_per_s = TrainSamplesPerS(o, model);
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
