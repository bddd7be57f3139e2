#include "g2p/expert/teleoperator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "g2p/core/rng.h"
#include "g2p/expert/truth.h"

namespace g2p::expert {

namespace {

void CheckRange(const std::array<double, 2>& r, const char* name, double lo_min) {
  Require(std::isfinite(r[0]) && std::isfinite(r[1]) && r[0] <= r[1] && r[0] >= lo_min,
          "{} must be [lo, hi] with {} <= lo <= hi, got [{}, {}]", name, lo_min, r[0], r[1]);
}

double Draw(Rng& rng, const std::array<double, 2>& r) { return rng.Uniform(r[0], r[1] + 1e-12); }

// appends points from the last point of `path` to `p`, every `step` metres
void LineTo(std::vector<Eigen::Vector2d>* path, const Eigen::Vector2d& p, double step) {
  const Eigen::Vector2d a = path->back();
  const int n = std::max(1, int(std::ceil((p - a).norm() / step)));
  for (int i = 1; i <= n; ++i) path->push_back(a + (p - a) * (double(i) / n));
}

// What an answer's path is drawn from: the operator's config and draw, and the goal in the
// person's frame at the reaction (the path itself starts at the robot).
struct PathContext {
  const ExpertConfig& config;
  const OperatorDraw& draw;
  Eigen::Vector2d goal_P;
};

// the pass at lateral offset y (in the person's frame) and on to the goal, starting no closer
// than the robot already is
void Pass(const PathContext& c, double y, std::vector<Eigen::Vector2d>* path_P) {
  const double step = c.config.reference_step_m;
  const double L = std::max(0.3, std::min(c.config.pass_length_m, path_P->back().x() - 0.3));
  LineTo(path_P, {L, y}, step);
  LineTo(path_P, {0.0, y}, step);
  LineTo(path_P, {-c.config.pass_length_m, y}, step);
  LineTo(path_P, c.goal_P, step);
}

// How the operator answers one gesture: its cruise speed, what it does once it has reacted, and
// the path of its answer. One class per gesture, chosen by AnswerFor.
class GestureAnswer {
 public:
  virtual ~GestureAnswer() = default;
  // the cruise speed as a multiple of the operator's own
  virtual double CruiseScale(const ExpertConfig&) const { return 1.0; }
  // the phase after the reaction: kReference drives the path of AddPath
  virtual ExpertPhase Reacted() const { return ExpertPhase::kReference; }
  // appends the answer to *path_P (in the person's frame; it starts at the robot)
  virtual void AddPath(const PathContext& c, std::vector<Eigen::Vector2d>* path_P) const {
    LineTo(path_P, c.goal_P, c.config.reference_step_m);
  }
};

// left / right: pass the person on that side at the operator's clearance
class SidePassAnswer final : public GestureAnswer {
 public:
  explicit SidePassAnswer(double sign) : sign_(sign) {}
  void AddPath(const PathContext& c, std::vector<Eigen::Vector2d>* path_P) const override {
    Pass(c, sign_ * c.draw.clearance_m, path_P);
  }

