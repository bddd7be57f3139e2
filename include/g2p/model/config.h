#pragma once
/// Configuration of the Gesture2Path network and of its training (plain C++, no torch).
///
/// The network (paper Sec. III-A, Fig. 3): the k RGB frames and the k occupancy grids of a window
/// each go through a branch of 3D convolutions to a 64-d embedding, tau = g - p_n goes through a
/// linear layer to a 64-d latent, the three are added, and three dense layers (the last linear)
/// give l position deltas (metres, robot frame at step n, see g2p/data/window.h).

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "g2p/core/error.h"

namespace g2p::model {

/// The network's shape. k, l, image_size and grid_size are the window shape (training takes them
/// from the data); the rest are the layer widths.
struct NetConfig {
  int k = 10;           // history length (frames per window); `train --data` cuts windows with it
  int l = 10;           // prediction length (deltas per window); likewise
  int image_size = 64;  // RGB frames are image_size x image_size x 3 (training: from the data)
  int grid_size = 64;   // occupancy grids are grid_size x grid_size (training: from the data)
  // RGB branch: a 1xPxP stride-P patch stem with rgb_channels[0] channels, then one
  // 3x4x4 stride-2 (time and space) convolution per further entry. Spatial kernels >= 4 keep every
  // layer on oneDNN at batch 1 (LibTorch 1.13 otherwise falls back to slow_conv3d).
  std::vector<int> rgb_channels = {16, 32, 48};
  std::vector<int> grid_channels = {8, 16, 32};  // occupancy branch, same layer pattern
  int rgb_patch = 0;   // stem patch P of the RGB branch; 0: max(4, image_size / 32)
  int grid_patch = 0;  // stem patch of the occupancy branch; 0: max(4, grid_size / 32)
  int pool_depth = 2;  // each branch ends in adaptive average pooling to depth x size x size,
  int pool_size = 4;   // flattened, then Linear -> embed_dim (keeps where things are in view)
  int embed_dim = 64;  // the paper's 64-d embeddings of images, grids and tau
  int hidden = 256;    // width of the first two dense layers (ReLU); the third is linear
  bool blind = false;  // ablation: the network sees tau but zero images and grids
  // observation channels (g2p/core/channel.h, sim.sensors) the network also reads: their k newest
  // values, standardized, through Linear -> embed_dim, added to the other embeddings; none in
  // the paper
  std::vector<std::string> inputs;
  int input_dim = 0;  // values per step of `inputs` together (training: from the data)
  // an auxiliary head on the second dense layer naming the window's gesture (0: none, the
  // paper's net). Training only (train.gesture_head_weight sets it): the policy reads the deltas
  int gesture_classes = 0;
  // answer heads (ours): the last dense layer gives one set of l deltas per gesture class (the
  // answer to that gesture), and forward() returns the set the gesture head names. Training fits
  // each window's own gesture's set (train.gesture_head_weight > 0 is required); the policy can
  // latch an answer once the gesture head is sure (policy.g2p.latch_probability).
  bool answer_heads = false;

