#include "g2p/model/net.h"

#include <ATen/Parallel.h>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <sstream>

#include "convert.h"
#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/gesture.h"

namespace g2p::model {

namespace {

constexpr const char* kFormat = "gesture2path-checkpoint-v1";

// spatial/temporal output size of a convolution along one axis
int ConvOut(int in, int kernel, int stride, int pad) {
  return (in + 2 * pad - kernel) / stride + 1;
}

torch::Tensor StringTensor(const std::string& s) {
  torch::Tensor t = torch::empty({int64_t(s.size())}, torch::kUInt8);
  if (!s.empty()) std::memcpy(t.data_ptr<uint8_t>(), s.data(), s.size());
  return t;
}

std::string FirstLine(const std::string& s) {
  const auto end = s.find('\n');
  return end == std::string::npos ? s : s.substr(0, end);
}

// LibTorch does not check a loaded tensor's sizes and strides against its storage: a corrupt
// file can describe more elements than it holds, and reading them would run past the buffer
void RequireStorageCovers(const torch::Tensor& t, const std::string& name, const std::string& path) {
  if (t.numel() == 0) return;
  int64_t last = t.storage_offset();
  for (int64_t d = 0; d < t.dim(); ++d) last += (t.size(d) - 1) * std::max<int64_t>(0, t.stride(d));
  const int64_t need = (last + 1) * int64_t(t.element_size());
  if (!t.has_storage() || int64_t(t.storage().nbytes()) < need)
    Fail("checkpoint '{}' is corrupt: tensor '{}' describes {} bytes but holds {}", path, name,
         need, t.has_storage() ? int64_t(t.storage().nbytes()) : 0);
}

std::string ReadString(torch::serialize::InputArchive& archive, const std::string& key,
                       const std::string& path) {
  torch::Tensor t;
  bool found = false;
  try {
    found = archive.try_read(key, t);
  } catch (const std::exception& e) {
    Fail("checkpoint '{}' is corrupt: cannot read '{}': {}", path, key, FirstLine(e.what()));
  }
  if (!found) Fail("checkpoint '{}' is not a gesture2path checkpoint: no '{}' entry", path, key);
  RequireStorageCovers(t, key, path);
  t = t.contiguous().to(torch::kUInt8);
  return std::string(reinterpret_cast<const char*>(t.data_ptr<uint8_t>()), size_t(t.numel()));
}

double ReadScalar(torch::serialize::InputArchive& archive, const std::string& key,
                  const std::string& path) {
  torch::Tensor t;
  if (!archive.try_read(key, t) || t.numel() != 1)
    Fail("checkpoint '{}' is corrupt: missing scalar '{}'", path, key);
  RequireStorageCovers(t, key, path);
  return t.to(torch::kDouble).item<double>();
}

torch::serialize::InputArchive OpenArchive(const std::string& path) {
  if (!std::filesystem::exists(path)) Fail("checkpoint '{}' does not exist", path);
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const std::exception& e) {
    Fail("checkpoint '{}' is truncated or corrupt (not a readable torch archive: {})", path,
         FirstLine(e.what()));
  }
  return archive;
}

// reads and checks the metadata; the archive stays open for the weights
CheckpointInfo ReadInfo(torch::serialize::InputArchive& archive, const std::string& path,
                        const NetConfig* expected, std::string* train_state) {
  const std::string format = ReadString(archive, "g2p_format", path);
  Require(format == kFormat, "checkpoint '{}' has format '{}', expected '{}'", path, format,
          kFormat);
  CheckpointInfo info;
  try {
    info.net = ParseConfigString<NetConfig>(ReadString(archive, "g2p_net_config", path),
                                            path + ": net_config");
    info.stats = ParseConfigString<NormStats>(ReadString(archive, "g2p_norm_stats", path),
                                              path + ": norm_stats");
  } catch (const Error& e) {
    Fail("checkpoint '{}' is corrupt: {}", path, e.what());
  }
  const double epoch = ReadScalar(archive, "g2p_epoch", path);
  if (!(epoch >= 0 && epoch <= 1e9 && epoch == std::floor(epoch)))
    Fail("checkpoint '{}' is corrupt: epoch {} is not a count of epochs", path, epoch);
  info.epoch = int(epoch);
  info.best_val_l2 = ReadScalar(archive, "g2p_best_val_l2", path);
  info.run_config_json = ReadString(archive, "g2p_run_config", path);
  if (train_state) *train_state = ReadString(archive, "g2p_train_state", path);
  if (expected && !(info.net == *expected)) {
    // name every key that differs
    const auto got = ToJson(info.net), want = ToJson(*expected);
    std::string diff;
    for (const auto& [key, value] : want.items()) {
      if (got.contains(key) && got[key] == value) continue;
      if (!diff.empty()) diff += ", ";
      diff += fmt::format("{} = {} (expected {})", key, got.contains(key) ? got[key].dump() : "?",
                          value.dump());
    }
    Fail("checkpoint '{}' was written for a different network: {}", path, diff);
  }
  return info;
}

}  // namespace

