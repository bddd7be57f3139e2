#pragma once
/// Imitation-learning training of the Gesture2Path network (plain C++ interface, no torch).
///
/// Adam on the L2 loss of the deltas: for each window, the sum over the l*2 outputs of the squared
/// error in metres; a batch's loss is the mean over its windows. Mini-batches are drawn without
/// replacement from a seeded permutation of all training windows, reshuffled per epoch from
/// (seed, epoch), so a resumed run draws the same batches as an uninterrupted one. After every
/// epoch the validation L2 (same definition) is measured; `best.pt` keeps the lowest, `last.pt`
/// the latest state (weights + Adam state), from which `resume` continues.
///
/// The run folder holds: config.yaml (the resolved TrainConfig), metrics.csv (epoch, train_l2,
/// val_l2, lr, seconds), curve.png (redrawn every epoch), best.pt, last.pt.

#include <atomic>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "g2p/data/window.h"
#include "g2p/model/config.h"
#include "g2p/model/distributed.h"

namespace g2p::model {

/// One row of metrics.csv.
struct EpochMetrics {
  int epoch = 0;        // 1-based
  double train_l2 = 0;  // mean training loss over the epoch's batches, m^2
  double val_l2 = 0;    // validation L2, m^2
  double lr = 0;        // learning rate used in this epoch
  double seconds = 0;   // wall time of the epoch (training + validation)
  double val_l2_gesture = std::nan("");  // validation L2 over the gesture-phase windows only
                                         // (TrainConfig::gesture_phase_s), NaN when there are none
};

/// Where and how a training run goes (everything that is not a hyper-parameter).
struct TrainRun {
  std::string out_dir;          // run folder, created when missing
  bool resume = false;          // continue from out_dir/last.pt (refused when out_dir/config.yaml
                                // differs from this run's config in more than threads, prefetch,
                                // progress_period_s, frame_cache_mb, epochs)
  bool overwrite = false;       // replace a finished run in out_dir (its best.pt, last.pt,
                                // metrics.csv, curve.png, config.yaml, epoch_<e>.pt are removed
                                // first); without it and without resume such a folder is refused
  std::string run_config_json;  // stored in checkpoints (e.g. the CLI's full resolved config);
                                // empty: ToJson(TrainConfig)
  std::string data_json;        // what the windows come from (the CLI: the --data files, their
                                // sizes, --gestures, the window counts), written as data.json;
                                // --resume refuses a run whose data.json differs; empty: unchecked
  bool handle_sigint = true;    // Ctrl-C saves last.pt and returns with interrupted = true
  bool show_progress = true;    // Progress bar on stderr
  /// Called after every epoch (after the checkpoints are written). Tests use it to stop early.
  std::function<void(const EpochMetrics&)> on_epoch;
  /// Training stops at the next batch boundary (saving last.pt) when this becomes true.
  std::atomic<bool>* stop = nullptr;
  /// This process's rank in a data-parallel job (world_size 1: train alone). See distributed.h.
  DistributedConfig distributed;
};

struct TrainResult {
  std::vector<EpochMetrics> history;  // every epoch so far, including those before a resume
  int best_epoch = 0;
  double best_val_l2 = 0;
  bool interrupted = false;  // stopped by SIGINT or TrainRun::stop
  std::string best_path, last_path;
};

/// Trains on `train`, validates on `val` (both must have the same WindowShape). The network's
/// k, l, image_size and grid_size are taken from the data. Throws g2p::Error on bad config, empty
/// sources, mismatched shapes or, with resume, a missing/incompatible last.pt.
TrainResult Train(const TrainConfig& config, const data::WindowSource& train,
                  const data::WindowSource& val, const TrainRun& run);

/// The core of `gesture2path train`: splits nothing, only forwards to Train() after logging the
/// sizes. Sources come from the data module (HDF5) or from MakeSyntheticWindows().
TrainResult TrainFromSources(const TrainConfig& config, const data::WindowSource& train,
                             const data::WindowSource& val, const TrainRun& run);

/// Whether window `index` of `source` lies in the gesture phase (TrainConfig::gesture_phase_s).
bool InGesturePhase(const data::WindowSource& source, int64_t index, const TrainConfig& config);

/// An epoch's sampling pool: every window index of `source` once, gesture-phase windows
/// config.gesture_weight times, and with config.balance_gestures each gesture's windows
/// round(largest gesture's count / its count) times as well (with config.balance_exact that
/// ratio unrounded: each gesture's windows then add up to the largest gesture's count, the
/// fractions spread over its windows by error diffusion). Epochs draw seeded permutations.
std::vector<int64_t> SamplingPool(const data::WindowSource& source, const TrainConfig& config);

/// The window order of epoch `epoch` (1-based): `count` entries drawn from `pool`, as seeded
/// permutations of the whole pool, or demo-major with config.shuffle_demos (see TrainConfig).
std::vector<int64_t> EpochWindowOrder(const TrainConfig& config, const data::WindowSource& source,
                                      const std::vector<int64_t>& pool, int epoch, int64_t count);

/// Reads metrics.csv back (for tests and reports). Throws g2p::Error naming the file.
std::vector<EpochMetrics> ReadMetricsCsv(const std::string& path);

/// Draws the training curve (train and validation L2 per epoch, log scale) as a PNG.
void DrawTrainingCurve(const std::vector<EpochMetrics>& history, const std::string& png_path,
                       const std::string& title = "");

}  // namespace g2p::model
