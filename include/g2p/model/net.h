#pragma once
/// The Gesture2Path network and its checkpoint files (LibTorch).
///
/// This header includes torch: only src/model and tests/model include it. Other modules use
/// g2p/model/predictor.h and g2p/model/train.h, which are plain C++.

#include <torch/torch.h>

#include <array>
#include <string>
#include <vector>

#include "g2p/model/config.h"
#include "g2p/model/predictor.h"

namespace g2p::model {

/// One 3D-conv branch: a 1xPxP stride-P patch stem, then 3x4x4 stride-2 convolutions (ReLU after
/// each), adaptive average pooling to pool_depth x pool_size x pool_size, flatten, Linear to
/// embed_dim (no activation).
struct ConvBranchImpl : torch::nn::Module {
  ConvBranchImpl(int in_channels, const std::vector<int>& channels, int patch, int k, int size,
                 const NetConfig& config);
  /// x: (B, in_channels, k, size, size) normalized float -> (B, embed_dim).
  torch::Tensor forward(const torch::Tensor& x);

  std::vector<torch::nn::Conv3d> convs;
  torch::nn::Linear proj{nullptr};
  int pool_depth = 2, pool_size = 4;
};
TORCH_MODULE(ConvBranch);

/// The scalar maps from raw sensor bytes to the network's normalized inputs (from its buffers):
/// pixel * rgb_scale[c] + rgb_offset[c]; the normalized value of a free, occupied, unknown cell.
struct InputMaps {
  float rgb_scale[3], rgb_offset[3];
  float grid_free, grid_occupied, grid_unknown;
};

struct Batch;

/// The network of paper Fig. 3: RGB branch + occupancy branch + Linear(tau), summed, then three
/// dense layers (ReLU, ReLU, linear) to l*2 outputs. The normalization statistics are buffers
/// (saved with the weights) and are applied inside forward().
struct Gesture2PathNetImpl : torch::nn::Module {
  explicit Gesture2PathNetImpl(const NetConfig& config);

  /// rgb: uint8 (B, k, image_size, image_size, 3), oldest frame first, raw pixels.
  /// grid: int8 (B, k, grid_size, grid_size), 0 free / 100 occupied / -1 unknown.
  /// tau: float (B, 2), metres. inputs: float (B, k, input_dim) raw channel values, oldest
  /// first (undefined when the net has no inputs). Returns float (B, l, 2) deltas in metres.
  torch::Tensor forward(const torch::Tensor& rgb, const torch::Tensor& grid,
                        const torch::Tensor& tau, const torch::Tensor& inputs = {});

  /// rgb uint8 (B, k, H, W, 3) -> normalized float (B, 3, k, H, W), contiguous: one parallel
  /// pass per frame.
  torch::Tensor NormalizeRgb(const torch::Tensor& rgb) const;
  /// grid int8 (B, k, G, G) -> normalized float (B, 1, k, G, G): free 0, occupied 1, unknown 0.5,
  /// then (x - grid_mean) / grid_std.
  torch::Tensor NormalizeGrid(const torch::Tensor& grid) const;
  /// The same maps as a chain of torch ops (the project's path before `bench train`'s work; bit
  /// for bit the same values, 2-5x slower). `bench train` measures its baseline with them.
  torch::Tensor NormalizeRgbReference(const torch::Tensor& rgb) const;
  torch::Tensor NormalizeGridReference(const torch::Tensor& grid) const;
  /// forward() normalizes with the reference ops (for the baseline of `bench train`).
  void UseReferenceNormalization(bool on) { reference_normalization_ = on; }
  /// The part after normalization: rgb_n (B, 3, k, H, W) and grid_n (B, 1, k, G, G) normalized
  /// float, tau float (B, 2) raw metres, inputs as in forward() -> (B, l, 2) metres. Blind nets
  /// ignore rgb_n and grid_n.
  torch::Tensor ForwardNormalized(const torch::Tensor& rgb_n, const torch::Tensor& grid_n,
                                  const torch::Tensor& tau, const torch::Tensor& inputs = {});