void NetConfig::Validate() const {
  Require(k >= 1 && l >= 1 && k <= 10000 && l <= 10000,
          "k and l must be in [1, 10000] (got k={}, l={})", k, l);
  Require(image_size >= 4 && image_size <= 4096 && image_size % 4 == 0,
          "image_size must be a multiple of 4 in [4, 4096], got {}", image_size);
  Require(grid_size >= 4 && grid_size <= 4096 && grid_size % 4 == 0,
          "grid_size must be a multiple of 4 in [4, 4096], got {}", grid_size);
  Require(!rgb_channels.empty() && !grid_channels.empty() && rgb_channels.size() <= 8 &&
              grid_channels.size() <= 8,
          "rgb_channels and grid_channels need 1 to 8 entries");
  for (int c : rgb_channels) Require(c >= 1 && c <= 4096, "rgb_channels entries must be in [1, 4096]");
  for (int c : grid_channels) Require(c >= 1 && c <= 4096, "grid_channels entries must be in [1, 4096]");
  Require(rgb_patch == 0 || (rgb_patch >= 4 && image_size % rgb_patch == 0),
          "rgb_patch must be 0 or >= 4 and divide image_size, got {}", rgb_patch);
  Require(grid_patch == 0 || (grid_patch >= 4 && grid_size % grid_patch == 0),
          "grid_patch must be 0 or >= 4 and divide grid_size, got {}", grid_patch);
  Require(pool_depth >= 1 && pool_size >= 1 && pool_depth <= 1024 && pool_size <= 256,
          "pool_depth and pool_size must be in [1, 1024] and [1, 256]");
  Require(embed_dim >= 1 && hidden >= 1 && embed_dim <= 65536 && hidden <= 65536,
          "embed_dim and hidden must be in [1, 65536]");
  Require(input_dim >= 0 && input_dim <= 65536 && (!inputs.empty() || input_dim == 0),
          "input_dim must be in [0, 65536], and 0 without inputs (got {} for {} inputs)", input_dim,
          inputs.size());
  Require(gesture_classes >= 0 && gesture_classes <= 64, "gesture_classes must be in [0, 64], got {}",
          gesture_classes);
  const int64_t params = ParameterEstimate();
  Require(params <= 2'000'000'000, "the network would have {} parameters ({:.1f} GB of weights); "
          "at most 2e9: reduce hidden, embed_dim, the channels or the pooling", params,
          double(params) * 4 / 1e9);
}

int64_t NetConfig::ParameterEstimate() const {
  // each branch: a 1xPxP stem, then 3x4x4 convolutions, then Linear(C * depth * size^2 -> embed)
  auto branch = [&](const std::vector<int>& channels, int in, int patch) {
    int64_t n = 0, c_in = in;
    for (size_t i = 0; i < channels.size(); ++i) {
      const int64_t kernel = i == 0 ? int64_t(patch) * patch : 48;
      n += c_in * channels[i] * kernel + channels[i];
      c_in = channels[i];
    }
    return n + c_in * int64_t(pool_depth) * pool_size * pool_size * embed_dim + embed_dim;
  };
  const int64_t e = embed_dim, h = hidden;
  return branch(rgb_channels, 3, ResolvedPatch(rgb_patch, image_size)) +
         branch(grid_channels, 1, ResolvedPatch(grid_patch, grid_size)) + 3 * e +
         int64_t(k) * input_dim * e + (input_dim > 0 ? e : 0) + e * h + h * h + h * 2 * l * Heads() + 3 * h +
         (h + 1) * gesture_classes;
}

void RequireFiniteTensor(const torch::Tensor& t, const std::string& name, const std::string& file,
                         const std::string& kind) {
  const int64_t bad = t.numel() - torch::isfinite(t).sum().item<int64_t>();
  if (bad > 0)
    Fail("{} '{}' is corrupt: tensor '{}' has {} non-finite values (of {})", kind, file, name, bad,
         t.numel());
}

ConvBranchImpl::ConvBranchImpl(int in_channels, const std::vector<int>& channels, int patch, int k,
                               int size, const NetConfig& config)
    : pool_depth(config.pool_depth), pool_size(config.pool_size) {
  namespace nn = torch::nn;
  // patch stem: non-overlapping PxP patches of every frame
  Require(size % patch == 0, "patch {} does not divide input size {}", patch, size);
  int side = size / patch;
  convs.push_back(register_module(
      "conv0", nn::Conv3d(nn::Conv3dOptions(in_channels, channels[0], {1, patch, patch})
                              .stride({1, patch, patch}))));
  // stride-2 blocks over time and space
  for (size_t i = 1; i < channels.size(); ++i) {
    Require(side >= 2, "input size {} is too small for {} conv layers (patch {})", size,
            channels.size(), patch);
    convs.push_back(
        register_module("conv" + std::to_string(i),
                        nn::Conv3d(nn::Conv3dOptions(channels[i - 1], channels[i], {3, 4, 4})
                                       .stride({2, 2, 2})
                                       .padding({1, 1, 1}))));
    side = ConvOut(side, 4, 2, 1);
  }
  proj = register_module(
      "proj", nn::Linear(channels.back() * pool_depth * pool_size * pool_size, config.embed_dim));
}

torch::Tensor ConvBranchImpl::forward(const torch::Tensor& input) {
  torch::Tensor x = input;
  for (auto& conv : convs) x = conv->forward(x).relu_();
  x = torch::adaptive_avg_pool3d(x, {pool_depth, pool_size, pool_size});
  return proj->forward(x.flatten(1));
}

