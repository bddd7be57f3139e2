// libFuzzer target: the checkpoint loader (ReadCheckpointInfo, LoadCheckpoint) and the first
// forward pass of what it loaded. The first input byte picks the mutation:
//   even (with G2P_FUZZ_CHECKPOINT_BYTES=1; else as odd): the rest is the file itself
//         (byte-level: torch's zip archive and pickles);
//   odd:  structure-aware: a checkpoint of a small net is written with the input deciding each
//         entry: the format string, the net config and normalization JSON (edited key by key or
//         replaced by fuzzed text), the scalars (any dtype or shape), and the weights (one
//         parameter or buffer replaced by a tensor of another shape or with NaN/inf, or the
//         weights of another architecture).
// A checkpoint that loads must run: a forward pass on zero input may not throw.

#include <fuzzer/FuzzedDataProvider.h>
#include <torch/torch.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>

#include "fuzz_util.h"
#include "g2p/core/config.h"
#include "g2p/model/net.h"
#include "g2p/model/predictor.h"

namespace {

using namespace g2p;
using model::NetConfig;

NetConfig SmallNet(bool with_inputs) {
  NetConfig c;
  c.k = 2;
  c.l = 2;
  c.image_size = c.grid_size = 8;
  c.rgb_channels = {4};
  c.grid_channels = {4};
  c.pool_depth = c.pool_size = 1;
  c.embed_dim = c.hidden = 8;
  if (with_inputs) {
    c.inputs = {"speed"};
    c.input_dim = 2;
  }
  return c;
}

torch::Tensor Bytes(const std::string& s) {
  torch::Tensor t = torch::empty({int64_t(s.size())}, torch::kUInt8);
  if (!s.empty()) std::memcpy(t.data_ptr<uint8_t>(), s.data(), s.size());
  return t;
}

// JSON text even of fuzzed strings (invalid UTF-8 replaced: the writer's own JSON is valid)
std::string Dump(const nlohmann::ordered_json& json) {
  return json.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

// `json` with one key set to a fuzzed value, or replaced by fuzzed text
std::string EditJson(nlohmann::ordered_json json, FuzzedDataProvider& in) {
  if (in.ConsumeIntegralInRange(0, 7) == 0) return in.ConsumeRandomLengthString(128);
  if (json.empty()) return Dump(json);
  auto it = json.begin();
  std::advance(it, in.ConsumeIntegralInRange<size_t>(0, json.size() - 1));
  switch (in.ConsumeIntegralInRange(0, 6)) {
    case 0: json.erase(it); break;
    case 1: *it = in.ConsumeIntegral<int32_t>(); break;
    case 2: *it = in.ConsumeIntegralInRange(-4, 300); break;
    case 3: *it = in.ConsumeRandomLengthString(16); break;
    case 4: *it = nlohmann::ordered_json::array({in.ConsumeIntegral<int16_t>()}); break;
    case 5: *it = in.ConsumeFloatingPoint<double>(); break;
    default: *it = nullptr;
  }
  return Dump(json);
}

torch::Tensor Tensor(FuzzedDataProvider& in, bool floating = false) {
  std::vector<int64_t> shape(size_t(in.ConsumeIntegralInRange(0, 3)));
  for (auto& d : shape) d = in.ConsumeIntegralInRange(0, 9);
  const torch::Dtype types[] = {torch::kFloat, torch::kDouble, torch::kInt64, torch::kUInt8};
  torch::Tensor t = torch::zeros(shape, floating ? torch::kFloat : in.PickValueInArray(types));
  if (t.numel() > 0 && t.is_floating_point()) {
    const double fill[] = {std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(), 1e30, 0.5};
    t.view(-1)[0] = in.PickValueInArray(fill);
  }
  return t;
}

// a checkpoint of SmallNet written entry by entry as the input decides
std::string StructuredCheckpoint(FuzzedDataProvider& in) {
  const NetConfig config = SmallNet(in.ConsumeBool());
  model::Gesture2PathNet net(config);
  torch::serialize::OutputArchive archive;
  auto pick = [&](const char* key, const std::string& valid) {
    if (in.ConsumeIntegralInRange(0, 5) == 0) return;  // entry missing
    archive.write(key, in.ConsumeIntegralInRange(0, 3) == 0 ? Tensor(in) : Bytes(valid));
  };
  pick("g2p_format", in.ConsumeIntegralInRange(0, 9) ? "gesture2path-checkpoint-v1"
                                                     : in.ConsumeRandomLengthString(32));
  pick("g2p_net_config", EditJson(ToJson(config), in));
  pick("g2p_norm_stats", EditJson(ToJson(net->GetStats()), in));
  archive.write("g2p_epoch", in.ConsumeBool() ? torch::tensor(int64_t(3)) : Tensor(in));
  archive.write("g2p_best_val_l2", in.ConsumeBool() ? torch::tensor(0.5) : Tensor(in));
  pick("g2p_run_config", in.ConsumeRandomLengthString(32));
  pick("g2p_train_state", in.ConsumeRandomLengthString(32));
  torch::NoGradGuard no_grad;
  auto params = net->named_parameters();
  auto buffers = net->named_buffers();
  const int which = in.ConsumeIntegralInRange(0, 3);
  if (which == 1 && params.size() > 0)
    params[in.ConsumeIntegralInRange<size_t>(0, params.size() - 1)].value().set_data(Tensor(in, true));
  if (which == 2 && buffers.size() > 0)
    buffers[in.ConsumeIntegralInRange<size_t>(0, buffers.size() - 1)].value().set_data(Tensor(in));
  torch::serialize::OutputArchive weights;
  if (which == 3) {
    NetConfig other = config;
    other.hidden = in.ConsumeIntegralInRange(1, 12);
    other.rgb_channels = {in.ConsumeIntegralInRange(1, 6)};
    model::Gesture2PathNet(other)->save(weights);
  } else {
    net->save(weights);
  }
  if (in.ConsumeIntegralInRange(0, 9)) archive.write("net", weights);
  std::ostringstream bytes;
  archive.save_to(bytes);
  return bytes.str();
}

// the first step of a policy with this checkpoint: one window of zeros
void ForwardOnce(model::Gesture2PathNetImpl& net) {
  const NetConfig& c = net.config();
  const int64_t k = c.k, s = c.image_size, g = c.grid_size;
  if (k * s * s > (1 << 20) || k * g * g > (1 << 20)) return;  // too big to run per input
  torch::NoGradGuard no_grad;
  const auto inputs = c.inputs.empty() ? torch::Tensor() : torch::zeros({1, k, c.input_dim});
  const auto out = net.forward(torch::zeros({1, k, s, s, 3}, torch::kUInt8),
                               torch::zeros({1, k, g, g}, torch::kInt8), torch::zeros({1, 2}),
                               inputs);
  if (out.dim() != 3 || out.size(1) != c.l || out.size(2) != 2) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  torch::set_num_threads(1);
  // fuzz/make_seeds.py's byte-level seed: a real checkpoint of SmallNet behind a 0 byte
  if (const char* seed = std::getenv("G2P_FUZZ_WRITE_SEED")) {
    const std::string tmp = fuzz::ScratchDir() + "/seed.pt";
    model::WriteRandomCheckpoint(tmp, SmallNet(false), 1);
    std::ifstream in(tmp, std::ios::binary);
    fuzz::WriteBytes(seed, std::string(1, '\0') + std::string(std::istreambuf_iterator<char>(in), {}));
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string path = fuzz::ScratchDir() + "/checkpoint.pt";
  // the byte-level mode fuzzes LibTorch 1.13's own container parsing, which trusts the pickled
  // sizes over the stored bytes (a tensor whose storage is smaller than it says: reading it
  // overruns, whoever reads it); it is off unless G2P_FUZZ_CHECKPOINT_BYTES=1
  static const bool bytes_mode = std::getenv("G2P_FUZZ_CHECKPOINT_BYTES") != nullptr;
  if (data[0] % 2 == 0 && bytes_mode) {
    fuzz::WriteBytes(path, std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  } else {
    FuzzedDataProvider in(data + 1, size - 1);
    fuzz::WriteBytes(path, StructuredCheckpoint(in));
  }
  fuzz::ExpectOnlyProjectErrors([&] {
    model::ReadCheckpointInfo(path);
    auto loaded = model::LoadCheckpoint(path);
    ForwardOnce(*loaded.net);
  });
  return 0;
}
