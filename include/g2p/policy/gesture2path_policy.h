#pragma once
/// Gesture2Path in the closed loop (paper section III-A-2, Fig. 2 and 6).
///
/// Planning loop: every `period` steps (default k, i.e. 1 Hz at 10 Hz with k = 10) the network
/// reads the last k observations (images and egocentric grids, oldest first; before k steps have
/// passed the first observation is repeated, as the training windows are padded) and
/// tau = R_n^T (g - p_n), and predicts l deltas in the robot frame at step n. The intermediate
/// target is p_t = p_n + R_n sum_i delta_i (world frame), held until the next prediction.
/// Control loop: at every step the MPC drives from the current pose towards p_t on the current
/// occupancy grid. It is not constrained to the predicted path, and a new target may arrive
/// before the old one is reached.
///
/// Hand-over: within `handover_radius_m` of the final goal the MPC drives to the goal itself.
/// Fallback (documented): when a prediction is non-finite, or took longer than `max_net_ms`
/// (a late answer in a real 10 Hz loop), it is discarded; the MPC keeps driving to the last good
/// target while it is at most `hold_target_s` old, then (or when there is none) the plain MPC
/// drives to the final goal until the next prediction succeeds; StepRecord::fallback (driving
/// to the goal) and ::reason say so.
///
/// Sensor faults (`safety`): every frame is checked as it arrives: stale (its capture time lags
/// the step by more than max_frame_age_s: frames dropped), frozen (byte for byte the previous
/// frame while the robot moves, in a view with texture: a stuck driver; at 64x64 a bare wall
/// ahead repeats for seconds while driving, so nearly uniform frames are not judged) or black
/// (mean byte below black_level). A bad frame is replaced in the history by the frame before it
/// (as the first frame repeats at the start of a window), and the robot slows to slow_mps while
/// any of the k frames the network reads is bad (reason "camera: ..."). With more than
/// max_bad_frames of them bad no prediction is made or used: the MPC drives to the last good
/// target (held as above, then the final goal) until few enough bad frames remain. A LiDAR scan
/// with fewer than min_lidar_valid of its beams valid caps the speed at slow_mps too (reason
/// "lidar: ..."); the MPC still avoids what the grid shows.

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "g2p/core/config.h"
#include "g2p/core/rng.h"
#include "g2p/data/window.h"
#include "g2p/policy/mpc_policy.h"