Gesture2PathNetImpl::Gesture2PathNetImpl(const NetConfig& config) : config_(config) {
  namespace nn = torch::nn;
  config.Validate();
  // (a config names answer_heads before training sets gesture_classes: checked here, not there)
  Require(!config.answer_heads || config.gesture_classes >= 2,
          "answer_heads needs a gesture head of >= 2 classes to choose between them (gesture_classes "
          "{})", config.gesture_classes);
  const int k = config.k;
  rgb_branch =
      register_module("rgb_branch", ConvBranch(3, config.rgb_channels,
                                               ResolvedPatch(config.rgb_patch, config.image_size),
                                               k, config.image_size, config));
  grid_branch =
      register_module("grid_branch", ConvBranch(1, config.grid_channels,
                                                ResolvedPatch(config.grid_patch, config.grid_size),
                                                k, config.grid_size, config));
  tau_proj = register_module("tau_proj", nn::Linear(2, config.embed_dim));
  fc1 = register_module("fc1", nn::Linear(config.embed_dim, config.hidden));
  fc2 = register_module("fc2", nn::Linear(config.hidden, config.hidden));
  fc3 = register_module("fc3", nn::Linear(config.hidden, config.l * 2 * config.Heads()));
  rgb_scale = register_buffer("rgb_scale", torch::full({1, 3, 1, 1, 1}, 1.f / 255.f));
  rgb_offset = register_buffer("rgb_offset", torch::zeros({1, 3, 1, 1, 1}));
  grid_mean = register_buffer("grid_mean", torch::zeros({1}));
  grid_std = register_buffer("grid_std", torch::ones({1}));
  tau_mean = register_buffer("tau_mean", torch::zeros({1, 2}));
  tau_std = register_buffer("tau_std", torch::ones({1, 2}));
  delta_mean = register_buffer("delta_mean", torch::zeros({1, config.l * 2}));
  delta_std = register_buffer("delta_std", torch::ones({1, config.l * 2}));
  // registered last, so a net without inputs is initialised exactly as before they existed
  Require(config.inputs.empty() || config.input_dim > 0,
          "the network reads inputs [{}] but input_dim is 0 (training sets it from the data)",
          fmt::join(config.inputs, ", "));
  if (config.input_dim > 0) {
    input_proj = register_module("input_proj", nn::Linear(k * config.input_dim, config.embed_dim));
    input_mean = register_buffer("input_mean", torch::zeros({1, 1, config.input_dim}));
    input_std = register_buffer("input_std", torch::ones({1, 1, config.input_dim}));
  }
  // likewise: a net without the auxiliary head is initialised exactly as before it existed
  if (config.gesture_classes > 0)
    gesture_head = register_module("gesture_head", nn::Linear(config.hidden, config.gesture_classes));
}

torch::Tensor Gesture2PathNetImpl::EmbedInputs(const torch::Tensor& inputs) {
  const auto& c = config_;
  Require(inputs.defined() && inputs.dim() == 3 && inputs.size(1) == c.k &&
              inputs.size(2) == c.input_dim,
          "inputs must be float (B, {}, {}): the channels [{}]", c.k, c.input_dim,
          fmt::join(c.inputs, ", "));
  return input_proj->forward(((inputs.to(torch::kFloat) - input_mean) / input_std).flatten(1));
}

void Gesture2PathNetImpl::CheckRgb(const torch::Tensor& rgb) const {
  const auto& c = config_;
  Require(rgb.dim() == 5 && rgb.size(1) == c.k && rgb.size(2) == c.image_size &&
              rgb.size(3) == c.image_size && rgb.size(4) == 3 && rgb.scalar_type() == torch::kUInt8,
          "rgb must be uint8 (B, {}, {}, {}, 3)", c.k, c.image_size, c.image_size);
}

void Gesture2PathNetImpl::CheckGrid(const torch::Tensor& grid) const {
  const auto& c = config_;
  Require(grid.dim() == 4 && grid.size(1) == c.k && grid.size(2) == c.grid_size &&
              grid.size(3) == c.grid_size && grid.scalar_type() == torch::kInt8,
          "grid must be int8 (B, {}, {}, {})", c.k, c.grid_size, c.grid_size);
}

torch::Tensor Gesture2PathNetImpl::NormalizeRgb(const torch::Tensor& rgb_in) const {
  CheckRgb(rgb_in);
  if (reference_normalization_) return NormalizeRgbReference(rgb_in);
  // one pass per frame from HWC bytes to the three planes of (B, 3, k, H, W)
  const torch::Tensor rgb = rgb_in.contiguous();
  const int64_t b = rgb.size(0), k = config_.k,
                hw = int64_t(config_.image_size) * config_.image_size;
  torch::Tensor out = torch::empty({b, 3, k, config_.image_size, config_.image_size});
  const InputMaps maps = Maps();
  const uint8_t* src = rgb.data_ptr<uint8_t>();
  float* dst = out.data_ptr<float>();
  at::parallel_for(0, b * k, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t f = lo; f < hi; ++f) {
      float* plane = dst + ((f / k) * 3 * k + f % k) * hw;  // channel 0 of frame f % k
      internal::ConvertFrame(src + f * hw * 3, size_t(hw), maps.rgb_scale, maps.rgb_offset, plane,
                             plane + k * hw, plane + 2 * k * hw);
    }
  });
  return out;
}

