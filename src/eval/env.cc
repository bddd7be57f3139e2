#include "g2p/eval/env.h"

#include <cmath>

#include "g2p/core/error.h"
#include "g2p/sim/figures.h"

namespace g2p::eval {

const char* ActionModeName(ActionMode mode) {
  switch (mode) {
    case ActionMode::kVelocity: return "velocity";
    case ActionMode::kWaypoint: return "waypoint";
  }
  return "?";
}

ActionMode ParseActionMode(const std::string& name) {
  if (name == "velocity") return ActionMode::kVelocity;
  if (name == "waypoint") return ActionMode::kWaypoint;
  Fail("unknown action mode '{}' (expected velocity or waypoint)", name);
}

void EnvOptions::Validate() const {
  for (const double v : {collision_penalty, intrusion_penalty, goal_bonus})
    Require(std::isfinite(v) && v >= 0, "env: penalties and bonus must be finite and >= 0, got {}",
            v);
  Require(frame_stride >= 0, "env: frame_stride must be >= 0, got {}", frame_stride);
}

Env::Env(const ProjectConfig& config, const EnvOptions& options)
    : config_(config),
      options_(options),
      world_(sim::World::Create(config.sim)),
      driver_(config.policy.mpc, config.sim.robot) {
  options_.Validate();
  Require(std::isfinite(config.policy.max_episode_s) && config.policy.max_episode_s > 0,
          "policy.max_episode_s must be finite and > 0, got {}", config.policy.max_episode_s);
}

Env::~Env() = default;

const sim::Observation& Env::Reset(Gesture gesture, int participant, sim::Pool pool,
                                   uint64_t seed) {
  return Reset(sim::MakeScenario(config_.scenario, config_.sim.room, gesture, participant, pool,
                                 seed),
               seed);
}

const sim::Observation& Env::Reset(const sim::Scenario& scenario, uint64_t seed) {
  recorder_.reset();
  log_.reset();
  measured_.reset();
  policy::EpisodeOptions eo;
  eo.max_time_s = config_.policy.max_episode_s;
  eo.stop.on_collision = options_.stop_on_collision;
  eo.frame_stride = options_.frame_stride;
  recorder_ = std::make_unique<policy::EpisodeRecorder>(world_, scenario, seed, eo,
                                                        ActionModeName(options_.action));
  driver_.Reset();
  record_ = policy::StepRecord{};
  seed_ = seed;
  was_colliding_ = world_.info().collision;
  return recorder_->observation();
}

EnvStep Env::Step(double a0, double a1) {
  Require(started(), "env: step() before reset()");
  Require(!done(), "env: step() after the episode ended (terminated or truncated): call reset()");
  const sim::Observation& obs = recorder_->observation();
  Require(std::isfinite(a0) && std::isfinite(a1), "env: the {} action ({}, {}) is not finite",
          ActionModeName(options_.action), a0, a1);
  Twist cmd{a0, a1};
  const policy::StepRecord* record = nullptr;
  if (options_.action == ActionMode::kWaypoint) {
    cmd = driver_.Drive(obs, Eigen::Vector2d(a0, a1), &record_);
    record = &record_;
  }
  const double before = world_.info().goal_distance;
  recorder_->Step(cmd, record);
  const sim::StepInfo& info = world_.info();
  EnvStep out;
  out.reward = before - info.goal_distance;
  if (info.collision && !was_colliding_) out.reward -= options_.collision_penalty;
  was_colliding_ = info.collision;
  if (info.person_clearance < config_.metrics.personal_m)
    out.reward -= options_.intrusion_penalty * world_.config().dt();
  if (recorder_->done()) {
    out.truncated = recorder_->timed_out();
    out.terminated = !out.truncated;
    if (out.terminated && info.at_goal) out.reward += options_.goal_bonus;
    Finish();
  }
  return out;
}

void Env::Finish() {
  log_ = recorder_->Finish();
  recorder_.reset();
  measured_ = MeasureEpisode(*log_, world_, config_);
}

const sim::Observation& Env::observation() const {
  Require(started(), "env: no episode (call reset() first)");
  return world_.observation();
}
const sim::StepInfo& Env::info() const {
  Require(started(), "env: no episode (call reset() first)");
  return world_.info();
}
const sim::Scenario& Env::scenario() const {
  Require(started(), "env: no episode (call reset() first)");
  return world_.scenario();
}

bool Env::done() const { return log_.has_value(); }

int64_t Env::steps() const {
  if (recorder_) return int64_t(recorder_->steps());
  return log_ ? int64_t(log_->steps.size()) - 1 : 0;
}

const MeasuredEpisode& Env::Measured() const {
  Require(measured_.has_value(), "env: the episode has not ended yet (no verdict)");
  return *measured_;
}

nlohmann::ordered_json Env::Result() const {
  const MeasuredEpisode& m = Measured();
  nlohmann::ordered_json j;
  j["verdict"] = judge::ToJson(m.verdict);
  j["metrics"] = ToJson(m.metrics);
  j["timed_out"] = log_->timed_out;
  j["gesture_onset_s"] = m.input.gesture_start_s;
  return j;
}

const policy::EpisodeLog& Env::log() const {
  Require(started(), "env: no episode (call reset() first)");
  return log_ ? *log_ : recorder_->log();
}

Image Env::Render(const std::string& title) const {
  const sim::SceneLayout& layout = world_.layout();
  Canvas c(600, std::max(200, int(600 * (layout.y_max - layout.y_min + 0.6) /
                                   (layout.x_max - layout.x_min + 0.6))));
  c.SetView(layout.x_min - 0.3, layout.y_min - 0.3, layout.x_max + 0.3, layout.y_max + 0.3, 10);
  if (started()) {
    policy::EpisodeLog view = log();
    if (!log_) {  // running: show the robot where it is now
      policy::EpisodeStep now;
      now.t = world_.observation().t;
      now.X_WR = world_.observation().pose;
      view.steps.push_back(now);
    }
    policy::DrawEpisode(&c, view, layout, title);
  }
  return c.ToImage();
}

}  // namespace g2p::eval