 private:
  double sign_;  // +1 left, -1 right
};

// circle: to an entry point ahead of the person, a counter-clockwise loop with its centre to the
// robot's left, then the pass on the person's left
class CircleAnswer final : public GestureAnswer {
  double CruiseScale(const ExpertConfig& c) const override { return c.circle_speed_scale; }
  void AddPath(const PathContext& c, std::vector<Eigen::Vector2d>* path_P) const override {
    const double step = c.config.reference_step_m;
    const double r = c.draw.circle_radius_m;
    const double q_x = path_P->front().x();
    const double d = std::max(r + 0.8, std::min(c.draw.circle_distance_m, q_x - 0.6));
    const Eigen::Vector2d E(d, 0.0), C(d, -r);
    LineTo(path_P, E, step);
    const int n = int(std::ceil(2 * std::numbers::pi * r / step));
    for (int i = 1; i <= n; ++i) {
      const double a = std::numbers::pi / 2 + 2 * std::numbers::pi * double(i) / n;
      path_P->push_back(C + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    Pass(c, +c.draw.clearance_m, path_P);
  }
};

// follow: straight on until the person walks, then the follow phases
class FollowAnswer final : public GestureAnswer {
  double CruiseScale(const ExpertConfig& c) const override { return c.follow_cruise_scale; }
  ExpertPhase Reacted() const override { return ExpertPhase::kFollowWait; }
};

// none: nothing to answer, straight on to the goal
class NoAnswer final : public GestureAnswer {
  ExpertPhase Reacted() const override { return ExpertPhase::kApproach; }
};

const GestureAnswer& AnswerFor(sim::Gesture g) {
  static const SidePassAnswer left(+1.0), right(-1.0);
  static const CircleAnswer circle;
  static const FollowAnswer follow;
  static const NoAnswer none;
  switch (g) {
    case sim::Gesture::kLeft: return left;
    case sim::Gesture::kRight: return right;
    case sim::Gesture::kCircle: return circle;
    case sim::Gesture::kFollow: return follow;
    case sim::Gesture::kNone: return none;
  }
  Fail("expert: no answer for gesture {}", static_cast<int>(g));
}

}  // namespace

void ExpertConfig::Validate() const {
  CheckRange(reaction_delay_s, "reaction_delay_s", 0.0);
  CheckRange(speed_mps, "speed_mps", 0.05);
  CheckRange(pass_clearance_m, "pass_clearance_m", 0.3);
  CheckRange(circle_radius_m, "circle_radius_m", 0.3);
  CheckRange(circle_distance_m, "circle_distance_m", 0.5);
  CheckRange(follow_distance_m, "follow_distance_m", 0.5);
  Require(follow_speed_mps > 0 && follow_wait_m > 0 && pass_length_m > 0 && lookahead_m > 0 &&
              reference_step_m > 0,
          "follow_speed_mps, follow_wait_m, pass_length_m, lookahead_m and reference_step_m "
          "must be > 0");
  Require(std::isfinite(bystander_zone_m) && bystander_zone_m > 0 &&
              std::isfinite(bystander_weight) && bystander_weight >= 0,
          "bystander_zone_m must be > 0 and bystander_weight >= 0");
  Require(circle_speed_scale > 0 && follow_cruise_scale > 0,
          "circle_speed_scale and follow_cruise_scale must be > 0");
  Require(follow_lag_s >= 0 && follow_min_lead_m >= 0 && follow_settle_s >= 0,
          "follow_lag_s, follow_min_lead_m and follow_settle_s must be >= 0");
  mpc.Validate();
}

OperatorDraw DrawOperator(const ExpertConfig& c, uint64_t seed) {
  Rng rng = Rng::Stream(seed, "operator");
  OperatorDraw d;
  d.reaction_delay_s = Draw(rng, c.reaction_delay_s);
  d.speed_mps = Draw(rng, c.speed_mps);
  d.clearance_m = Draw(rng, c.pass_clearance_m);
  d.circle_radius_m = Draw(rng, c.circle_radius_m);
  d.circle_distance_m = Draw(rng, c.circle_distance_m);
  d.follow_distance_m = Draw(rng, c.follow_distance_m);
  return d;
}

std::string_view PhaseName(ExpertPhase p) {
  switch (p) {
    case ExpertPhase::kApproach:
      return "approach";
    case ExpertPhase::kReference:
      return "reference";
    case ExpertPhase::kFollowWait:
      return "follow_wait";
    case ExpertPhase::kFollowTrail:
      return "follow_trail";
    case ExpertPhase::kToGoal:
      return "to_goal";
  }
  return "?";
}

Teleoperator::Teleoperator(const ExpertConfig& config, const sim::Scenario& scenario, uint64_t seed,
                           const RobotDescription& robot)
    : config_(config), scenario_(scenario) {
  config_.Validate();
  draw_ = DrawOperator(config_, seed);
  // the operator's cruise speed, and a faster limit for keeping up with a walking person; the
  // operator drives the robot no faster than it can go
  RobotDescription cruise = robot;
  const double scale = AnswerFor(scenario.gesture).CruiseScale(config_);
  cruise.v_max = std::min(robot.v_max, draw_.speed_mps * scale);
  mpc_ = std::make_unique<mpc::MpcController>(config_.mpc, cruise);
  RobotDescription follow = robot;
  follow.v_max = std::min(robot.v_max, config_.follow_speed_mps);
  follow_mpc_ = std::make_unique<mpc::MpcController>(config_.mpc, follow);
  if (!scenario.bystanders.empty()) {
    const mpc::SocialCostConfig social{config_.bystander_weight, config_.bystander_zone_m};
    mpc_->AddTerm(std::make_unique<mpc::SocialCost>(social));
    follow_mpc_->AddTerm(std::make_unique<mpc::SocialCost>(social));
    people_.reserve(size_t(sim::kMaxBystanders));
  }
  reference_.reserve(4096);
  reference_s_.reserve(4096);
  trail_.reserve(4096);
  trail_s_.reserve(4096);
  waypoint_W_ = scenario_.goal;
}

void Teleoperator::BuildReference(const Pose2& X_WR) {
  const Pose2& X_WP = scenario_.person;
  const Eigen::Vector2d q = X_WP.InverseTransformPoint(X_WR.translation());
  const Eigen::Vector2d goal_P = X_WP.InverseTransformPoint(scenario_.goal);
  std::vector<Eigen::Vector2d> path_P = {q};
  AnswerFor(scenario_.gesture).AddPath({config_, draw_, goal_P}, &path_P);
  reference_.clear();
  reference_s_.clear();
  for (const auto& p : path_P) {
    const Eigen::Vector2d w = X_WP.TransformPoint(p);
    reference_s_.push_back(
        reference_.empty() ? 0.0 : reference_s_.back() + (w - reference_.back()).norm());
    reference_.push_back(w);
  }
  progress_s_ = 0.0;
}

Eigen::Vector2d Teleoperator::AlongReference(const Eigen::Vector2d& p_W) {
  // progress: the nearest reference point within a short window ahead (the loop crosses itself,
  // so the search never jumps back or far ahead)
  const size_t n = reference_.size();
  size_t i = size_t(std::lower_bound(reference_s_.begin(), reference_s_.end(), progress_s_) -
                    reference_s_.begin());
  size_t best = std::min(i, n - 1);
  double best_d = (reference_[best] - p_W).norm();
  for (size_t j = best; j < n && reference_s_[j] <= progress_s_ + 2.0; ++j) {
    const double d = (reference_[j] - p_W).norm();
    if (d < best_d) best_d = d, best = j;
  }
  progress_s_ = std::max(progress_s_, reference_s_[best]);
  // the waypoint: look-ahead point along the reference
  const double s = progress_s_ + config_.lookahead_m;
  if (s >= reference_s_.back()) return reference_.back();
  const size_t k =
      size_t(std::lower_bound(reference_s_.begin(), reference_s_.end(), s) - reference_s_.begin());
  return reference_[k];
}

Eigen::Vector2d Teleoperator::FollowWaypoint(const sim::StepInfo& info) {
  // the person's trail, one point every few centimetres
  const Eigen::Vector2d p = info.X_WH.translation();
  if (trail_.empty() || (p - trail_.back()).norm() >= config_.reference_step_m) {
    trail_s_.push_back(trail_.empty() ? 0.0 : trail_s_.back() + (p - trail_.back()).norm());
    trail_.push_back(p);
  }
  // the trail point `follow_distance` behind the person, led by the person's speed times the
  // MPC's lag so that the robot itself ends up about `follow_distance` behind while they walk
  const double speed = info.person_velocity_W.norm();
  const double behind =
      std::max(config_.follow_min_lead_m, draw_.follow_distance_m - speed * config_.follow_lag_s);
  const double s = std::max(0.0, trail_s_.back() - behind);
  const size_t k = size_t(std::lower_bound(trail_s_.begin(), trail_s_.end(), s) - trail_s_.begin());
  return trail_[std::min(k, trail_.size() - 1)];
}

Twist Teleoperator::Act(const sim::Observation& obs, const sim::StepInfo& info) {
  const double t = obs.t;
  const bool reacted =
      info.gesture_onset_t >= 0.0 && t >= info.gesture_onset_t + draw_.reaction_delay_s;
  mpc::MpcController* controller = mpc_.get();
  // phase changes
  if (phase_ == ExpertPhase::kApproach && reacted) {
    phase_ = AnswerFor(scenario_.gesture).Reacted();
    if (phase_ == ExpertPhase::kReference) BuildReference(obs.pose);
  }
  if (phase_ == ExpertPhase::kFollowWait && info.phase == sim::GesturePhase::kWalking)
    phase_ = ExpertPhase::kFollowTrail;
  if (phase_ == ExpertPhase::kFollowTrail && info.phase == sim::GesturePhase::kWalking)
    walked_ = true;
  // after the walk the robot closes up to the person (the end region), then heads for the goal
  if (phase_ == ExpertPhase::kFollowTrail && walked_ && info.phase != sim::GesturePhase::kWalking) {
    if (walk_end_t_ < 0) walk_end_t_ = t;
    const double d = (obs.pose.translation() - info.X_WH.translation()).norm();
    if (d <= draw_.follow_distance_m + 0.2 || t > walk_end_t_ + config_.follow_settle_s)
      phase_ = ExpertPhase::kToGoal;
  }

  // the waypoint of the phase
  switch (phase_) {
    case ExpertPhase::kApproach:
    case ExpertPhase::kToGoal:
      waypoint_W_ = scenario_.goal;
      break;
    case ExpertPhase::kReference:
      waypoint_W_ = AlongReference(obs.pose.translation());
      break;
    case ExpertPhase::kFollowWait: {
      // stop in front of the person while they hold the T
      const Pose2& X_WH = info.X_WH;
      waypoint_W_ = X_WH.TransformPoint({config_.follow_wait_m, 0.0});
      controller = follow_mpc_.get();
      break;
    }
    case ExpertPhase::kFollowTrail:
      waypoint_W_ = FollowWaypoint(info);
      controller = follow_mpc_.get();
      break;
  }

  // track it with the MPC in the robot frame of this step's egocentric grid
  field_.Update(obs.occupancy);
  if (!scenario_.bystanders.empty()) {
    people_.clear();
    const double c = std::cos(obs.pose.theta), s = std::sin(obs.pose.theta);
    for (int i = 0; i < info.num_bystanders; ++i) {
      const sim::BystanderInfo& b = info.bystanders[size_t(i)];
      const Eigen::Vector2d v = b.velocity_W;
      people_.push_back({obs.pose.InverseTransformPoint(b.X_WH.translation()),
                         Eigen::Vector2d(c * v.x() + s * v.y(), -s * v.x() + c * v.y())});
    }
    controller->SetPeople(people_);
  }
  const Eigen::Vector2d wp_R = obs.pose.InverseTransformPoint(waypoint_W_);
  last_ = &controller->Solve(Pose2(), obs.velocity, wp_R, field_);
  return last_->command;
}

// ---- truth ------------------------------------------------------------------------------------

void TruthRecorder::Clear() {
  t_.clear();
  robot_.clear();
  person_.clear();
  bystanders_.clear();
  ever_collided_ = false;
  onset_ = -1.0;
}

void TruthRecorder::Reserve(size_t steps) {
  t_.reserve(steps);
  robot_.reserve(steps);
  person_.reserve(steps);
  for (auto& b : bystanders_) b.reserve(steps);
}

void TruthRecorder::Add(const sim::StepInfo& info) {
  t_.push_back(info.t);
  robot_.push_back(info.X_WR);
  person_.push_back(info.X_WH);
  if (bystanders_.size() != size_t(info.num_bystanders)) {
    // the first sample fixes who is there (a recorder cleared or new)
    bystanders_.assign(size_t(info.num_bystanders), {});
    for (auto& b : bystanders_) b.reserve(robot_.capacity());
  }
  for (int i = 0; i < info.num_bystanders; ++i) bystanders_[size_t(i)].push_back(info.bystanders[size_t(i)].X_WH);
  ever_collided_ = ever_collided_ || info.ever_collided || info.collision;
  if (info.gesture_onset_t >= 0) onset_ = info.gesture_onset_t;
}

judge::JudgeInput TruthRecorder::JudgeInputFor(const sim::Scenario& scenario,
                                               const sim::SceneLayout& layout,
                                               const sim::RobotConfig& robot,
                                               double person_radius_m) const {
  judge::JudgeInput in;
  in.gesture = scenario.gesture;
  in.robot.t = t_;
  in.robot.X_WR = robot_;
  in.person.t = t_;
  in.person.X_WH = person_;
  in.start = scenario.start;
  in.goal = scenario.goal;
  in.gesture_start_s = std::max(0.0, onset_);
  for (const auto& track : bystanders_) in.bystanders.push_back({t_, track});
  SetJudgeScene(layout, robot, person_radius_m, &in);
  return in;
}

void SetJudgeScene(const sim::SceneLayout& layout, const sim::RobotConfig& robot,
                   double person_radius_m, judge::JudgeInput* in) {
  in->robot_radius_m = robot.disc_radius();
  in->person_radius_m = person_radius_m;
  in->room = judge::Box{layout.x_min, layout.y_min, layout.x_max, layout.y_max};
  in->obstacles.clear();
  for (const auto& o : layout.obstacles)
    if (o.kind == sim::StaticObstacle::Kind::kCircle) in->obstacles.push_back({o.centre, o.radius});
}

}  // namespace g2p::expert