torch::Tensor Gesture2PathNetImpl::NormalizeRgbReference(const torch::Tensor& rgb) const {
  // per-channel affine map in HWC layout, then to (B, 3, k, H, W)
  const auto scale = rgb_scale.view({1, 1, 1, 1, 3}), offset = rgb_offset.view({1, 1, 1, 1, 3});
  torch::Tensor x = rgb.to(torch::kFloat);
  x.mul_(scale).add_(offset);
  return x.permute({0, 4, 1, 2, 3}).contiguous();
}

torch::Tensor Gesture2PathNetImpl::NormalizeGrid(const torch::Tensor& grid_in) const {
  CheckGrid(grid_in);
  if (reference_normalization_) return NormalizeGridReference(grid_in);
  const torch::Tensor grid = grid_in.contiguous();
  const int64_t b = grid.size(0), gg = int64_t(config_.grid_size) * config_.grid_size;
  torch::Tensor out = torch::empty({b, 1, config_.k, config_.grid_size, config_.grid_size});
  const InputMaps maps = Maps();
  const int8_t* src = grid.data_ptr<int8_t>();
  float* dst = out.data_ptr<float>();
  at::parallel_for(0, b * config_.k, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t f = lo; f < hi; ++f)
      internal::ConvertGrid(src + f * gg, size_t(gg), maps.grid_free, maps.grid_occupied,
                            maps.grid_unknown, dst + f * gg);
  });
  return out;
}

torch::Tensor Gesture2PathNetImpl::NormalizeGridReference(const torch::Tensor& grid) const {
  // free 0, occupied 1, unknown 0.5 (GridValue), then standardize
  const auto v = (grid >= 50).to(torch::kFloat) + (grid < 0).to(torch::kFloat) * 0.5f;
  return ((v - grid_mean) / grid_std).unsqueeze(1);
}

torch::Tensor Gesture2PathNetImpl::Features(const torch::Tensor& rgb_n,
                                            const torch::Tensor& grid_n,
                                            const torch::Tensor& tau,
                                            const torch::Tensor& inputs) {
  // the ablation sees blank images and grids
  const auto rgb_in = config_.blind ? torch::zeros_like(rgb_n) : rgb_n;
  const auto grid_in = config_.blind ? torch::zeros_like(grid_n) : grid_n;
  // three 64-d embeddings, summed
  auto z = rgb_branch->forward(rgb_in) + grid_branch->forward(grid_in) +
           tau_proj->forward((tau - tau_mean) / tau_std);
  if (config_.input_dim > 0) z = z + EmbedInputs(inputs);
  // the first two dense layers (ReLU); the deltas and the gesture head read their output
  z = fc1->forward(z).relu_();
  return fc2->forward(z).relu_();
}

torch::Tensor Gesture2PathNetImpl::Deltas(const torch::Tensor& features) {
  const torch::Tensor sets = AnswerDeltas(features);
  // the answer heads: the set the gesture head names; else the one set
  if (config_.answer_heads) return PickHead(sets, gesture_head->forward(features).argmax(1));
  return sets.select(1, 0);
}

torch::Tensor Gesture2PathNetImpl::AnswerDeltas(const torch::Tensor& features) {
  // the last dense layer (linear): one l x 2 set per head (one without answer heads), each back
  // to metres with the same statistics
  const int64_t heads = config_.Heads();
  return (fc3->forward(features).view({-1, heads, config_.l * 2}) * delta_std.unsqueeze(1) +
          delta_mean.unsqueeze(1))
      .view({-1, heads, config_.l, 2});
}

torch::Tensor Gesture2PathNetImpl::PickHead(const torch::Tensor& answers,
                                            const torch::Tensor& classes) {
  // answers (B, C, l, 2), classes int64 (B) -> (B, l, 2); a class of -1 reads none's set
  static_assert(int(Gesture::kNone) == 0);
  const auto index = classes.clamp_min(0).view({-1, 1, 1, 1}).expand(
      {answers.size(0), 1, answers.size(2), answers.size(3)});
  return answers.gather(1, index).squeeze(1);
}

torch::Tensor Gesture2PathNetImpl::ForwardAnswers(const torch::Tensor& rgb_n,
                                                  const torch::Tensor& grid_n,
                                                  const torch::Tensor& tau,
                                                  const torch::Tensor& inputs,
                                                  torch::Tensor* logits) {
  Require(config_.answer_heads, "the network has no answer heads (net.answer_heads false)");
  const torch::Tensor h = Features(rgb_n, grid_n, tau, inputs);
  *logits = gesture_head->forward(h);
  return AnswerDeltas(h);
}

torch::Tensor Gesture2PathNetImpl::ForwardNormalized(const torch::Tensor& rgb_n,
                                                     const torch::Tensor& grid_n,
                                                     const torch::Tensor& tau,
                                                     const torch::Tensor& inputs) {
  return Deltas(Features(rgb_n, grid_n, tau, inputs));
}

