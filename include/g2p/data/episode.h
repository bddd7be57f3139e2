#pragma once
/// One recorded demonstration in memory, as it is stored in HDF5 (robomimic layout):
///
///   /data/demo_<index>/obs/rgb        (T, H, W, 3) uint8   head camera, row 0 = top, RGB
///   /data/demo_<index>/obs/occupancy  (T, G, G)    int8    egocentric grid (sim::Observation)
///   /data/demo_<index>/obs/pose       (T, 3)       float64 X_WR = (x, y, theta), world, m / rad
///   /data/demo_<index>/obs/goal       (T, 2)       float64 goal g in the world frame, m
///   /data/demo_<index>/actions        (T, 2)       float64 command (v m/s, w rad/s) sent at step t
///   /data/demo_<index>/person         (T, 3)       float64 X_WH of the person (privileged truth,
///                                                  for figures and re-judging; not an observation)
///   /data/demo_<index>/obs/<channel>  (T, dim)     float32 one per observation channel
///                                                  (g2p/core/channel.h; attribute `mirror`: the
///                                                  dim signs under the left-right mirror)
///   attributes of demo_<index>: num_samples, gesture, participant, seed, duration (s), dt (s),
///   split ("train"/"valid"), episode_index, retries, judge_passed (0/1), judge_score,
///   verdict (judge::Verdict as JSON), scenario (JSON).
/// Sample t is the observation after t control steps; actions[t] is the command applied next.

#include <cstdint>
#include <string>
#include <vector>

#include "g2p/core/channel.h"

namespace g2p::data {

/// One observation channel over a whole demonstration.
struct ChannelTrack {
  std::string name;
  int dim = 0;                // values per sample
  std::vector<float> mirror;  // dim signs (+1 / -1) under the left-right mirror
  std::vector<float> values;  // T * dim, sample-major
};

struct Episode {
  int image_size = 0;             // H = W of rgb
  int grid_size = 0;              // G of occupancy
  std::vector<uint8_t> rgb;       // T * H * W * 3
  std::vector<int8_t> occupancy;  // T * G * G
  std::vector<double> pose;       // T * 3
  std::vector<double> goal;       // T * 2
  std::vector<double> actions;    // T * 2
  std::vector<double> person;     // T * 3
  std::vector<ChannelTrack> channels;  // the observation channels, in the world's order

  int64_t index = 0;            // episode index in the collection plan (names demo_<index>)
  std::string gesture;          // "left", "right", "circle", "follow", "none"
  std::string participant;      // participant label, e.g. "train-3"
  std::string split = "train";  // "train" or "valid"
  uint64_t seed = 0;            // seed of the attempt that was kept
  int retries = 0;              // failed attempts before this one
  double dt = 0.1;              // s between samples
  double gesture_onset_s = -1;  // s from the first sample to the gesture onset (-1: none seen)
  int64_t label_start = 0;      // first sample whose future the expert drove (a DAgger rollout:
                                // the learner drove before it); windows start there
  bool judge_passed = false;
  double judge_score = 0.0;
  std::string verdict_json = "{}";
  std::string scenario_json = "{}";

  int64_t length() const { return int64_t(pose.size() / 3); }
  double duration_s() const { return length() > 0 ? double(length() - 1) * dt : 0.0; }
  std::string name() const { return "demo_" + std::to_string(index); }
  /// Appends the values of `channels` (one observation) to the tracks, creating them at the first
  /// sample. Throws g2p::Error when the channels differ from the first sample's.
  void AppendChannels(const std::vector<Channel>& channels);
  /// Throws g2p::Error naming the field whose size does not match length().
  void Validate() const;
};

}  // namespace g2p::data