  /// forward() of a batch that also returns the auxiliary gesture head's logits (B, classes) in
  /// *logits (train.gesture_head_weight). Throws when the net has no head. With answer heads the
  /// deltas are those of each window's own gesture (batch.gesture; none where it is -1): the
  /// training loss fits each head on its gesture's windows only. head_data_trains_trunk false: the
  /// gesture head reads the head-only windows' features detached (batch.delta_weight 0), so
  /// they train its own layer and not the shared ones (train.head_data_trains_trunk).
  torch::Tensor ForwardWithGesture(const Batch& batch, torch::Tensor* logits,
                                   bool head_data_trains_trunk = true);
  /// Answer heads (NetConfig::answer_heads): every head's deltas (B, classes, l, 2) metres and
  /// the gesture head's logits (B, classes) in *logits, from normalized inputs as
  /// ForwardNormalized. Throws when the net has no answer heads.
  torch::Tensor ForwardAnswers(const torch::Tensor& rgb_n, const torch::Tensor& grid_n,
                               const torch::Tensor& tau, const torch::Tensor& inputs,
                               torch::Tensor* logits);
  void SetStats(const NormStats& stats);
  NormStats GetStats() const;
  /// The normalization as scalars (what NormalizeRgb / NormalizeGrid and Predictor apply).
  InputMaps Maps() const;
  const NetConfig& config() const { return config_; }
  int64_t ParameterCount() const;

  NetConfig config_;
  ConvBranch rgb_branch{nullptr}, grid_branch{nullptr};
  torch::nn::Linear tau_proj{nullptr}, fc1{nullptr}, fc2{nullptr}, fc3{nullptr};
  torch::nn::Linear input_proj{nullptr};  // only with inputs: Linear(k * input_dim -> embed_dim)
  torch::nn::Linear gesture_head{nullptr};  // only with gesture_classes: Linear(hidden -> classes)
  // normalization buffers
  torch::Tensor rgb_scale, rgb_offset;  // (1, 3, 1, 1, 1): x_norm = pixel * scale + offset
  torch::Tensor grid_mean, grid_std;    // (1)
  torch::Tensor tau_mean, tau_std;      // (1, 2)
  torch::Tensor delta_mean, delta_std;  // (1, l*2)
  torch::Tensor input_mean, input_std;  // (1, 1, input_dim), only with inputs