torch::Tensor Gesture2PathNetImpl::ForwardWithGesture(const Batch& batch, torch::Tensor* logits,
                                                      bool head_data_trains_trunk) {
  Require(config_.gesture_classes > 0, "the network has no gesture head (gesture_classes 0)");
  const torch::Tensor h = RawFeatures(batch.rgb, batch.grid, batch.tau, batch.inputs);
  if (head_data_trains_trunk || !batch.delta_weight.defined()) {
    *logits = gesture_head->forward(h);
  } else {
    const torch::Tensor shared = (batch.delta_weight > 0).unsqueeze(1);  // (B, 1)
    *logits = gesture_head->forward(torch::where(shared, h, h.detach()));
  }
  // answer heads: each window's own gesture's set (-1, an unknown gesture, reads none's)
  if (config_.answer_heads) return PickHead(AnswerDeltas(h), batch.gesture);
  return Deltas(h);
}

torch::Tensor Gesture2PathNetImpl::RawFeatures(const torch::Tensor& rgb, const torch::Tensor& grid,
                                               const torch::Tensor& tau,
                                               const torch::Tensor& inputs) {
  Require(tau.dim() == 2 && tau.size(1) == 2 && tau.size(0) == rgb.size(0) &&
              tau.size(0) == grid.size(0),
          "tau must be float (B, 2) with the batch size of rgb and grid");
  return Features(NormalizeRgb(rgb), NormalizeGrid(grid), tau.to(torch::kFloat), inputs);
}

torch::Tensor Gesture2PathNetImpl::forward(const torch::Tensor& rgb, const torch::Tensor& grid,
                                           const torch::Tensor& tau, const torch::Tensor& inputs) {
  return Deltas(RawFeatures(rgb, grid, tau, inputs));
}

void Gesture2PathNetImpl::SetStats(const NormStats& s) {
  torch::NoGradGuard no_grad;
  const int n = config_.l * 2;
  Require(s.rgb_mean.size() == 3 && s.rgb_std.size() == 3, "rgb stats need 3 channels");
  Require(s.tau_mean.size() == 2 && s.tau_std.size() == 2, "tau stats need 2 values");
  Require(s.delta_mean.empty() || int(s.delta_mean.size()) == n,
          "delta_mean needs l*2 = {} values, got {}", n, s.delta_mean.size());
  Require(s.delta_std.empty() || int(s.delta_std.size()) == n,
          "delta_std needs l*2 = {} values, got {}", n, s.delta_std.size());
  for (int c = 0; c < 3; ++c) {
    rgb_scale.view(-1)[c] = 1.f / (255.f * s.rgb_std[c]);
    rgb_offset.view(-1)[c] = -s.rgb_mean[c] / s.rgb_std[c];
  }
  grid_mean.fill_(s.grid_mean);
  grid_std.fill_(s.grid_std);
  for (int i = 0; i < 2; ++i) {
    tau_mean.view(-1)[i] = s.tau_mean[i];
    tau_std.view(-1)[i] = s.tau_std[i];
  }
  for (int i = 0; i < n; ++i) {
    delta_mean.view(-1)[i] = s.delta_mean.empty() ? 0.f : s.delta_mean[i];
    delta_std.view(-1)[i] = s.delta_std.empty() ? 1.f : s.delta_std[i];
  }
  const int d = config_.input_dim;
  Require((s.input_mean.empty() || int(s.input_mean.size()) == d) &&
              (s.input_std.empty() || int(s.input_std.size()) == d),
          "input stats need input_dim = {} values, got {} and {}", d, s.input_mean.size(),
          s.input_std.size());
  for (int i = 0; i < d; ++i) {
    input_mean.view(-1)[i] = s.input_mean.empty() ? 0.f : s.input_mean[i];
    input_std.view(-1)[i] = s.input_std.empty() ? 1.f : s.input_std[i];
  }
}

NormStats Gesture2PathNetImpl::GetStats() const {
  NormStats s;
  const auto scale = rgb_scale.view(-1), offset = rgb_offset.view(-1);
  for (int c = 0; c < 3; ++c) {
    s.rgb_std[c] = 1.f / (255.f * scale[c].item<float>());
    s.rgb_mean[c] = -offset[c].item<float>() * s.rgb_std[c];
  }
  s.grid_mean = grid_mean.item<float>();
  s.grid_std = grid_std.item<float>();
  for (int i = 0; i < 2; ++i) {
    s.tau_mean[i] = tau_mean.view(-1)[i].item<float>();
    s.tau_std[i] = tau_std.view(-1)[i].item<float>();
  }
  const auto dm = delta_mean.view(-1).contiguous(), ds = delta_std.view(-1).contiguous();
  s.delta_mean.assign(dm.data_ptr<float>(), dm.data_ptr<float>() + dm.numel());
  s.delta_std.assign(ds.data_ptr<float>(), ds.data_ptr<float>() + ds.numel());
  if (config_.input_dim > 0) {
    const auto im = input_mean.view(-1).contiguous(), is = input_std.view(-1).contiguous();
    s.input_mean.assign(im.data_ptr<float>(), im.data_ptr<float>() + im.numel());
    s.input_std.assign(is.data_ptr<float>(), is.data_ptr<float>() + is.numel());
  }
  return s;
}

InputMaps Gesture2PathNetImpl::Maps() const {
  InputMaps m;
  const auto scale = rgb_scale.view(-1), offset = rgb_offset.view(-1);
  for (int c = 0; c < 3; ++c) {
    m.rgb_scale[c] = scale[c].item<float>();
    m.rgb_offset[c] = offset[c].item<float>();
  }
  // (value - mean) / std in float, as the reference ops compute it
  const float gm = grid_mean.item<float>(), gs = grid_std.item<float>();
  m.grid_free = (GridValue(0) - gm) / gs;
  m.grid_occupied = (GridValue(100) - gm) / gs;
  m.grid_unknown = (GridValue(-1) - gm) / gs;
  return m;
}

