#include "g2p/policy/episode.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "g2p/core/error.h"
#include "g2p/sim/figures.h"

namespace g2p::policy {
EpisodeRecorder::EpisodeRecorder(sim::World& world, const sim::Scenario& scenario, uint64_t seed,
                                 const EpisodeOptions& options, std::string policy_name)
    : world_(world), options_(options) {
  log_.policy = std::move(policy_name);
  log_.scenario = scenario;
  log_.seed = seed;
  const double dt = world.config().dt();
  Require(std::isfinite(options.max_time_s) && options.max_time_s >= 0,
          "episode time limit must be finite and >= 0 s, got {}", options.max_time_s);
  max_steps_ = static_cast<size_t>(std::ceil(options.max_time_s / dt));
  // room for the whole episode up front, up to an hour (a longer limit, such as bench policy's
  // "no limit", grows as it goes)
  const size_t reserve = std::min<size_t>(max_steps_ + 1, static_cast<size_t>(3600.0 / dt) + 1);
  log_.steps.reserve(reserve);
  log_.truth.Reserve(reserve);
  obs_ = &world.Reset(scenario, seed);
  log_.truth.Add(world.info());
  gesture_free_ =
      scenario.gesture == sim::Gesture::kNone && scenario.distractor == sim::Distractor::kNone;
  if (options.stop.at_goal == StopRule::AtGoal::kFirstReach && world.info().at_goal)
    end_ = EpisodeEnd::kGoal;
  else if (max_steps_ == 0)
    end_ = EpisodeEnd::kTimeLimit;
}

void EpisodeRecorder::Step(const Twist& cmd, const StepRecord* r) {
  Require(!done(), "episode: Step after the episode ended (reset first)");
  const sim::Observation& obs = *obs_;
  if (options_.frame_stride > 0 && step_ % options_.frame_stride == 0 && obs.image_size > 0) {
    log_.frames.push_back(sim::CameraImage(obs));
    log_.frame_t.push_back(obs.t);
  }
  EpisodeStep s;
  s.t = obs.t;
  s.X_WR = obs.pose;
  s.command = cmd;
  s.velocity = obs.velocity;
  if (r) {
    s.target_W = r->target_W;
    s.predicted = r->predicted;
    s.fallback = r->fallback;
    s.mpc_status = r->mpc_status;
    s.net_ms = r->net_ms;
    s.mpc_ms = r->mpc_ms;
    s.cycle_ms = r->cycle_ms;
    if (r->predicted && !r->predicted_path_W.empty())
      log_.predictions.push_back({obs.t, r->predicted_path_W, r->answer_probs});
    if (!r->reason.empty()) reasons_.insert(r->reason);
    // the first answer other than none, then any answer that replaced it
    if (r->answer >= 0 && r->answer != log_.latched_answer) {
      log_.latched_answer = r->answer;
      if (r->answer > 0) log_.latched_s = obs.t;
      if (log_.first_latched_answer <= 0) log_.first_latched_answer = r->answer;
    }
  }
  log_.steps.push_back(s);
  if (options_.on_step) options_.on_step(obs, r, world_.info());

  sim::StepInfo info;
  obs_ = &world_.Step(cmd, &info);
  log_.truth.Add(info);
  if (info.gesture_onset_t >= 0) log_.gesture_onset_t = info.gesture_onset_t;
  ++step_;
  if (options_.stop.on_collision && info.collision) {
    end_ = EpisodeEnd::kCollision;
    return;
  }
  switch (options_.stop.at_goal) {
    case StopRule::AtGoal::kNever:
      break;
    case StopRule::AtGoal::kFirstReach:
      if (info.at_goal) end_ = EpisodeEnd::kGoal;
      break;
    case StopRule::AtGoal::kAfterGesture: {
      // at the goal once the gesture has played out (and the person is no longer walking)
      const bool gesture_seen = gesture_free_ || info.gesture_onset_t >= 0;
      if (info.at_goal && gesture_seen && info.phase != sim::GesturePhase::kWalking)
        end_ = EpisodeEnd::kGoal;
      break;
    }
  }
  if (end_ == EpisodeEnd::kRunning && step_ == max_steps_) {
    log_.timed_out = true;
    end_ = EpisodeEnd::kTimeLimit;
  }
}

EpisodeLog EpisodeRecorder::Finish() {
  // the final pose as a last step with a zero command, so paths end where the robot stopped
  EpisodeStep last;
  last.t = obs_->t;
  last.X_WR = obs_->pose;
  last.velocity = obs_->velocity;
  log_.steps.push_back(last);
  log_.fallback_reasons.assign(reasons_.begin(), reasons_.end());
  return std::move(log_);
}

EpisodeLog RunEpisode(sim::World& world, Policy& policy, const sim::Scenario& scenario,
                      uint64_t seed, const EpisodeOptions& options) {
  EpisodeRecorder run(world, scenario, seed, options, policy.name());
  policy.Reset(scenario.goal, seed);
  auto* privileged = dynamic_cast<PrivilegedPolicy*>(&policy);
  if (privileged) privileged->ResetWithScenario(scenario, seed);
  while (!run.done()) {
    if (privileged) privileged->Observe(world.info());
    const Twist cmd = policy.Act(run.observation());
    run.Step(cmd, &policy.record());
  }
  return run.Finish();
}

judge::JudgeInput JudgeInputOf(const EpisodeLog& log, const sim::World& world,
                               double person_radius_m) {
  return log.truth.JudgeInputFor(log.scenario, world.layout(), world.config().robot,
                                 person_radius_m);
}

nlohmann::ordered_json ToJson(const EpisodeLog& log) {
  nlohmann::ordered_json j;
  j["policy"] = log.policy;
  j["seed"] = log.seed;
  j["gesture"] = std::string(sim::GestureName(log.scenario.gesture));
  j["participant"] = log.scenario.participant_id;
  j["pool"] = std::string(sim::PoolName(log.scenario.pool));
  j["start"] = {log.scenario.start.x, log.scenario.start.y, log.scenario.start.theta};
  j["goal"] = {log.scenario.goal.x(), log.scenario.goal.y()};
  j["person"] = {log.scenario.person.x, log.scenario.person.y, log.scenario.person.theta};
  j["gesture_onset_s"] = log.gesture_onset_t;
  j["timed_out"] = log.timed_out;
  j["fallback_reasons"] = log.fallback_reasons;
  if (!log.scenario.bystanders.empty()) {  // only with bystanders: a log without reads as before
    auto& people = j["bystanders"] = nlohmann::ordered_json::array();
    for (const sim::Bystander& b : log.scenario.bystanders)
      people.push_back({{"kind", std::string(sim::BystanderKindName(b.kind))},
                        {"gesture", std::string(sim::GestureName(b.gesture))},
                        {"start", {b.pose.x, b.pose.y, b.pose.theta}}});
  }
  const auto& bystanders = log.truth.bystanders();
  auto& steps = j["steps"] = nlohmann::ordered_json::array();
  const auto& person = log.truth.person();
  for (size_t i = 0; i < log.steps.size(); ++i) {
    const EpisodeStep& s = log.steps[i];
    nlohmann::ordered_json o;
    o["t"] = s.t;
    o["pose"] = {s.X_WR.x, s.X_WR.y, s.X_WR.theta};
    o["cmd"] = {s.command.v, s.command.w};
    o["vel"] = {s.velocity.v, s.velocity.w};
    o["target"] = {s.target_W.x(), s.target_W.y()};
    if (i < person.size()) o["person"] = {person[i].x, person[i].y, person[i].theta};
    if (!bystanders.empty() && i < bystanders.front().size()) {
      auto& at = o["bystanders"] = nlohmann::ordered_json::array();
      for (const auto& track : bystanders) at.push_back({track[i].x, track[i].y, track[i].theta});
    }
    o["predicted"] = s.predicted;
    o["fallback"] = s.fallback;
    o["mpc_status"] = std::string(mpc::ToString(s.mpc_status));
    o["net_ms"] = s.net_ms;
    o["mpc_ms"] = s.mpc_ms;
    steps.push_back(std::move(o));
  }
  auto& preds = j["predictions"] = nlohmann::ordered_json::array();
  for (const auto& p : log.predictions) {
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const auto& q : p.path_W) pts.push_back({q.x(), q.y()});
    preds.push_back({{"t", p.t}, {"path", pts}});
  }
  return j;
}

