#pragma once
/// Offline scoring of trained checkpoints on demonstration windows: the L2 of the predicted deltas
/// (as in training) over all windows and binned by the time since the gesture onset, so two
/// policies (e.g. a net and its blind ablation) can be compared where the gesture decides.

#include <cstdint>
#include <string>
#include <vector>

#include "g2p/data/window.h"

namespace g2p::model {

struct ScoreOptions {
  /// Bin edges in seconds since the onset, increasing. Bins: before the first edge, between each
  /// pair, from the last on; windows of demos without an onset get a bin of their own.
  std::vector<double> edges_s = {0.0, 0.6, 1.6, 3.0, 6.0};
  int64_t max_windows = 0;  // score an evenly spaced subset of this many windows (0: all)
  int batch_size = 32;
  int threads = 2;          // torch intra-op threads
  bool show_progress = true;
};

struct ScoreBin {
  std::string label;   // "< 0 s", "0-0.6 s", ..., ">= 6 s", "no onset"
  double from_s = 0, to_s = 0;  // [from, to); +-inf at the ends, NaN for "no onset"
  int64_t windows = 0;
  double mean_l2 = 0;  // m^2; NaN when the bin is empty
  double mean_l2_x = 0;  // ... of which the forward (x) parts of the deltas: speed
  double mean_l2_y = 0;  // ... and the sideways (y) parts: steering
};

struct CheckpointScore {
  std::string checkpoint;
  bool blind = false;          // the net's ablation flag
  int64_t windows = 0;
  double mean_l2 = 0;          // over every scored window, m^2
  double mean_l2_x = 0, mean_l2_y = 0;  // its forward and sideways parts
  std::vector<ScoreBin> bins;  // in order; the "no onset" bin only when it has windows
};

/// Loads `checkpoint` (g2p::Error naming the file when it is missing, corrupt, or its k, l,
/// image or grid size differ from `source`'s) and scores the windows of `source`. Throws
/// g2p::Error on bad options (edges not increasing, negative max_windows) or an empty source.
CheckpointScore ScoreCheckpoint(const std::string& checkpoint, const data::WindowSource& source,
                                const ScoreOptions& options = {});

/// The bin labels and ranges of `edges_s` (checks them as ScoreCheckpoint does).
std::vector<ScoreBin> MakeScoreBins(const std::vector<double>& edges_s);

/// Index into MakeScoreBins(edges_s) for a window `since_onset_s` seconds after the onset
/// (data::kNoOnset: the "no onset" bin, index edges_s.size() + 1).
size_t ScoreBinOf(const std::vector<double>& edges_s, double since_onset_s);

}  // namespace g2p::model