int64_t Gesture2PathNetImpl::ParameterCount() const {
  int64_t n = 0;
  for (const auto& p : parameters()) n += p.numel();
  return n;
}

namespace {

// the standard deviation of `count` values from their sum and sum of squares, at least `floor`
// (so constant inputs do not blow up)
float StdWithFloor(double sum, double sq, double count, double floor) {
  const double mean = sum / count;
  return float(std::max(floor, std::sqrt(std::max(0.0, sq / count - mean * mean))));
}

// per-value sums of the input channels over windows, for their normalization statistics
struct InputMoments {
  std::vector<double> sum, sq;
  int64_t steps = 0;
  explicit InputMoments(int dim) : sum(size_t(dim), 0.0), sq(size_t(dim), 0.0) {}
  void Add(const std::vector<float>& inputs) {
    const size_t d = sum.size();
    if (d == 0) return;
    for (size_t j = 0; j < inputs.size(); ++j) {
      sum[j % d] += inputs[j];
      sq[j % d] += double(inputs[j]) * inputs[j];
    }
    steps += int64_t(inputs.size() / d);
  }
  // mean and std (with a floor, so a constant channel does not blow up) of every value
  void Finish(NormStats* s) const {
    const double n = double(std::max<int64_t>(1, steps));
    for (size_t j = 0; j < sum.size(); ++j) {
      s->input_mean.push_back(float(sum[j] / n));
      s->input_std.push_back(StdWithFloor(sum[j], sq[j], n, 1e-2));
    }
  }
};

}  // namespace

NormStats ComputeNormStats(const data::WindowSource& source, int max_windows) {
  const int64_t n = source.size();
  Require(n > 0, "cannot compute normalization statistics on an empty window source");
  const auto shape = source.shape();
  const int64_t m = std::min<int64_t>(n, std::max(1, max_windows));
  double rgb_sum[3] = {0, 0, 0}, rgb_sq[3] = {0, 0, 0}, grid_sum = 0, grid_sq = 0;
  double tau_sum[2] = {0, 0}, tau_sq[2] = {0, 0};
  std::vector<double> d_sum(size_t(shape.l) * 2, 0.0), d_sq(size_t(shape.l) * 2, 0.0);
  int64_t pixels = 0, cells = 0;
  InputMoments inputs(shape.input_dim());
  data::Window w;
  for (int64_t i = 0; i < m; ++i) {
    // evenly spaced windows over the whole source
    source.Get(i * n / m, &w);
    Require(w.deltas.size() == d_sum.size(), "window {} has {} delta values, expected {}",
            i * n / m, w.deltas.size(), d_sum.size());
    for (size_t p = 0; p < w.rgb.size(); p += 3)
      for (int c = 0; c < 3; ++c) {
        const double v = w.rgb[p + c] / 255.0;
        rgb_sum[c] += v;
        rgb_sq[c] += v * v;
      }
    pixels += int64_t(w.rgb.size() / 3);
    for (int8_t g : w.occupancy) {
      const double v = GridValue(g);
      grid_sum += v;
      grid_sq += v * v;
    }
    cells += int64_t(w.occupancy.size());
    inputs.Add(w.inputs);
    for (int j = 0; j < 2; ++j) {
      tau_sum[j] += w.tau[j];
      tau_sq[j] += double(w.tau[j]) * w.tau[j];
    }
    for (size_t j = 0; j < d_sum.size(); ++j) {
      d_sum[j] += w.deltas[j];
      d_sq[j] += double(w.deltas[j]) * w.deltas[j];
    }
  }
  NormStats s;
  for (int c = 0; c < 3; ++c) {
    s.rgb_mean[c] = float(rgb_sum[c] / std::max<int64_t>(1, pixels));
    s.rgb_std[c] = StdWithFloor(rgb_sum[c], rgb_sq[c], double(std::max<int64_t>(1, pixels)), 1e-2);
  }
  s.grid_mean = float(grid_sum / std::max<int64_t>(1, cells));
  s.grid_std = StdWithFloor(grid_sum, grid_sq, double(std::max<int64_t>(1, cells)), 1e-2);
  for (int j = 0; j < 2; ++j) {
    s.tau_mean[j] = float(tau_sum[j] / m);
    s.tau_std[j] = StdWithFloor(tau_sum[j], tau_sq[j], double(m), 1e-2);
  }
  s.delta_mean.resize(d_sum.size());
  s.delta_std.resize(d_sum.size());
  for (size_t j = 0; j < d_sum.size(); ++j) {
    s.delta_mean[j] = float(d_sum[j] / m);
    s.delta_std[j] = StdWithFloor(d_sum[j], d_sq[j], double(m), 1e-3);
  }
  inputs.Finish(&s);
  return s;
}