 private:
  void CheckRgb(const torch::Tensor& rgb) const;
  void CheckGrid(const torch::Tensor& grid) const;
  // the embedding of the input channels (B, embed_dim); checks their shape
  torch::Tensor EmbedInputs(const torch::Tensor& inputs);
  // ForwardNormalized up to the second dense layer's output (B, hidden), and from there to the
  // deltas (B, l, 2): ForwardWithGesture reads the features once for both heads
  torch::Tensor Features(const torch::Tensor& rgb_n, const torch::Tensor& grid_n,
                         const torch::Tensor& tau, const torch::Tensor& inputs);
  torch::Tensor Deltas(const torch::Tensor& features);
  // every head's deltas (B, Heads(), l, 2) metres, and the head of each row's class
  torch::Tensor AnswerDeltas(const torch::Tensor& features);
  static torch::Tensor PickHead(const torch::Tensor& answers, const torch::Tensor& classes);
  // the features of raw inputs (forward's checks and normalization, then Features)
  torch::Tensor RawFeatures(const torch::Tensor& rgb, const torch::Tensor& grid,
                            const torch::Tensor& tau, const torch::Tensor& inputs);
  bool reference_normalization_ = false;
};
TORCH_MODULE(Gesture2PathNet);

/// Maps raw int8 occupancy values to 0 (free), 1 (occupied), 0.5 (unknown); same rule as the net.
inline float GridValue(int8_t v) { return v < 0 ? 0.5f : (v >= 50 ? 1.f : 0.f); }

/// Throws g2p::Error "<kind> '<file>' is corrupt: tensor '<name>' has N non-finite values" when
/// `t` holds NaN or inf (loaded weights: they would only show as a policy that always falls back).
void RequireFiniteTensor(const torch::Tensor& t, const std::string& name, const std::string& file,
                         const std::string& kind = "checkpoint");

/// Computes normalization statistics on up to `max_windows` windows of `source` (evenly spaced).
NormStats ComputeNormStats(const data::WindowSource& source, int max_windows);

/// Everything a checkpoint holds besides the weights.
struct CheckpointMeta {
  NormStats stats;  // informational copy; the net's buffers are authoritative
  int epoch = 0;
  double best_val_l2 = 0;
  std::string run_config_json;
  std::string train_state_json;  // training history, for resume
};

/// Writes net + meta (+ the Adam state when `optimizer` is given) to `path` atomically.
void SaveCheckpoint(const std::string& path, Gesture2PathNetImpl& net, const CheckpointMeta& meta,
                    torch::optim::Optimizer* optimizer = nullptr);

struct LoadedCheckpoint {
  Gesture2PathNet net{nullptr};
  CheckpointInfo info;
  std::string train_state_json;
};

/// Reads a checkpoint: builds the net from its stored NetConfig and loads the weights and the
/// normalization buffers. Throws g2p::Error naming the file when it is missing, truncated/corrupt,
/// or its NetConfig differs from `*expected` (the message lists the differing keys).
LoadedCheckpoint LoadCheckpoint(const std::string& path, const NetConfig* expected = nullptr);

/// Loads the optimizer state stored in `path` into `optimizer` (false when it holds none).
bool LoadOptimizerState(const std::string& path, torch::optim::Optimizer* optimizer);

/// (MallocMode and TuneMalloc are declared in g2p/model/predictor.h, torch-free.)

/// A batch in tensor form (raw values; the net normalizes).
struct Batch {
  torch::Tensor rgb;     // uint8 (B, k, H, W, 3)
  torch::Tensor grid;    // int8 (B, k, G, G)
  torch::Tensor tau;     // float (B, 2)
  torch::Tensor deltas;  // float (B, l, 2)
  torch::Tensor inputs;  // float (B, k, input_dim); undefined when the windows carry none
  torch::Tensor gesture;  // int64 (B): GestureLabel of each window (-1: unknown gesture)
  torch::Tensor since_onset;  // float (B): s from the gesture onset to the window's step
                              // (data::kNoOnset without one)
  torch::Tensor delta_weight;  // float (B): 1, 0 for a head-only window (data::Window::head_only);
                               // undefined when the batch has none
};
/// The auxiliary head's label of a window: its gesture's enum value (g2p/core/gesture.h) from the
/// onset on, `none` before it (nothing shown yet), -1 when the gesture name is unknown.
int64_t GestureLabel(const data::Window& w);
/// The gesture head's targets of a batch: batch.gesture, and none from `shown_s` s after the
/// onset on (train.gesture_label_s: the head names what the person shows, not what the robot
/// does later); shown_s <= 0: batch.gesture itself. follow_shown_s > 0 ends the follow windows'
/// targets that long after the onset instead (train.follow_label_s: its walk is shown too).
/// ignore_after: -1 (no target) instead of none after the end (train.gesture_label_ignore_after).
torch::Tensor ShownLabels(const Batch& batch, double shown_s, double follow_shown_s = 0,
                          bool ignore_after = false);

/// Copies the windows `indices` of `source` into a Batch. Throws g2p::Error on a window whose
/// sizes disagree with the source's shape.
Batch AssembleBatch(const data::WindowSource& source, const std::vector<int64_t>& indices);

/// The L2 loss: per window the sum of squared delta errors (m^2), mean over the batch. With a
/// defined `weight` (Batch::delta_weight) the mean is over the windows of weight 1 (0 when none).
torch::Tensor DeltaL2(const torch::Tensor& predicted, const torch::Tensor& target,
                      const torch::Tensor& weight = {});

/// Each window's L2 (sum of squared delta errors, m^2) under `net` in eval mode, split into its
/// x (forward) and y (left) parts, for the windows `indices` of `source`, in batches of
/// `batch_size`; the net is left in the mode it was in. With answer heads each window is scored
/// on its own gesture's set (GestureLabel: the set that drives once the policy latched it).
std::vector<std::array<double, 2>> WindowL2(Gesture2PathNetImpl& net,
                                            const data::WindowSource& source,
                                            const std::vector<int64_t>& indices, int batch_size);

}  // namespace g2p::model
