#pragma once
/// Demonstration datasets in HDF5 (robomimic layout, readable by h5py) and the training windows
/// they give.
///
/// File layout (see episode.h for one demo):
///   /data                 attributes: total (samples over all demos), num_demos, config (the
///                         resolved run config as JSON), env_args (robomimic-style JSON),
///                         format_version, image_size, grid_size
///   /data/demo_<i>/...    one group per demonstration, i = the episode index in the plan
///   /mask/train, /mask/valid   1-D arrays of fixed-length ASCII demo names (numpy 'S'),
///                         the 90/10 split by trajectory
/// Datasets are chunked (`chunk_frames` samples per chunk), byte-shuffled and deflated. Objects
/// carry no modification times, so the same demos give byte-identical files.
///
/// Thread safety: the serial HDF5 library is not thread-safe; every function here takes one
/// process-wide lock around its HDF5 calls, so they may be called from any thread.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "g2p/data/episode.h"
#include "g2p/data/window.h"

namespace g2p::data {

struct WriterOptions {
  int deflate_level = 4;  // gzip level 0-9 (4: most of the gain of 9 at a fraction of the time)
  int chunk_frames = 4;   // samples per chunk of the per-step datasets
  bool shuffle = true;    // byte shuffle before deflate (helps the float and int8 datasets)
};

/// Writes a dataset file under TempPathFor(path) and renames it to `path` in Finish(); the
/// temporary file is removed when the writer is destroyed without Finish (nothing half-written
/// ever carries the final name). Not copyable.
class DatasetWriter {
 public:
  /// Creates the temporary file (parent folders too). Throws g2p::Error naming the path.
  explicit DatasetWriter(std::string path, WriterOptions options = {});
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  /// Appends one demonstration as /data/demo_<e.index>. Throws g2p::Error on a malformed episode
  /// (Episode::Validate), a duplicate name or an image/grid size that differs from the first demo.
  void Add(const Episode& e);
  /// Copies every demo of another dataset file into this one (raw chunks, no recompression), in
  /// name order of their episode index. Throws like Add and on a bad source file.
  void CopyDemosFrom(const std::string& file);
  /// Writes the masks and /data attributes, closes and renames. `config_json` is stored as the
  /// /data attribute `config`.
  void Finish(const std::string& config_json);

  int64_t num_demos() const { return int64_t(names_.size()); }
  int64_t total_samples() const { return total_; }
  const std::string& path() const { return path_; }

 private:
  void Register(const std::string& name, const std::string& split, int64_t length, int image,
                int grid);