namespace g2p::policy {

/// The network boundary: predicts l deltas from k frames. model::Predictor is the real one
/// (LoadDeltaPredictor); tests may substitute their own.
class DeltaPredictor {
 public:
  virtual ~DeltaPredictor() = default;
  virtual data::WindowShape shape() const = 0;
  /// See model::Predictor::Predict: k frame pointers oldest first, tau in metres, l*2 outputs;
  /// `inputs`: k pointers to shape().input_dim() channel values (nullptr when it has none).
  virtual void Predict(const uint8_t* const* rgb, const int8_t* const* grids,
                       std::array<float, 2> tau, float* deltas, const float* const* inputs) = 0;
  /// Answer heads (model::Predictor::answer_classes): how many gesture classes, 0 without.
  virtual int answer_classes() const { return 0; }
  /// Answer heads: every class's deltas (answer_classes() * l * 2) and the gesture head's logits
  /// (answer_classes()); see model::Predictor::PredictAnswers. Throws g2p::Error without.
  virtual void PredictAnswers(const uint8_t* const* rgb, const int8_t* const* grids,
                              std::array<float, 2> tau, float* answers, float* logits,
                              const float* const* inputs);
};

/// An ensemble of networks of one shape: Predict averages the members' deltas; with answer heads,
/// PredictAnswers averages every class's deltas and the gesture heads' probabilities (the logits
/// it returns are the logarithms of the mean probabilities, so their softmax is that mean).
/// Throws g2p::Error when there is no member or the members differ in shape or answer classes.
std::unique_ptr<DeltaPredictor> MakeEnsemble(std::vector<std::unique_ptr<DeltaPredictor>> members);

/// Loads a checkpoint into a DeltaPredictor backed by model::Predictor. Throws g2p::Error naming
/// the file when it is missing, corrupt or from another network config. A run folder may hold
/// more members of an ensemble: `member_1/`, `member_2/`, ... beside the checkpoint (each another
/// training of the same data and config, with another train.seed), counted up to the first that
/// has no file of the checkpoint's name; with any, the result is their MakeEnsemble.
std::unique_ptr<DeltaPredictor> LoadDeltaPredictor(const std::string& checkpoint_path,
                                                   int threads = 1);

/// What Gesture2Path checks of its sensors, and how it slows when one fails (see above).
struct SensorSafetyConfig {
  bool enabled = true;
  double max_frame_age_s = 0.15;  // a frame captured longer ago than this is stale
  double black_level = 3.0;       // a frame whose mean byte is below this is black
  double moving_mps = 0.1;        // the robot moves: an unchanged frame is then frozen ...
  double frozen_min_std = 10.0;   // ... if it shows something (byte std; a bare wall may repeat)
  int max_bad_frames = 4;         // of the k frames: more, and the network is not used
  double min_lidar_valid = 0.9;   // fewer valid beams than this fraction: the LiDAR is degraded
  double slow_mps = 0.3;          // speed cap while a sensor is faulty
  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "check camera frames and LiDAR scans, slow and fall back on faults");
    v("max_frame_age_s", max_frame_age_s, "frames older than this are stale (dropped), s");
    v("black_level", black_level, "frames with a mean byte below this are black");
    v("moving_mps", moving_mps, "an unchanged frame while moving faster than this is frozen, m/s");
    v("frozen_min_std", frozen_min_std,
      "... when its bytes' std is at least this (a featureless view repeats legitimately)");
    v("max_bad_frames", max_bad_frames,
      "bad frames (replaced by the one before) among the k the network may still read");
    v("min_lidar_valid", min_lidar_valid, "fraction of valid beams below which the LiDAR is degraded");
    v("slow_mps", slow_mps, "forward speed cap while a sensor is faulty, m/s");
  }
  void Validate() const;
};

/// Injected compute faults (robustness tests; none by default).
struct FaultInjectionConfig {
  double late_probability = 0.0;  // chance that a prediction arrives late_ms later than measured
  double late_ms = 200.0;
  template <class V>
  void Visit(V& v) {
    v("late_probability", late_probability, "chance that a prediction is made late (0: never)");
    v("late_ms", late_ms, "how much later such a prediction arrives, ms");
  }
  void Validate() const;
};

