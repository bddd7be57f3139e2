#pragma once
/// Collection of demonstrations: the scripted expert drives every planned scenario in the
/// simulator at 10 Hz, the judge checks each run, and the runs that pass become the dataset.
///
///   gesture2path collect --config configs/demo.yaml --out demos.h5 [--shard i/n] [--resume]
///
/// The plan: `collect.counts` episodes per gesture, episode i (gestures in the order left, right,
/// circle, follow, none) with participant i % participants from the training pool. Attempt a of
/// episode i uses seed AttemptSeed(collect.seed, i, a); an attempt that fails
/// its judge (or collides, or times out, or is shorter/longer than the duration bounds) is
/// retried with the next attempt's seed, up to `max_attempts`. The 90/10 split is by trajectory,
/// stratified by gesture, from Rng::Stream(collect.seed, "split"): the same for every shard.
///
/// Nothing is lost: every kept demo is written at once as its own small dataset file
/// `<out>.parts/demo_<i>.h5` (temporary name, then rename); at the end the parts are copied into
/// `<out>` (again under a temporary name) and the parts folder is removed. With --resume an
/// interrupted collection skips the episodes whose part exists (its config must be the same).
/// A finished `<out>` is never written over without --overwrite (and then only when the new
/// file is complete); --resume of a finished `<out>` with the same config says it is complete and
/// runs nothing; another config is refused naming the keys that differ. One process at a time
/// writes an output (OutputLock on `<out>.lock`); a full disk or an I/O error is a g2p::Error
/// naming the file and the cause, with the finished parts kept for --resume.
/// --shard s/n collects every n-th episode (from s) of a seeded permutation of the plan
/// (Rng::Stream(collect.seed, "shard")), so each shard holds a mix of all gestures; the shards
/// together hold the whole plan, and the reader takes the shard files as a list.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <functional>
#include <memory>

#include "g2p/data/dataset.h"
#include "g2p/policy/policy.h"
#include "g2p/expert/teleoperator.h"
#include "g2p/judge/judge.h"
#include "g2p/sim/config.h"
#include "g2p/sim/world.h"

