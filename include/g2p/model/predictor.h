#pragma once
/// Inference with a trained Gesture2Path checkpoint behind a plain C++ interface (no torch in
/// this header), for the policy module.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "g2p/data/window.h"
#include "g2p/model/config.h"

namespace g2p::model {

/// What a checkpoint file says about itself (see ReadCheckpointInfo).
struct CheckpointInfo {
  NetConfig net;
  NormStats stats;
  int epoch = 0;                // epochs completed when it was written
  double best_val_l2 = 0;       // lowest validation L2 so far, m^2
  std::string run_config_json;  // the resolved run config
};

/// Reads the metadata of a checkpoint written by Train(). Throws g2p::Error naming the file when
/// it is missing, truncated/corrupt, or (when `expected` is given) its NetConfig differs from
/// `*expected` (the message lists the differing keys).
CheckpointInfo ReadCheckpointInfo(const std::string& path, const NetConfig* expected = nullptr);

/// Writes an untrained, randomly initialised (seeded) checkpoint of `net` with default
/// normalization statistics: for tests and benchmarks of code that needs a Predictor.
void WriteRandomCheckpoint(const std::string& path, const NetConfig& net, uint64_t seed = 0);

struct PredictorOptions {
  int threads = 1;      // torch intra-op threads (process-wide setting); 1 was fastest on 2 cores
  bool warm_up = true;  // run one forward pass at construction (primitive creation ~100 ms)
  bool tune_malloc = true;  // mallopt: keep freed activation buffers instead of unmapping them
};

/// How glibc malloc serves torch's large blocks. kHeapOnly: every block from the heap, freed ones
/// reused (the default of training, scoring and the policy); kMmapLarge: blocks over 32 MB are
/// mmapped and unmapped on every allocation (the project's setting before `bench train`'s work,
/// kept to measure the baseline).
enum class MallocMode { kHeapOnly, kMmapLarge };

/// mallopt for torch's allocation pattern: large activation buffers stay in the heap instead of
/// being mmapped and unmapped every forward pass (see docs/BENCHMARKS.md). Process-wide.
void TuneMalloc(MallocMode mode = MallocMode::kHeapOnly);

/// True when `path` is a TorchScript archive exported by gesture2path/torch_net.py (it carries
/// extra/g2p_meta.json with the network config); Predictor loads those too.
bool IsTorchScriptModel(const std::string& path);

/// A loaded network that predicts l deltas from the last k frames. Loads once; each Predict() at
/// batch 1 reuses preallocated input tensors. Not thread-safe (one Predictor per thread).
class Predictor {
 public:
  /// Loads `checkpoint_path`: a checkpoint written by Train(), or a TorchScript module exported
  /// from Python (torch.jit.save with extra/g2p_meta.json; forward(rgb uint8 (B, k, H, W, 3),
  /// grid int8 (B, k, G, G), tau float (B, 2)) -> float (B, l, 2) metres, as the C++ net's).
  /// Throws g2p::Error as ReadCheckpointInfo does (and for `expected`), or naming the file when a
  /// TorchScript module cannot be loaded, has a bad meta file or the wrong signature.
  explicit Predictor(const std::string& checkpoint_path, const PredictorOptions& options = {},
                     const NetConfig* expected = nullptr);
  ~Predictor();
  Predictor(Predictor&&) noexcept;
  Predictor& operator=(Predictor&&) noexcept;

  const NetConfig& net_config() const;
  const CheckpointInfo& info() const;
  /// The window shape the network expects (k, l, image_size, grid_size, the input channels;
  /// their mirror signs are not stored in a checkpoint and read +1).
  data::WindowShape shape() const;

  /// Predicts the l future deltas (metres, robot frame at the newest frame).
  /// `rgb_frames`: k pointers, oldest first, each image_size*image_size*3 raw RGB bytes (HWC).
  /// `grids`: k pointers, oldest first, each grid_size*grid_size int8 (0 / 100 / -1).
  /// `tau`: goal minus current position in the robot frame, metres.
  /// `deltas_out`: room for l*2 floats, (dx, dy) per step. Allocates nothing after the first call.
  /// `inputs`: k pointers, oldest first, each input_dim floats (the channels of
  /// net_config().inputs, concatenated); nullptr for a network without inputs.
  void Predict(const uint8_t* const* rgb_frames, const int8_t* const* grids,
               std::array<float, 2> tau, float* deltas_out, const float* const* inputs = nullptr);

  /// Answer heads (NetConfig::answer_heads): how many (the gesture classes), else 0.
  int answer_classes() const;
  /// Answer heads: every head's deltas, answer_classes() * l * 2 floats (head g from g * l * 2),
  /// and the gesture head's answer_classes() logits, from the same inputs as Predict (which gives
  /// the head with the largest logit). Throws g2p::Error for a network without answer heads.
  void PredictAnswers(const uint8_t* const* rgb_frames, const int8_t* const* grids,
                      std::array<float, 2> tau, float* answers_out, float* logits_out,
                      const float* const* inputs = nullptr);

  /// Convenience for a whole Window (checks sizes; throws g2p::Error on a mismatch).
  std::vector<float> Predict(const data::Window& window);

 private:
  void LoadScript(const std::string& path, const NetConfig* expected);
  void PredictScript(const uint8_t* const* rgb_frames, const int8_t* const* grids,
                     std::array<float, 2> tau, float* deltas_out);
  // copies the k input rows into the preallocated inputs tensor (checks them)
  void CopyInputs(const float* const* inputs);
  // the frames, grids and tau into the preallocated normalized tensors
  void FillInputs(const uint8_t* const* rgb_frames, const int8_t* const* grids,
                  std::array<float, 2> tau);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace g2p::model