  template <class V>
  void Visit(V& v) {
    v("k", k, "history length (train --data cuts windows with it)");
    v("l", l, "prediction length (train --data cuts windows with it)");
    v("image_size", image_size, "RGB frame side in pixels (set from the data when training)");
    v("grid_size", grid_size, "occupancy grid side in cells (set from the data when training)");
    v("rgb_channels", rgb_channels, "RGB branch: patch-stem width, then one stride-2 conv each");
    v("grid_channels", grid_channels, "occupancy branch widths, same pattern");
    v("rgb_patch", rgb_patch, "RGB stem patch size (>= 4); 0: max(4, image_size / 32)");
    v("grid_patch", grid_patch, "occupancy stem patch size (>= 4); 0: max(4, grid_size / 32)");
    v("pool_depth", pool_depth, "time bins of the pooled branch output");
    v("pool_size", pool_size, "spatial bins (per side) of the pooled branch output");
    v("embed_dim", embed_dim, "embedding width of images, grids and tau (paper: 64)");
    v("hidden", hidden, "width of the first two dense layers");
    v("blind", blind, "ablation: zero images and grids, the network sees only tau");
    v("inputs", inputs, "observation channels the network also reads, e.g. [odometry]");
    v("input_dim", input_dim, "values per step of those channels (set from the data)");
    v("gesture_classes", gesture_classes,
      "auxiliary gesture head outputs (0: none; train.gesture_head_weight sets it)");
    v("answer_heads", answer_heads,
      "one set of deltas per gesture class, chosen by the gesture head (needs gesture_head_weight)");
  }
  /// Throws naming the field: sizes positive and bounded, and the whole network within 2e9
  /// parameters (8 GB of float weights), checked before anything is allocated.
  void Validate() const;
  /// Sets of deltas the last dense layer gives: gesture_classes with answer heads, else 1.
  int Heads() const { return answer_heads && gesture_classes > 1 ? gesture_classes : 1; }
  /// The network's parameter count, from the config alone (no allocation).
  int64_t ParameterEstimate() const;
  bool operator==(const NetConfig&) const = default;
};

/// The stem patch actually used: `patch` when set, else the largest power of two >= 4 that is
/// <= max(4, size / 32) and divides `size` (64 -> 4, 128 -> 4, 256 -> 8, 512 -> 16).
inline int ResolvedPatch(int patch, int size) {
  if (patch > 0) return patch;
  int p = 4;
  while (p * 2 <= size / 32 && size % (p * 2) == 0) p *= 2;
  return p;
}

/// Training hyper-parameters (the `train` command's config file holds one of these).
struct TrainConfig {
  NetConfig net;
  int epochs = 120;  // paper: converges after about 120 epochs
  int batch_size = 32;
  int batches_per_epoch = 0;  // 0: ceil(training windows / batch_size)
  double lr = 1e-3;           // Adam learning rate
  double lr_final_fraction =
      0.1;                       // cosine decay from lr to lr * this over the epochs; 1 = constant
  double weight_decay = 0.0;     // Adam L2 weight decay
  int val_max_windows = 0;       // 0: every validation window each epoch; else a fixed subset
  int norm_max_windows = 2000;   // windows sampled to compute the normalization statistics
  int threads = 1;               // torch intra-op threads (1 + the loader thread fill 2 cores and
                                 // degrade gracefully beside another process; BENCHMARKS.md)
  bool prefetch = true;          // assemble the next batch in a second thread
  uint64_t seed = 0;             // initial weights and batch order
  double progress_period_s = 5;  // progress line period when stderr is not a terminal
  // The gesture phase: windows whose step n lies within [first, second] s after the demo's
  // gesture onset (the windows in which the gesture, seen in the pixels, decides the answer).
  // They are scored separately (val_l2_gesture) and, with gesture_weight w > 1, each appears w
  // times in an epoch's sampling pool (the paper samples every window once: w = 1).
  std::array<double, 2> gesture_phase_s = {0.0, 4.0};
  int gesture_weight = 1;
  // An auxiliary loss (ours, not the paper's): with w > 0 the net gets a head on its second
  // dense layer that names the window's gesture (none before the onset and in none demos), and
  // the loss is L2 + w * cross-entropy. The shared layers must then tell the gestures apart; the
  // policy still reads only the deltas.
  double gesture_head_weight = 0.0;
  // The head's targets end `gesture_label_s` s after the onset (none from then on: what the
  // person shows, not what the robot does afterwards); 0: the gesture to the demo's end.
  double gesture_label_s = 0.0;
  // The follow gesture's targets end `follow_label_s` s after its onset instead: the walk that
  // follows the "T" is part of what that person shows (0: gesture_label_s, as for the others).
  double follow_label_s = 0.0;
  // After those s a gesture demo's windows give the head no target at all (true) instead of none
  // (false): with a short gesture_label_s it is then trained only where the expert has not yet
  // answered, so the robot's own answer is no cue. None demos stay none to the end.
  bool gesture_label_ignore_after = false;
  // `train --head-data` windows train the gesture head through the shared layers (true) or only
  // the head's own layer, their features detached (false)
  bool head_data_trains_trunk = true;
  // Colour jitter (ours): each training window's frames get one draw of a brightness gain in
  // [1 - j, 1 + j] and a pull toward grey in [0, j] (model::JitterColors); 0: off (the paper).
  double color_jitter = 0.0;
  // Augmentation: every left/right training window also appears mirrored (images and grids
  // flipped left-right, y of tau and the deltas negated, left <-> right; model::MirrorWindow in
  // g2p/model/augment.h).
  bool mirror = false;
  // Each gesture's windows are sampled round(largest gesture's count / its count) times, so a
  // policy trained on several gestures sees each about equally often (the multi-gesture policy).
  bool balance_gestures = false;
  // With balance_gestures: the weights are largest / count exactly, not rounded to whole copies
  // (each window then gets the whole part, and error diffusion within its gesture spreads the
  // fraction), so every gesture's share of an epoch equals the largest gesture's.
  bool balance_exact = false;
  // `train --data` windows: false (the paper's "all possible subsequences") keeps only windows
  // whose l future deltas lie inside the demonstration; true also keeps the last l windows of
  // each demo, their deltas past the end padded with zeros (an instant stop where the demo ended
  // on entering the goal region, which no network can predict; docs/BENCHMARKS.md, pad_end).
  bool pad_end = false;
  int save_every = 0;  // also keep the weights of every n-th epoch as epoch_<e>.pt (0: none)
  // The batch order. 0: every epoch a seeded permutation of all windows (each window reads its k
  // frames from disk, so every frame is inflated ~k times per epoch). N > 0: demo-major, a
  // shuffle buffer of N demos: the demos in a seeded random order, N at a time, the windows of
  // those N shuffled together; with frame_cache_mb large enough for N demos' frames each frame
  // is inflated about once per epoch. Batches then mix N demos instead of all.
  int shuffle_demos = 0;
  int frame_cache_mb = 0;  // `train --data`: inflated frames kept per loader thread (0: 2 windows)

