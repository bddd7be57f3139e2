#pragma once
/// The whole run config of the project: one YAML file (configs/demo.yaml, configs/paper.yaml)
/// feeds every stage — `collect`, `train`, `run` and `study` — so the stages agree on the room,
/// the sensors, the network and the controller. Each stage reads the sections it needs; the file
/// is parsed strictly as a whole (an unknown key anywhere is an error naming file and line).

#include <cmath>

#include "g2p/collect/collect.h"
#include "g2p/eval/metrics.h"
#include "g2p/model/config.h"
#include "g2p/policy/gesture2path_policy.h"

namespace g2p::eval {

/// The `policy:` section: how the policies run in the closed loop.
struct PolicySection {
  policy::Gesture2PathConfig g2p;
  mpc::MpcConfig mpc;            // the controller of the baseline and of Gesture2Path
  double max_episode_s = 75.0;   // an episode that has not finished by then times out
  int net_threads = 1;           // torch threads of the network at inference
  // The MPC baseline's nominal forward speed (the same controller and limits as Gesture2Path's,
  // capped at this speed as a nav stack's max speed): the demonstrators cruise at
  // expert.speed_mps, so durations differ by path, as the paper explains its Table I.
  // 0: the middle of expert.speed_mps.
  double baseline_cruise_mps = 0.0;
  template <class V>
  void Visit(V& v) {
    v("g2p", g2p, "Gesture2Path planning loop");
    v("mpc", mpc, "the iLQR MPC of the baseline and of Gesture2Path");
    v("max_episode_s", max_episode_s, "episode time limit, s");
    v("net_threads", net_threads, "torch intra-op threads at inference");
    v("baseline_cruise_mps", baseline_cruise_mps,
      "MPC baseline's nominal speed, m/s (0: the demonstrators' mean, expert.speed_mps)");
  }
  void Validate() const {
    Require(std::isfinite(baseline_cruise_mps) && baseline_cruise_mps >= 0,
            "baseline_cruise_mps must be finite and >= 0, got {}", baseline_cruise_mps);
  }
};

/// Trials per gesture for one policy family: a key per studied case (the four gestures and none).
using TrialCounts = GestureCounts;
inline TrialCounts Trials(int circle, int follow, int left, int right, int none = 0) {
  return {GestureCounts::Order::kStudy, "trials",
          {{Gesture::kCircle, circle}, {Gesture::kFollow, follow}, {Gesture::kLeft, left},
           {Gesture::kRight, right}, {Gesture::kNone, none}}};
}

/// The `study:` section (paper section IV-C).
struct StudySection {
  uint64_t seed = 7;         // trial seeds derive from this: the same for every policy (paired)
  int participants = 12;     // evaluation participants, never seen in training (Pool::kEval)
  // trials per gesture of one policy family (the paper: Gesture2Path 10 each; MPC 10 for circle
  // and follow, 5 each for left and right; `none`, a person who does not gesture, is ours)
  TrialCounts g2p_trials = Trials(10, 10, 10, 10, 10);  // per Gesture2Path policy
  TrialCounts mpc_trials = Trials(10, 10, 5, 5, 5);
  TrialCounts expert_trials = Trials(10, 10, 10, 10, 10);
  bool multi = true;         // also evaluate the single multi-gesture policy (runs/all)
  // also run the Gesture2Path networks with the paper's loop (g2p_paper: period k, no lead, no
  // speed cap, best.pt) on the same paired trials as policy.g2p's loop
  bool paper_loop = true;
  int workers = 2;           // processes running trials in parallel
  int strip_frames = 6;      // camera frames in the example strips (Fig. 10)
  // which file of each run folder the Gesture2Path policies load: best.pt (the lowest validation
  // L2, the paper's rule) or last.pt (the last epoch)
  std::string checkpoint = "best.pt";
  // whose looks the trials use: "eval" (held out from training, the study), "hard" (held out and
  // unlike the demonstrators) or "train" (the demonstrators' pool: closed-loop validation, e.g. to
  // choose a checkpoint without the test set)
  std::string pool = "eval";
  // the replay viewer (replay.html): trial 0 of participants 0..replay_participants-1, every
  // policy and gesture (0: no viewer); the viewer and the MCAP logs keep every
  // trace_frame_stride-th camera frame and grid (and every 2nd step's poses)
  int replay_participants = 2;
  int trace_frame_stride = 5;
  sim::Pool Pool() const { return sim::ParsePool(pool); }
  template <class V>
  void Visit(V& v) {
    v("seed", seed, "seed of the trial scenarios (shared by all policies)");
    v("participants", participants, "evaluation participants (held out from training)");
    v("g2p_trials", g2p_trials, "trials per gesture of each Gesture2Path policy");
    v("mpc_trials", mpc_trials, "trials per gesture of the MPC baseline");
    v("expert_trials", expert_trials, "trials per gesture of the expert oracle");
    v("multi", multi, "also evaluate the multi-gesture policy (models/all)");
    v("paper_loop", paper_loop, "also run the networks with the paper's loop (g2p_paper, best.pt)");
    v("workers", workers, "parallel worker processes");
    v("strip_frames", strip_frames, "frames in the example camera strips");
    v("checkpoint", checkpoint, "checkpoint of each run folder the policies load: best.pt or last.pt");
    v("pool", pool, "participants: eval (held out), hard (unlike the demonstrators: "
                    "scenario.participants.hard) or train (the demonstrators' pool)");
    v("replay_participants", replay_participants,
      "participants whose first trials go into replay.html (0: none)");
    v("trace_frame_stride", trace_frame_stride,
      "every n-th camera frame and grid in replay.html and the MCAP logs");
  }
  void Validate() const {
    Require(participants >= 2, "participants must be >= 2 (paired tests), got {}", participants);
    Require(workers >= 1 && workers <= 64, "workers must be in 1..64, got {}", workers);
    Require(checkpoint == "best.pt" || checkpoint == "last.pt",
            "checkpoint must be best.pt or last.pt, got '{}'", checkpoint);
    Require(pool == "eval" || pool == "train" || pool == "hard",
            "pool must be eval, hard or train, got '{}'", pool);
    Require(replay_participants >= 0 && replay_participants <= participants,
            "replay_participants must be in 0..participants ({}), got {}", participants,
            replay_participants);
    Require(trace_frame_stride >= 1 && trace_frame_stride <= 1000,
            "trace_frame_stride must be in 1..1000, got {}", trace_frame_stride);
  }
};

/// The collect stage's sections (sim, scenario, expert, judge, collect) plus the later stages'.
struct ProjectConfig : collect::CollectConfig {
  model::TrainConfig train;
  PolicySection policy;
  StudySection study;
  MetricsConfig metrics;
  template <class V>
  void Visit(V& v) {
    collect::CollectConfig::Visit(v);
    v("train", train, "network and training");
    v("policy", policy, "policies in the closed loop");
    v("study", study, "the paired evaluation");
    v("metrics", metrics, "metric thresholds");
  }
  /// The `collect` stage's view.
  const collect::CollectConfig& Collect() const { return *this; }
};

}  // namespace g2p::eval