void DrawEpisode(Canvas* c, const EpisodeLog& log, const sim::SceneLayout& layout,
                 const std::string& title, bool draw_predictions) {
  sim::DrawRoom(c, layout);
  const auto& sc = log.scenario;
  // the person's track (black, dash-dot like the paper's follow plots) and final position
  std::vector<Eigen::Vector2d> person;
  for (const Pose2& p : log.truth.person()) person.push_back(p.translation());
  c->WorldPolyline(person, Color::Rgb(0, 0, 0), 1.5, true);
  c->WorldCircle(sc.person.translation(), 0.25, Color::Rgb(0, 0, 0));
  if (!person.empty()) c->WorldCircleOutline(person.back(), 0.25, Color::Rgb(0, 0, 0), 1.5);
  // the bystanders' tracks (teal) and where they ended
  for (const auto& track : log.truth.bystanders()) {
    std::vector<Eigen::Vector2d> pts;
    for (const Pose2& p : track) pts.push_back(p.translation());
    if (pts.empty()) continue;
    c->WorldPolyline(pts, Color::Rgb(0, 140, 140, 0.7), 1.2);
    c->WorldCircle(pts.back(), 0.25, Color::Rgb(0, 130, 130, 0.8));
  }
  // predicted waypoints (light) and the targets the MPC drove to
  if (draw_predictions) {
    for (const auto& p : log.predictions) c->WorldPolyline(p.path_W, Color::Rgb(255, 150, 40, 0.5), 1.0);
    for (const auto& p : log.predictions)
      if (!p.path_W.empty()) c->WorldCircle(p.path_W.back(), 0.05, Color::Rgb(230, 110, 0));
  }
  // the robot's path
  std::vector<Eigen::Vector2d> path;
  for (const auto& s : log.steps) path.push_back(s.X_WR.translation());
  c->WorldPolyline(path, Color::Rgb(30, 90, 200), 2.5);
  // start (red) and goal (blue), as in the paper's figures
  c->WorldCircle(sc.start.translation(), 0.2, Color::Rgb(220, 40, 40));
  c->WorldCircle(sc.goal, 0.2, Color::Rgb(40, 80, 230));
  c->WorldCircleOutline(sc.goal, sc.goal_radius, Color::Rgb(40, 80, 230), 1.0);
  c->Text(12, 22, title, 15, {}, true);
}