  template <class V>
  void Visit(V& v) {
    v("net", net, "network shape");
    v("epochs", epochs, "number of epochs");
    v("batch_size", batch_size, "windows per mini-batch");
    v("batches_per_epoch", batches_per_epoch, "0: one pass over the training windows");
    v("lr", lr, "Adam learning rate");
    v("lr_final_fraction", lr_final_fraction, "cosine decay to lr * this; 1 keeps lr constant");
    v("weight_decay", weight_decay, "Adam weight decay");
    v("val_max_windows", val_max_windows, "0: all validation windows; else a fixed subset");
    v("norm_max_windows", norm_max_windows, "windows sampled for normalization statistics");
    v("threads", threads, "torch intra-op threads");
    v("prefetch", prefetch, "assemble the next batch in a background thread");
    v("seed", seed, "seed of the initial weights and of the batch order");
    v("progress_period_s", progress_period_s, "progress line period (non-terminal)");
    v("gesture_phase_s", gesture_phase_s,
      "[from, to] s after the gesture onset: the windows scored as val_l2_gesture");
    v("gesture_weight", gesture_weight,
      "times each gesture-phase window appears in an epoch's sampling pool (1: uniform)");
    v("gesture_head_weight", gesture_head_weight,
      "weight of the auxiliary gesture-classification loss (0: none, the paper)");
    v("gesture_label_s", gesture_label_s,
      "the gesture head names the gesture up to this many s after the onset, none after (0: to the end)");
    v("follow_label_s", follow_label_s,
      "... for the follow gesture (its walk is shown too): s after the onset (0: gesture_label_s)");
    v("gesture_label_ignore_after", gesture_label_ignore_after,
      "after gesture_label_s the head gets no target (true) instead of none (false)");
    v("head_data_trains_trunk", head_data_trains_trunk,
      "--head-data windows train the shared layers too (true) or only the gesture head (false)");
    v("color_jitter", color_jitter,
      "per-window brightness gain 1 +- j and pull toward grey 0..j of the frames (0: off)");
    v("mirror", mirror, "also train on the mirror image of each left/right window (left <-> right)");
    v("balance_gestures", balance_gestures,
      "sample each gesture about equally often (weights from the window counts)");
    v("balance_exact", balance_exact,
      "balance_gestures with the exact weights largest / count (false: rounded to whole copies)");
    v("pad_end", pad_end,
      "train --data: also the windows whose future runs past the demo's end (zero deltas there)");
    v("save_every", save_every, "also write epoch_<e>.pt every n epochs (0: none)");
    v("shuffle_demos", shuffle_demos,
      "0: windows in a global random order; N: demo-major, N demos' windows shuffled together");
    v("frame_cache_mb", frame_cache_mb,
      "train --data: MB of inflated frames kept per loader thread (0: two windows' worth)");
  }
  void Validate() const {
    net.Validate();
    Require(epochs >= 1, "epochs must be >= 1, got {}", epochs);
    Require(batch_size >= 1, "batch_size must be >= 1, got {}", batch_size);
    Require(batches_per_epoch >= 0, "batches_per_epoch must be >= 0");
    Require(save_every >= 0, "save_every must be >= 0, got {}", save_every);
    Require(lr > 0, "lr must be > 0, got {}", lr);
    Require(lr_final_fraction > 0 && lr_final_fraction <= 1, "lr_final_fraction must be in (0, 1]");
    Require(weight_decay >= 0, "weight_decay must be >= 0");
    Require(val_max_windows >= 0 && norm_max_windows >= 1, "bad val/norm window counts");
    Require(threads >= 1, "threads must be >= 1, got {}", threads);
    Require(gesture_phase_s[0] <= gesture_phase_s[1], "gesture_phase_s must be [from, to] with "
            "from <= to, got [{}, {}]", gesture_phase_s[0], gesture_phase_s[1]);
    Require(gesture_weight >= 1, "gesture_weight must be >= 1, got {}", gesture_weight);
    Require(color_jitter >= 0 && color_jitter < 1, "color_jitter must be in [0, 1), got {}",
            color_jitter);
    Require(gesture_head_weight >= 0 && gesture_head_weight <= 1e3,
            "gesture_head_weight must be in [0, 1000], got {}", gesture_head_weight);
    Require(std::isfinite(gesture_label_s) && gesture_label_s >= 0,
            "gesture_label_s must be finite and >= 0, got {}", gesture_label_s);
    Require(std::isfinite(follow_label_s) && follow_label_s >= 0,
            "follow_label_s must be finite and >= 0, got {}", follow_label_s);
    Require(!net.answer_heads || gesture_head_weight > 0,
            "net.answer_heads needs the gesture head that chooses between them: set "
            "train.gesture_head_weight > 0");
    Require(shuffle_demos >= 0, "shuffle_demos must be >= 0, got {}", shuffle_demos);
    Require(frame_cache_mb >= 0 && frame_cache_mb <= (1 << 20),
            "frame_cache_mb must be in [0, 1048576], got {}", frame_cache_mb);
  }
};

/// Normalization statistics, computed on the training windows and stored in the checkpoint.
/// The network applies them inside its forward pass, so callers pass raw uint8 images, raw int8
/// grids (0 free, 100 occupied, -1 unknown), tau in metres and get deltas in metres.
struct NormStats {
  std::vector<float> rgb_mean = {0.5f, 0.5f, 0.5f};  // per channel, on pixel / 255
  std::vector<float> rgb_std = {0.25f, 0.25f, 0.25f};
  float grid_mean = 0.f;  // on the mapped grid value: free 0, occupied 1, unknown 0.5
  float grid_std = 1.f;
  std::vector<float> tau_mean = {0.f, 0.f};  // (x, y), metres
  std::vector<float> tau_std = {1.f, 1.f};
  std::vector<float> delta_mean;  // l * 2 values (one per output), metres; empty = 0
  std::vector<float> delta_std;   // l * 2 values; empty = 1
  std::vector<float> input_mean;  // input_dim values of the input channels; empty = 0
  std::vector<float> input_std;   // empty = 1

  template <class V>
  void Visit(V& v) {
    v("rgb_mean", rgb_mean);
    v("rgb_std", rgb_std);
    v("grid_mean", grid_mean);
    v("grid_std", grid_std);
    v("tau_mean", tau_mean);
    v("tau_std", tau_std);
    v("delta_mean", delta_mean);
    v("delta_std", delta_std);
    v("input_mean", input_mean);
    v("input_std", input_std);
  }
};

}  // namespace g2p::model
