#pragma once
/// One closed-loop episode: a policy drives the simulated robot from Reset until it reaches the
/// goal (and, for follow, the person has finished walking), times out, or collides (optional).

#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "g2p/core/canvas.h"
#include "g2p/expert/truth.h"
#include "g2p/judge/judge.h"
#include "g2p/policy/policy.h"

namespace g2p::policy {

/// When an episode ends before its time limit: the one stopping rule of evaluations and
/// demonstrations, chosen per use.
struct StopRule {
  enum class AtGoal {
    kNever,         // drive on until the time limit
    kFirstReach,    // the first sample at the goal, also at reset (a demonstration ends there)
    kAfterGesture,  // at the goal once the gesture has played out and the person no longer walks
  };
  AtGoal at_goal = AtGoal::kAfterGesture;
  bool on_collision = false;  // end at the first contact
  /// The study, `run` and the Python Env: at the goal after the gesture, collisions drive on.
  static StopRule Evaluation() { return {}; }
  /// Collection: the first time at the goal, and at any contact (a demo must be clean).
  static StopRule Demonstration() { return {AtGoal::kFirstReach, true}; }
};

/// How an episode ended.
enum class EpisodeEnd { kRunning, kGoal, kCollision, kTimeLimit };

struct EpisodeOptions {
  double max_time_s = 75.0;        // give up after this long
  StopRule stop;                   // when it ends before that
  int frame_stride = 0;            // keep every n-th camera frame (0: none)
  double person_radius_m = 0.25;   // judge's person disc
  /// Sees every step before the world advances: the observation the command answers, the
  /// policy's record (nullptr when the caller gave none) and the truth of the same instant (for
  /// logs such as eval::EpisodeTrace; it must not steer the episode).
  std::function<void(const sim::Observation&, const StepRecord*, const sim::StepInfo&)> on_step;
};

/// A step of the log (what the robot did and what the policy thought).
struct EpisodeStep {
  double t = 0.0;
  Pose2 X_WR;
  Twist command, velocity;
  Eigen::Vector2d target_W = Eigen::Vector2d::Zero();
  bool predicted = false, fallback = false;
  mpc::MpcStatus mpc_status = mpc::MpcStatus::kOk;
  double net_ms = 0.0, mpc_ms = 0.0, cycle_ms = 0.0;
};

struct Prediction {
  double t = 0.0;
  std::vector<Eigen::Vector2d> path_W;  // the predicted positions (p_n + partial sums)
  std::vector<double> answer_probs;     // answer heads: the gesture head's probabilities
};

struct EpisodeLog {
  std::string policy;
  sim::Scenario scenario;
  uint64_t seed = 0;
  std::vector<EpisodeStep> steps;
  std::vector<Prediction> predictions;
  std::vector<std::string> fallback_reasons;  // distinct reasons seen
  expert::TruthRecorder truth;                // privileged tracks (for the judge only)
  std::vector<Image> frames;                  // every frame_stride-th camera frame
  std::vector<double> frame_t;
  double gesture_onset_t = -1.0;
  bool timed_out = false;
  // a policy with answer heads (StepRecord::answer): the answer it latched and when (0 and -1:
  // none latched); -1 for other policies. With relatching (Gesture2PathConfig::
  // relatch_predictions) the last answer latched, and the first one in first_latched_answer.
  int latched_answer = -1;
  double latched_s = -1.0;
  int first_latched_answer = -1;
};

/// One episode step by step: the loop of RunEpisode with the command coming from outside (the
/// Python environment drives it one step per call). Reset the world on construction, record each
/// step, apply the stopping rule of `options`, and hand over the log at the end.
///
///   EpisodeRecorder run(world, scenario, seed, options, "mine");
///   while (!run.done()) run.Step(MyCommand(run.observation()), nullptr);
///   EpisodeLog log = run.Finish();
class EpisodeRecorder {
 public:
  /// Resets `world` to the scenario (g2p::Error on a bad one). `world` must outlive this.
  EpisodeRecorder(sim::World& world, const sim::Scenario& scenario, uint64_t seed,
                  const EpisodeOptions& options, std::string policy_name);
  /// The observation the next command answers.
  const sim::Observation& observation() const { return *obs_; }
  /// Records the step (the command and the policy's `record`, when given), advances the world
  /// and applies the stopping rule. Must not be called once done().
  void Step(const Twist& command, const StepRecord* record);
  /// Ended by the goal, a collision (when stopping on one) or the time limit.
  bool done() const { return end_ != EpisodeEnd::kRunning; }
  EpisodeEnd end() const { return end_; }
  bool timed_out() const { return end_ == EpisodeEnd::kTimeLimit; }
  /// Steps taken so far.
  size_t steps() const { return step_; }
  /// The log so far (without the final pose step that Finish appends).
  const EpisodeLog& log() const { return log_; }
  /// Appends the final pose as a last step with a zero command and returns the log. Call once.
  EpisodeLog Finish();

 private:
  sim::World& world_;
  EpisodeOptions options_;
  EpisodeLog log_;
  const sim::Observation* obs_ = nullptr;
  std::set<std::string> reasons_;
  size_t step_ = 0, max_steps_ = 0;
  bool gesture_free_ = false;
  EpisodeEnd end_ = EpisodeEnd::kRunning;
};

/// Runs one episode. A PrivilegedPolicy also gets ResetWithScenario and Observe(StepInfo).
EpisodeLog RunEpisode(sim::World& world, Policy& policy, const sim::Scenario& scenario,
                      uint64_t seed, const EpisodeOptions& options = {});

/// The judge's view of the episode.
judge::JudgeInput JudgeInputOf(const EpisodeLog& log, const sim::World& world,
                               double person_radius_m = 0.25);

/// The log as JSON (steps, predictions, scenario summary); frames are not included.
nlohmann::ordered_json ToJson(const EpisodeLog& log);

/// Top-down picture: room, obstacles, the person's track, the robot path, predicted waypoints and
/// targets, start and goal (like the paper's Fig. 9 panels). `title` is drawn on top.
void DrawEpisode(Canvas* canvas, const EpisodeLog& log, const sim::SceneLayout& layout,
                 const std::string& title, bool draw_predictions = true);
void WriteEpisodePng(const std::string& path, const EpisodeLog& log, const sim::SceneLayout& layout,
                     const std::string& title);
/// The strip's span around the gesture onset, s: the arm rising, held and lowered (~2.5 s) and the
/// robot's answer.
inline constexpr double kStripFromOnsetS[2] = {-0.5, 4.0};

/// A strip of camera frames (like the paper's Fig. 10), `count` evenly spaced, upscaled: over
/// kStripFromOnsetS around the gesture onset when the log has one (clamped to the episode), else
/// over the whole episode.
Image CameraStrip(const EpisodeLog& log, int count, int scale);

}  // namespace g2p::policy