void SaveCheckpoint(const std::string& path, Gesture2PathNetImpl& net, const CheckpointMeta& meta,
                    torch::optim::Optimizer* optimizer) {
  torch::serialize::OutputArchive archive;
  archive.write("g2p_format", StringTensor(kFormat));
  archive.write("g2p_net_config", StringTensor(ToJson(net.config()).dump()));
  archive.write("g2p_norm_stats", StringTensor(ToJson(net.GetStats()).dump()));
  archive.write("g2p_epoch", torch::tensor(int64_t(meta.epoch)));
  archive.write("g2p_best_val_l2", torch::tensor(meta.best_val_l2, torch::kDouble));
  archive.write("g2p_run_config", StringTensor(meta.run_config_json));
  archive.write("g2p_train_state", StringTensor(meta.train_state_json));
  torch::serialize::OutputArchive weights;
  net.save(weights);
  archive.write("net", weights);
  if (optimizer) {
    torch::serialize::OutputArchive optim;
    optimizer->save(optim);
    archive.write("optimizer", optim);
  }
  // serialized in memory, then written by WriteFileAtomic: torch's file writer aborts the process
  // (an exception from a destructor) when the disk fills up, and its errors do not name the cause
  std::ostringstream bytes;
  try {
    archive.save_to(bytes);
  } catch (const std::exception& e) {
    Fail("cannot write checkpoint '{}': {}", path, FirstLine(e.what()));
  }
  WriteFileAtomic(path, bytes.str());
}

CheckpointInfo ReadCheckpointInfo(const std::string& path, const NetConfig* expected) {
  auto archive = OpenArchive(path);
  return ReadInfo(archive, path, expected, nullptr);
}

LoadedCheckpoint LoadCheckpoint(const std::string& path, const NetConfig* expected) {
  auto archive = OpenArchive(path);
  LoadedCheckpoint out;
  out.info = ReadInfo(archive, path, expected, &out.train_state_json);
  out.net = Gesture2PathNet(out.info.net);
  // LibTorch's load takes a stored tensor of any shape in place of a weight: the shapes the
  // network was built with are checked after it (a wrong one would only fail in forward())
  std::vector<std::pair<std::string, std::vector<int64_t>>> shapes;
  for (const auto& item : out.net->named_parameters())
    shapes.emplace_back(item.key(), item.value().sizes().vec());
  for (const auto& item : out.net->named_buffers())
    shapes.emplace_back(item.key(), item.value().sizes().vec());
  try {
    torch::serialize::InputArchive weights;
    Require(archive.try_read("net", weights), "no 'net' entry");
    out.net->load(weights);
  } catch (const std::exception& e) {
    Fail("checkpoint '{}' is corrupt: cannot load the weights: {}", path, FirstLine(e.what()));
  }
  auto loaded = out.net->named_parameters();
  for (const auto& item : out.net->named_buffers()) loaded.insert(item.key(), item.value());
  for (const auto& [name, want] : shapes) {
    const auto* t = loaded.find(name);
    if (t) RequireStorageCovers(*t, name, path);
    Require(t && t->sizes().vec() == want && t->scalar_type() == torch::kFloat,
            "checkpoint '{}' is corrupt: tensor '{}' has shape [{}] ({}), the network needs "
            "[{}] (float)", path, name, t ? fmt::format("{}", fmt::join(t->sizes(), ", ")) : "",
            t ? std::string(c10::toString(t->scalar_type())) : "missing",
            fmt::format("{}", fmt::join(want, ", ")));
  }
  // NaN or inf weights would only show as a policy that always falls back to the MPC
  for (const auto& item : out.net->named_parameters())
    RequireFiniteTensor(item.value(), item.key(), path);
  for (const auto& item : out.net->named_buffers())
    RequireFiniteTensor(item.value(), item.key(), path);
  out.net->eval();
  return out;
}

bool LoadOptimizerState(const std::string& path, torch::optim::Optimizer* optimizer) {
  auto archive = OpenArchive(path);
  torch::serialize::InputArchive optim;
  if (!archive.try_read("optimizer", optim)) return false;
  try {
    optimizer->load(optim);
  } catch (const std::exception& e) {
    Fail("checkpoint '{}': cannot load the optimizer state: {}", path, FirstLine(e.what()));
  }
  return true;
}

void TuneMalloc(MallocMode mode) {
  // keep freed blocks in the heap and never trim it below 512 MB; with kHeapOnly no block is
  // mmapped, so the 100+ MB input tensors of a 256x256 batch reuse pages that are already mapped
  // instead of faulting in fresh ones (which cost more than the step's kernels: BENCHMARKS.md)
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_MMAP_MAX, mode == MallocMode::kHeapOnly ? 0 : 65536);
}

int64_t GestureLabel(const data::Window& w) {
  const GestureInfo* info = FindGesture(w.gesture);
  if (!info) return -1;
  // before the onset nothing is shown yet: the window's answer is still the plain crossing's
  if (w.since_onset_s == data::kNoOnset || w.since_onset_s < 0) return int64_t(Gesture::kNone);
  return int64_t(info->gesture);
}

torch::Tensor ShownLabels(const Batch& batch, double shown_s, double follow_shown_s,
                          bool ignore_after) {
  if (shown_s <= 0) return batch.gesture;
  static_assert(int(Gesture::kNone) == 0);
  torch::Tensor limit = torch::full_like(batch.since_onset, float(shown_s));
  if (follow_shown_s > 0)
    limit = torch::where(batch.gesture == int64_t(Gesture::kFollow),
                         torch::full_like(limit, float(follow_shown_s)), limit);
  // after the end: none, or with ignore_after no target, except in none demos (a motion that is
  // not a gesture stays none to the end)
  const torch::Tensor after = ignore_after ? torch::where(batch.gesture == 0, batch.gesture,
                                                          torch::full_like(batch.gesture, -1))
                                           : torch::zeros_like(batch.gesture);
  return torch::where(batch.since_onset > limit, after, batch.gesture);
}