namespace g2p::collect {

using data::Episode;

/// The `collect:` section.
struct CollectOptions {
  uint64_t seed = 1;  // everything of the collection derives from this
  GestureCounts counts{GestureCounts::Order::kCollect, "episodes",
                       {{Gesture::kLeft, 10}, {Gesture::kRight, 10}, {Gesture::kCircle, 10},
                        {Gesture::kFollow, 10}},
                       /*min_total=*/1};
  int participants = 6;          // training-pool demonstrators, cycled over the episodes
  double valid_fraction = 0.1;   // share of each gesture's trajectories in /mask/valid
  int max_attempts = 6;          // attempts per episode before the collection fails
  double max_episode_s = 60.0;   // an attempt that has not reached the goal by then fails
  double min_duration_s = 20.0;  // kept demos last [min, max] (paper: 20-40 s)
  double max_duration_s = 40.0;
  int deflate_level = 4;  // HDF5 gzip level
  int chunk_frames = 4;   // samples per HDF5 chunk
  // Actuation noise injected while demonstrating only (DART, Laskey et al. 2017): std of the
  // Gaussian noise on the achieved v (m/s) and w (rad/s), added in quadrature to sim.robot's own.
  // The operator corrects what the noise does, so the demos also show how to get back from states
  // slightly off the expert's path, the states a learned policy drifts into. 0: clean demos.
  std::array<double, 2> actuation_noise = {0.0, 0.0};
  // Whether the validation demos get the actuation noise too. Off: they are demonstrated with
  // sim.robot's noise only, so validation measures how well the net imitates the expert rather
  // than how well it predicts the injected noise (which no network can).
  bool noise_in_validation = false;
  // DAgger rollouts (ours; off while dagger_checkpoint is ""): a learner (the study family
  // `dagger_policy` with this checkpoint) drives each attempt until a time drawn in
  // `dagger_switch_s` after the gesture onset, then the expert takes over. The expert watches all
  // along (its reaction and reference come at their times), so from the switch on it corrects
  // from wherever the learner brought the robot; the demo's windows start at the switch
  // (Episode::label_start), so every label is the expert's. Kept: no collision, the goal reached,
  // within the duration bounds; the judge's verdict is recorded, not required (the learner's part
  // may already be wrong).
  std::string dagger_checkpoint;
  std::string dagger_policy = "g2p_all";
  std::array<double, 2> dagger_switch_s = {0.0, 3.0};
  template <class V>
  void Visit(V& v) {
    v("seed", seed, "seed of the whole collection");
    v("counts", counts, "episodes per gesture");
    v("participants", participants, "training demonstrators (ids 0..n-1), cycled");
    v("valid_fraction", valid_fraction, "share of each gesture's demos in the validation mask");
    v("max_attempts", max_attempts, "attempts per episode (retries with new seeds)");
    v("max_episode_s", max_episode_s, "time limit of one attempt, s");
    v("min_duration_s", min_duration_s, "shortest demo kept, s");
    v("max_duration_s", max_duration_s, "longest demo kept, s");
    v("deflate_level", deflate_level, "HDF5 gzip level 0-9");
    v("chunk_frames", chunk_frames, "samples per HDF5 chunk");
    v("actuation_noise", actuation_noise,
      "[v m/s, w rad/s] std of extra actuation noise while demonstrating (DART); 0: none");
    v("noise_in_validation", noise_in_validation,
      "also inject actuation_noise into the validation demos (default: training demos only)");
    v("dagger_checkpoint", dagger_checkpoint,
      "DAgger rollouts: the learner's checkpoint (\"\" = expert demonstrations)");
    v("dagger_policy", dagger_policy, "DAgger rollouts: the learner's policy family");
    v("dagger_switch_s", dagger_switch_s,
      "DAgger rollouts: [lo, hi] s after the gesture onset when the expert takes over");
  }
  void Validate() const;
};

/// The whole run config of `gesture2path collect` (configs/demo.yaml, configs/paper.yaml).
struct CollectConfig {
  sim::SimConfig sim;
  sim::ScenarioConfig scenario;
  expert::ExpertConfig expert;
  judge::JudgeConfig judge;
  CollectOptions collect;
  template <class V>
  void Visit(V& v) {
    v("sim", sim, "the simulated room, robot and sensors");
    v("scenario", scenario, "scenario randomization");
    v("expert", expert, "the scripted teleoperator");
    v("judge", judge, "thresholds of the gesture judges");
    v("collect", collect, "what to collect");
  }
};

/// One planned episode.
struct PlannedEpisode {
  int64_t index = 0;
  sim::Gesture gesture = sim::Gesture::kNone;
  int participant = 0;
  std::string split = "train";
};
/// The whole plan (all shards), in episode order.
std::vector<PlannedEpisode> MakePlan(const CollectOptions& options);

/// The scenario seed of attempt `attempt` of episode `episode`: Rng::Stream(collect_seed,
/// "episode", episode * 64 + attempt) for attempts 0..63 (the seeds of every collection so far),
/// the attempt-th draw of Rng::Stream(collect_seed, "episode_attempt", episode) from 64 on, so
/// no two pairs collide whatever collect.max_attempts is (i * 64 + a alone repeats once a > 63).
uint64_t AttemptSeed(uint64_t collect_seed, int64_t episode, int attempt);

/// Why an attempt was not kept (in the order they are checked).
enum class AttemptFailure {
  kNone,
  kTimeout,          // not at the goal within collect.max_episode_s
  kCollisionPerson,  // the run ended in contact with the person
  kCollisionRoom,    // ... with a wall or an obstacle
  kCollisionBystander,  // ... with a bystander (scenario.bystanders)
  kCollision,        // a contact earlier in the run
  kJudge,            // the judge says the gesture was not answered (or no goal)
  kDuration,         // outside [min_duration_s, max_duration_s]
};
/// "timeout", "collision with the person", ... (the keys of CollectSummary::retry_reasons).
const char* AttemptFailureName(AttemptFailure failure);

/// One attempt: the episode recorded, its verdict, and why it was not kept.
struct AttemptResult {
  Episode episode;
  judge::Verdict verdict;
  bool kept = false;
  AttemptFailure failure = AttemptFailure::kNone;
  std::string reason;  // the failure with its numbers ("" when kept)
  int steps = 0;
};

/// Runs one attempt: the expert (policy::ExpertPolicy) in `world` through
/// policy::EpisodeRecorder with StopRule::Demonstration(), recorded sample by sample, judged.
/// With a `learner` (DAgger, CollectOptions::dagger_checkpoint) the learner drives until the
/// switch, the expert after it.
using LearnerFactory = std::function<std::unique_ptr<policy::Policy>()>;
AttemptResult RunAttempt(sim::World& world, const CollectConfig& config,
                         const PlannedEpisode& planned, uint64_t seed,
                         const LearnerFactory& learner = {});

struct CollectRequest {
  std::string out;  // the dataset file
  int shard = 0;    // this process collects episodes with index % num_shards == shard
  int num_shards = 1;
  bool resume = false;      // continue an interrupted collection of the same config
  bool overwrite = false;   // replace a finished dataset at `out` (kept until the new one is
                            // complete) and start over an interrupted collection
  bool progress = true;     // progress bar on stderr
  std::string config_json;  // stored in /data attrs; "" = ToJson(config)
  std::string failed_dir;   // when set, every attempt not kept is written there for inspection
                            // (<failed_dir>/demo_<i>_attempt_<a>.h5)
  // DAgger rollouts (collect.dagger_checkpoint): makes the learner of one attempt (the CLI builds
  // it from the project config's policy section); required when the checkpoint is set
  LearnerFactory learner;
};

struct GestureSummary {
  int demos = 0;
  int retries = 0;
  int64_t samples = 0;
  double min_duration_s = 0.0, max_duration_s = 0.0, mean_duration_s = 0.0;
  double min_clearance_m = 0.0;  // smallest judge clearance to the person over the demos
};

struct CollectSummary {
  std::string out;
  std::map<std::string, GestureSummary> per_gesture;
  int demos = 0, train = 0, valid = 0;
  int retries = 0;                           // failed attempts over all kept episodes
  std::map<std::string, int> retry_reasons;  // "<gesture> <AttemptFailureName>" (this run)
  int resumed = 0;                           // episodes found done from an earlier run
  int64_t samples = 0;
  int64_t bytes = 0;
  double seconds = 0.0;
  int judge_failures_kept = 0;  // kept demos that fail their judge: always 0
  int collisions_kept = 0;      // kept demos with a collision: always 0
  bool already_complete = false;  // --resume found `out` finished with this config: nothing run
  std::string Text() const;     // the printed summary
  nlohmann::ordered_json Json() const;
};

/// Runs (or resumes) a collection. Throws g2p::Error on bad config/arguments, on an episode
/// that fails all its attempts (naming the episode and the last reason), or a file problem.
CollectSummary Collect(const CollectConfig& config, const CollectRequest& request);

/// A top-down figure of all demos in `files`, one panel per gesture: robot paths (colour per
/// demo), start (red), goal (blue), the person at the gesture onset (black) and, for follow,
/// their walks (dashed grey). Throws g2p::Error naming a bad file.
void PlotDemos(const std::vector<std::string>& files, const std::string& png_path);

}  // namespace g2p::collect