  std::string path_, tmp_path_;
  WriterOptions options_;
  int64_t file_ = -1;  // hid_t
  std::vector<std::string> names_, train_, valid_;
  int64_t total_ = 0;
  int image_size_ = 0, grid_size_ = 0;
  bool finished_ = false;
};

/// `gesture2path data merge A.h5 B.h5 ... --out all.h5`: the demos of every input (the shards of
/// one collection) into one file, numbering, masks and per-demo attributes kept, the common
/// config stored. Throws g2p::Error naming the file when the inputs' configs differ, a demo name
/// appears twice, an input is unreadable or `out` is an input; `out` appears only when complete.
struct MergeSummary {
  int64_t demos = 0, samples = 0;
};
MergeSummary MergeDatasets(const std::vector<std::string>& inputs, const std::string& out);

/// Writes `episodes` to `path` in one go (DatasetWriter Add + Finish).
void WriteDataset(const std::string& path, const std::vector<Episode>& episodes,
                  const std::string& config_json = "{}", WriterOptions options = {});

/// What the reader knows about one demo without loading its frames.
struct DemoInfo {
  std::string file;    // the dataset file
  std::string name;    // "demo_<i>"
  int64_t index = 0;   // episode_index attribute
  int64_t length = 0;  // T
  int image_size = 0, grid_size = 0;
  std::string gesture, participant, split;  // split from /mask (train / valid)
  uint64_t seed = 0;
  int retries = 0;
  double duration_s = 0.0;
  double dt = 0.1;               // s between samples
  double gesture_onset_s = -1;   // s from the first sample to the gesture onset; -1: none, or a
                                 // file written before the attribute existed
  bool judge_passed = false;
  double judge_score = 0.0;
  int64_t label_start = 0;       // attribute `label_start` (DAgger rollouts; absent: 0)
  bool head_only = false;        // not in the file: Hdf5Windows::Open marks the demos of
                                 // WindowOptions::head_only (their label_start is then 0)
  std::vector<std::string> channels;  // its observation channels (obs/<name>), in name order
};

/// Opens each file and checks its structure: every demo has obs/rgb (T,H,W,3) uint8,
/// obs/occupancy (T,G,G) int8, obs/pose (T,3), obs/goal (T,2), actions (T,2) with one T (and
/// every further obs/<channel> has T rows), the
/// attributes above, and appears in exactly one of /mask/train and /mask/valid. Throws
/// g2p::Error naming the file and the field ("<file>: /data/demo_3: missing dataset
/// 'obs/occupancy'"), also for files that are not HDF5 or are truncated.
std::vector<DemoInfo> ListDemos(const std::vector<std::string>& files);

/// The /data attribute `config` (JSON text) of a dataset file.
std::string ReadConfigJson(const std::string& file);

/// One whole demo (frames only when `with_frames`). Throws g2p::Error naming file and field.
Episode ReadEpisode(const std::string& file, const std::string& demo, bool with_frames = true);

struct WindowOptions {
  std::string split = "train";          // "train", "valid" or "all"
  std::vector<std::string> gestures;    // keep demos of these gestures; empty = all
  int k = 10;                           // history length
  int l = 10;                           // prediction length
  std::vector<std::string> inputs;      // observation channels the windows carry (obs/<name>)
  bool pad_end = true;                  // see sampler.h
  int cache_demos = 8;                  // open demos kept (HDF5 handles + chunk cache)
  int64_t chunk_cache_bytes = 8 << 20;  // HDF5 chunk cache per open dataset (fallback reads)
  int frame_cache_mb = 0;  // inflated frames kept per reading thread (LRU); 0: two windows' worth
  // those of `files` whose demos train the gesture head only (train --head-data): every step is
  // a window, label_start ignored (a DAgger rollout's learner part too: the person's gesture is
  // known whoever drives), and Window::head_only says its deltas are no target
  std::vector<std::string> head_only;
};

/// Every window of the selected demos of `files`, streamed from disk (poses and goals of all
/// demos are held in memory, a few MB; frames are read per window). Windows are ordered by file,
/// then demo (episode index), then step n; window (d, n) is the sampler's window at step n of
/// demo d (see sampler.h for the padding).
/// Reading: for files written by DatasetWriter (chunks of whole frames, shuffle + deflate on
/// 1-byte data) Get() reads the raw chunks under the HDF5 lock and inflates them outside it,
/// into a small per-thread cache of inflated chunks, so loader threads inflate in parallel and
/// consecutive windows reuse chunks; other layouts fall back to a hyperslab read under the lock.
class Hdf5Windows : public WindowSource {
 public:
  /// Validates the files (ListDemos) and indexes the windows. Throws g2p::Error on a bad file, an
  /// unknown split, images of different sizes, a demo without one of `inputs` (or with another
  /// size or mirror than the first demo's), or when no window is selected.
  static std::unique_ptr<Hdf5Windows> Open(const std::vector<std::string>& files,
                                           const WindowOptions& options);
  ~Hdf5Windows() override;

  WindowShape shape() const override { return shape_; }
  int64_t size() const override;
  /// Thread-safe. Throws g2p::Error on an index outside [0, size()) or a read failure.
  void Get(int64_t index, Window* out) const override;
  double SinceOnset(int64_t index) const override;
  std::string GestureOf(int64_t index) const override;
  int64_t DemoOf(int64_t index) const override { return Locate(index).first; }

  /// The selected demos, in window order.
  const std::vector<DemoInfo>& demos() const { return demos_; }
  /// The (demo position in demos(), step n) of a window.
  std::pair<int, int64_t> Locate(int64_t index) const;

 private:
  Hdf5Windows() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  WindowShape shape_;
  WindowOptions options_;
  std::vector<DemoInfo> demos_;
};

/// Hdf5Windows::Open as a WindowSource.
std::unique_ptr<WindowSource> OpenWindows(const std::vector<std::string>& files,
                                          const WindowOptions& options);

}  // namespace g2p::data