Batch AssembleBatch(const data::WindowSource& source, const std::vector<int64_t>& indices) {
  const auto s = source.shape();
  const int64_t b = int64_t(indices.size());
  Batch batch;
  batch.rgb = torch::empty({b, s.k, s.image_size, s.image_size, 3}, torch::kUInt8);
  batch.grid = torch::empty({b, s.k, s.grid_size, s.grid_size}, torch::kInt8);
  batch.tau = torch::empty({b, 2}, torch::kFloat);
  batch.deltas = torch::empty({b, s.l, 2}, torch::kFloat);
  batch.gesture = torch::empty({b}, torch::kInt64);
  batch.since_onset = torch::empty({b}, torch::kFloat);
  const size_t input_n = size_t(s.k) * size_t(s.input_dim());
  if (input_n > 0) batch.inputs = torch::empty({b, s.k, s.input_dim()}, torch::kFloat);
  const size_t rgb_n = size_t(s.k) * s.image_size * s.image_size * 3;
  const size_t grid_n = size_t(s.k) * s.grid_size * s.grid_size;
  const size_t delta_n = size_t(s.l) * 2;
  data::Window w;
  std::vector<float> delta_weight(size_t(b), 1.0f);
  for (int64_t i = 0; i < b; ++i) {
    source.Get(indices[size_t(i)], &w);
    if (w.head_only) delta_weight[size_t(i)] = 0.0f;
    Require(w.rgb.size() == rgb_n && w.occupancy.size() == grid_n && w.deltas.size() == delta_n,
            "window {} has sizes rgb {}, occupancy {}, deltas {}; the source's shape needs {}, {}, "
            "{}",
            indices[size_t(i)], w.rgb.size(), w.occupancy.size(), w.deltas.size(), rgb_n, grid_n,
            delta_n);
    std::memcpy(batch.rgb.data_ptr<uint8_t>() + size_t(i) * rgb_n, w.rgb.data(), rgb_n);
    std::memcpy(batch.grid.data_ptr<int8_t>() + size_t(i) * grid_n, w.occupancy.data(), grid_n);
    std::memcpy(batch.tau.data_ptr<float>() + size_t(i) * 2, w.tau.data(), 2 * sizeof(float));
    std::memcpy(batch.deltas.data_ptr<float>() + size_t(i) * delta_n, w.deltas.data(),
                delta_n * sizeof(float));
    batch.gesture.data_ptr<int64_t>()[i] = GestureLabel(w);
    batch.since_onset.data_ptr<float>()[i] = float(w.since_onset_s);
    if (input_n == 0) continue;
    Require(w.inputs.size() == input_n, "window {} has {} input values; the source's shape needs {}",
            indices[size_t(i)], w.inputs.size(), input_n);
    std::memcpy(batch.inputs.data_ptr<float>() + size_t(i) * input_n, w.inputs.data(),
                input_n * sizeof(float));
  }
  if (std::find(delta_weight.begin(), delta_weight.end(), 0.0f) != delta_weight.end())
    batch.delta_weight = torch::tensor(delta_weight);
  return batch;
}

torch::Tensor DeltaL2(const torch::Tensor& predicted, const torch::Tensor& target,
                      const torch::Tensor& weight) {
  const torch::Tensor per_window = (predicted - target).pow(2).sum({1, 2});
  if (!weight.defined()) return per_window.mean();
  return (per_window * weight).sum() / weight.sum().clamp_min(1.0);
}

std::vector<std::array<double, 2>> WindowL2(Gesture2PathNetImpl& net,
                                            const data::WindowSource& source,
                                            const std::vector<int64_t>& indices, int batch_size) {
  Require(batch_size > 0, "WindowL2: batch size must be positive, got {}", batch_size);
  c10::InferenceMode guard;
  const bool was_training = net.is_training();
  net.eval();
  std::vector<std::array<double, 2>> out;
  out.reserve(indices.size());
  for (size_t start = 0; start < indices.size(); start += size_t(batch_size)) {
    const size_t end = std::min(indices.size(), start + size_t(batch_size));
    const std::vector<int64_t> chunk(indices.begin() + long(start), indices.begin() + long(end));
    const Batch batch = AssembleBatch(source, chunk);
    // answer heads: each window's own answer (what drives once the policy has latched it)
    torch::Tensor logits;
    const auto pred = net.config().answer_heads
                          ? net.ForwardWithGesture(batch, &logits)
                          : net.forward(batch.rgb, batch.grid, batch.tau, batch.inputs);
    const auto per_axis = (pred - batch.deltas).pow(2).sum(1).contiguous();  // (B, 2)
    const float* l2 = per_axis.data_ptr<float>();
    for (size_t j = 0; j < chunk.size(); ++j) out.push_back({l2[2 * j], l2[2 * j + 1]});
  }
  net.train(was_training);
  return out;
}

}  // namespace g2p::model