struct Gesture2PathConfig {
  int period = 0;                  // steps between predictions; 0: k of the network
  double handover_radius_m = 1.0;  // drive to the final goal itself when this close
  double max_net_ms = 80.0;        // predictions slower than this are discarded (late)
  double hold_target_s = 2.0;      // after a failed prediction or a camera fault, keep the last
                                   // good target this long before driving to the goal
  // The MPC treats p_t as a point to stop at, so it drives there slower than the predicted
  // motion (docs/BENCHMARKS.md, lead_steps), and the network, which
  // reads its own speed from the frames, then predicts slower still. The target is therefore
  // set `lead_steps` further along the predicted motion: p_t = p_n + R_n (sum delta + lead *
  // delta_l). 0: the paper's target.
  double lead_steps = 0.0;
  // With a lead the MPC would drive faster than predicted, and a network that reads its own speed
  // from the frames then predicts faster still. speed_cap_factor f > 0 caps the MPC's forward
  // speed at f x the predicted speed (the predicted path's length over l steps); 0: no cap.
  double speed_cap_factor = 0.0;
  // A network with answer heads (one set of deltas per gesture, NetConfig::answer_heads) drives
  // with none's set until its gesture head gives one other class at least latch_probability in
  // latch_predictions predictions in a row; from then on, to the episode's end, with that
  // class's set (the answer is remembered after the arm is down; no answer is taken back). A
  // latch_probability above 1 never latches: the head the gesture head names drives each step.
  // relatch_predictions n > 0 lets a later answer replace a latched one: another class other
  // than none, sure (latch_probability) in n predictions in a row (0: an answer is final).
  double latch_probability = 0.9;
  int latch_predictions = 2;
  int relatch_predictions = 0;
  // A second way to the first answer, for evidence that is steady but not sure: one class other
  // than none, the gesture head's most likely with at least sustained_probability, in
  // sustained_predictions predictions in a row (0: off, only the latch above latches).
  double sustained_probability = 0.7;
  int sustained_predictions = 0;
  // Answer heads with a latch: plain_until_latched makes the MPC drive the plain crossing (to
  // the final goal, as the MPC baseline does) while no answer has latched, instead of none's set
  // of deltas: the network then only decides whether and how to answer. The speed cap still
  // reads none's predicted speed. false: none's set drives (the network answers none itself).
  bool plain_until_latched = false;
  SensorSafetyConfig safety;
  FaultInjectionConfig inject;
  template <class V>
  void Visit(V& v) {
    v("period", period, "steps between network predictions (0: the network's k)");
    v("handover_radius_m", handover_radius_m, "drive to the final goal within this distance (m)");
    v("max_net_ms", max_net_ms, "discard predictions that take longer than this (ms)");
    v("hold_target_s", hold_target_s,
      "after a failed prediction or a camera fault, drive to the last good target this long (s)");
    v("lead_steps", lead_steps, "target this many steps beyond the prediction's end (last delta)");
    v("speed_cap_factor", speed_cap_factor,
      "cap the MPC's speed at this times the predicted speed (0: no cap)");
    v("latch_probability", latch_probability,
      "answer heads: the gesture head's probability that latches an answer (> 1: never latch)");
    v("latch_predictions", latch_predictions,
      "answer heads: ... in this many predictions in a row");
    v("relatch_predictions", relatch_predictions,
      "answer heads: another answer, sure in this many predictions in a row, replaces a latched "
      "one (0: never)");
    v("sustained_probability", sustained_probability,
      "answer heads: the first answer also latches when one class other than none is the most "
      "likely with at least this probability ...");
    v("sustained_predictions", sustained_predictions,
      "answer heads: ... in this many predictions in a row (0: off)");
    v("plain_until_latched", plain_until_latched,
      "answer heads: until an answer latches, the MPC drives to the goal itself instead of "
      "none's set of deltas");
    v("safety", safety, "sensor checks: slow down and fall back on camera or LiDAR faults");
    v("inject", inject, "injected faults (robustness tests)");
  }
  void Validate() const {
    Require(period >= 0, "period must be >= 0, got {}", period);
    Require(handover_radius_m >= 0, "handover_radius_m must be >= 0");
    Require(max_net_ms > 0, "max_net_ms must be > 0");
    Require(std::isfinite(hold_target_s) && hold_target_s >= 0,
            "hold_target_s must be finite and >= 0, got {}", hold_target_s);
    Require(lead_steps >= 0, "lead_steps must be >= 0, got {}", lead_steps);
    Require(speed_cap_factor >= 0, "speed_cap_factor must be >= 0, got {}", speed_cap_factor);
    Require(std::isfinite(latch_probability) && latch_probability > 0,
            "latch_probability must be finite and > 0, got {}", latch_probability);
    Require(latch_predictions >= 1, "latch_predictions must be >= 1, got {}", latch_predictions);
    Require(relatch_predictions >= 0, "relatch_predictions must be >= 0, got {}",
            relatch_predictions);
    Require(std::isfinite(sustained_probability) && sustained_probability > 0 &&
                sustained_probability <= 1,
            "sustained_probability must be in (0, 1], got {}", sustained_probability);
    Require(sustained_predictions >= 0, "sustained_predictions must be >= 0, got {}",
            sustained_predictions);
    safety.Validate();
    inject.Validate();
  }
};

