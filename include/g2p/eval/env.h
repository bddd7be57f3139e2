#pragma once
/// The study room as a step-by-step environment (what the Python `gesture2path.Env` wraps):
/// the same World, scenarios, stopping rule (policy::EpisodeRecorder), judge and metrics as the
/// study, with the command coming from the caller one step at a time.
///
///   eval::Env env(config, {.action = eval::ActionMode::kVelocity});
///   env.Reset(Gesture::kLeft, 3, sim::Pool::kEval, 42);
///   while (true) { auto s = env.Step({0.5, 0.0}); if (s.terminated || s.truncated) break; }
///   nlohmann::ordered_json verdict_and_metrics = env.Result();
///
/// Actions: kVelocity takes (v, w) (m/s, rad/s; sim.robot's limits and acceleration apply);
/// kWaypoint takes a world-frame point
/// (x, y) the built-in MPC (policy.mpc, the controller of the baseline and Gesture2Path) drives
/// towards this step, on the current occupancy grid.
///
/// Reward per step (documented, not used by the project's policies): the progress towards the goal
/// (previous minus current centre distance, m) - collision_penalty at every new contact -
/// intrusion_penalty x dt while the clearance to the person is below metrics.personal_m (Hall's
/// personal zone, 1.2 m) + goal_bonus when the episode ends at the goal.
/// terminated: the study's stopping rule ended the episode (at the goal after the gesture has
/// played out, or at a collision when stop_on_collision); truncated: policy.max_episode_s passed.

#include <cstdint>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "g2p/core/canvas.h"
#include "g2p/eval/project_config.h"
#include "g2p/eval/study.h"
#include "g2p/policy/episode.h"
#include "g2p/policy/mpc_policy.h"

namespace g2p::eval {

enum class ActionMode { kVelocity, kWaypoint };
/// "velocity" / "waypoint"; ParseActionMode throws g2p::Error naming both for anything else.
const char* ActionModeName(ActionMode mode);
ActionMode ParseActionMode(const std::string& name);

struct EnvOptions {
  ActionMode action = ActionMode::kVelocity;
  double collision_penalty = 10.0;  // per new contact (rising edge)
  double intrusion_penalty = 1.0;   // per second inside the personal zone
  double goal_bonus = 10.0;         // when the episode ends at the goal
  bool stop_on_collision = false;   // end the episode at the first contact (terminated)
  int frame_stride = 0;             // keep every n-th camera frame in the log (0: none)
  void Validate() const;
};

struct EnvStep {
  double reward = 0.0;
  bool terminated = false;  // the episode ended by the stopping rule
  bool truncated = false;   // the time limit
};

class Env {
 public:
  /// Validates both configs and builds the World (MuJoCo model and renderer). Throws g2p::Error.
  Env(const ProjectConfig& config, const EnvOptions& options = {});
  ~Env();

  /// Starts an episode: MakeScenario(config, gesture, participant, pool, seed) as the study does.
  /// Throws g2p::Error on a bad participant id or scenario.
  const sim::Observation& Reset(Gesture gesture, int participant, sim::Pool pool, uint64_t seed);
  /// Starts an episode on a scenario made by the caller.
  const sim::Observation& Reset(const sim::Scenario& scenario, uint64_t seed);
  /// One 10 Hz step. Throws g2p::Error before Reset, after the episode ended, or on a non-finite
  /// action (World::Step would treat it as a stop; a caller's NaN is a bug worth hearing about).
  EnvStep Step(double a0, double a1);

  const sim::Observation& observation() const;
  const sim::StepInfo& info() const;
  const sim::Scenario& scenario() const;
  uint64_t seed() const { return seed_; }
  bool started() const { return recorder_ != nullptr || log_.has_value(); }
  bool done() const;
  /// Steps taken in this episode.
  int64_t steps() const;
  /// The MPC's record of the last waypoint step (target, planned positions, status).
  const policy::StepRecord& waypoint_record() const { return record_; }

  /// The judge's input, verdict and metrics of the finished episode (as the study measures a
  /// trial). Throws g2p::Error while the episode runs.
  const MeasuredEpisode& Measured() const;
  /// {"verdict": ..., "metrics": ..., "timed_out": ...} of the finished episode.
  nlohmann::ordered_json Result() const;
  /// The episode so far (finished: with the final pose step).
  const policy::EpisodeLog& log() const;
  /// Top-down picture of the episode so far: room, person track, robot path, targets (RGB).
  Image Render(const std::string& title = "") const;

  const ProjectConfig& config() const { return config_; }
  const EnvOptions& options() const { return options_; }
  sim::World& world() { return world_; }
  const sim::World& world() const { return world_; }

 private:
  void Finish();
  ProjectConfig config_;
  EnvOptions options_;
  sim::World world_;
  policy::MpcDriver driver_;
  policy::StepRecord record_;
  std::unique_ptr<policy::EpisodeRecorder> recorder_;
  std::optional<policy::EpisodeLog> log_;  // once finished
  std::optional<MeasuredEpisode> measured_;
  uint64_t seed_ = 0;
  bool was_colliding_ = false;
};

}  // namespace g2p::eval