void WriteEpisodePng(const std::string& path, const EpisodeLog& log, const sim::SceneLayout& layout,
                     const std::string& title) {
  Canvas c(900, 700);
  c.SetView(layout.x_min - 0.3, layout.y_min - 0.3, layout.x_max + 0.3, layout.y_max + 0.3, 30);
  DrawEpisode(&c, log, layout, title);
  // legend
  const double y = c.height() - 10;
  c.Line(20, y - 4, 45, y - 4, Color::Rgb(30, 90, 200), 2.5);
  c.Text(50, y, "robot path", 12);
  c.Line(140, y - 4, 165, y - 4, Color::Rgb(255, 150, 40), 1.5);
  c.Text(170, y, "predicted waypoints", 12);
  c.Line(310, y - 4, 335, y - 4, Color::Rgb(0, 0, 0), 1.5);
  c.Text(340, y, "person", 12);
  c.Circle(410, y - 4, 5, Color::Rgb(220, 40, 40));
  c.Text(420, y, "start", 12);
  c.Circle(470, y - 4, 5, Color::Rgb(40, 80, 230));
  c.Text(480, y, "goal", 12);
  c.SavePng(path);
}

Image CameraStrip(const EpisodeLog& log, int count, int scale) {
  if (log.frames.empty() || count <= 0) return {};
  const int n = static_cast<int>(log.frames.size());
  // the frames to spread over: the whole episode, or the interaction around the gesture
  int first = 0, last = n - 1;
  if (log.gesture_onset_t >= 0 && log.frame_t.size() == log.frames.size()) {
    auto at = [&](double t) {
      return int(std::lower_bound(log.frame_t.begin(), log.frame_t.end(), t) - log.frame_t.begin());
    };
    first = std::min(n - 1, at(log.gesture_onset_t + kStripFromOnsetS[0]));
    last = std::max(first, std::min(n - 1, at(log.gesture_onset_t + kStripFromOnsetS[1])));
  }
  std::vector<Image> picked;
  for (int i = 0; i < count; ++i) {
    const int index =
        first + (count == 1 ? 0 : int(std::lround(double(i) * (last - first) / (count - 1))));
    picked.push_back(Upscale(log.frames[size_t(index)], std::max(1, scale)));
  }
  return ContactSheet(picked, count, 4, 255);
}

}  // namespace g2p::policy