class Gesture2PathPolicy : public Policy {
 public:
  /// Throws g2p::Error when `net` is null or its shape does not match the observations later.
  /// `robot`: sim.robot of the world it drives in (what its MPC plans for).
  Gesture2PathPolicy(std::unique_ptr<DeltaPredictor> net, const Gesture2PathConfig& config,
                     const mpc::MpcConfig& mpc_config, std::string name = "g2p",
                     const RobotDescription& robot = {});
  std::string name() const override { return name_; }
  void Reset(const Eigen::Vector2d& goal_W, uint64_t seed) override;
  /// Throws g2p::Error when the observation's image or grid size differs from the network's
  /// (a configuration mistake, caught at the first step, never mid-episode).
  Twist Act(const sim::Observation& obs) override;
  const StepRecord& record() const override { return record_; }
  const data::WindowShape& shape() const { return shape_; }
  /// Answer heads: the class whose deltas drive (0, none, until an answer latches); -1 without.
  int answer() const { return answers_ > 0 ? answer_ : -1; }

 private:
  void Push(const sim::Observation& obs);
  // the camera fault among the frames the network would read ("" none), from the newest frame's
  // check (called by Push) and the flags of the ring
  const char* CheckFrame(const sim::Observation& obs, int slot) const;
  // how many of the frames the network reads are bad, and why the newest of them is
  std::pair<int, const char*> CameraFault() const;
  bool PredictTarget(const sim::Observation& obs);
  // answer heads: the deltas of the latched (or the named) class into deltas_
  void PredictAnswer(std::array<float, 2> tau);

  std::unique_ptr<DeltaPredictor> net_;
  Gesture2PathConfig config_;
  data::WindowShape shape_;
  std::string name_;
  MpcDriver driver_;
  Eigen::Vector2d goal_W_ = Eigen::Vector2d::Zero();
  // history ring of the last k observations
  std::vector<std::vector<uint8_t>> rgb_ring_;
  std::vector<std::vector<int8_t>> grid_ring_;
  std::vector<std::vector<float>> input_ring_;  // the channels of shape_.inputs, concatenated
  std::vector<const char*> frame_fault_;  // per slot: why the frame is bad (nullptr: good)
  Rng inject_rng_{0};
  int64_t pushed_ = 0;
  std::vector<const uint8_t*> rgb_ptrs_;
  std::vector<const int8_t*> grid_ptrs_;
  std::vector<const float*> input_ptrs_;
  std::vector<float> deltas_;
  // answer heads: their number (0: none), every head's deltas, the logits, the latch
  int answers_ = 0;
  std::vector<float> answer_deltas_, logits_;
  int answer_ = 0;        // the class that drives (0: none)
  // a class other than none that met a probability threshold in the last predictions, and in
  // how many in a row (class -1, run 0: none did)
  struct Streak {
    int cls = -1;
    int run = 0;
    void Update(int best, bool met) {
      run = met ? (best == cls ? run + 1 : 1) : 0;
      cls = met ? best : -1;
    }
  };
  Streak sure_;    // at latch_probability
  Streak steady_;  // at sustained_probability
  bool plain_until_latched_ = false;  // config's option, where it applies (answer heads, a latch)
  // current intermediate target
  bool has_target_ = false;
  bool failing_ = false;   // a prediction failed (or a camera fault) since the last good one
  double target_t_ = -1;   // s, when target_W_ was predicted (-1: never)
  Eigen::Vector2d target_W_ = Eigen::Vector2d::Zero();
  double predicted_speed_ = 0;  // m/s, the last prediction's path length over its l steps
  int64_t steps_ = 0;
  StepRecord record_;
};

}  // namespace g2p::policy
