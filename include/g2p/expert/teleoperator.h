#pragma once
/// The scripted teleoperator that demonstrates each gesture's answer (paper section IV-B: an
/// operator drives the robot with a gamepad; here a script with privileged truth does).
///
/// Like a human operator it starts toward the goal, reacts only `reaction_delay_s` after the
/// gesture begins (StepInfo::gesture_onset_t), then follows a gesture-specific reference path,
/// tracked with the MPC (the waypoint is a look-ahead point on the reference; the MPC avoids
/// what the egocentric LiDAR grid shows). References, in the person's body frame P at t = 0
/// (x toward the robot's start, y the person's left; Scenario::person):
/// - left / right: through (+L, +-c), (0, +-c), (-L, +-c) to the goal, c the operator's
///   clearance (centre distance, 1-1.5 m), + for left, - for right;
/// - circle: to E = (d, 0) in front of the person, one counter-clockwise circle of radius r
///   around (d, -r) (entered heading toward the person, turning left), back at E, then the left
///   pass above;
/// - follow: approach to `follow_wait_m` in front of the person during the T-pose (at the
///   following speed), then the person's own trail: the waypoint is the trail point
///   `follow_distance` - speed * `follow_lag_s` behind them (the MPC lags behind its waypoint);
///   when the walk is done it closes up to `follow_distance` (the end region), then to the goal;
/// - none: straight to the goal (the MPC passes the person on its own).
/// Bystanders (Scenario::bystanders) are in the grid like everything else; on top, the operator
/// keeps out of their personal zones: the MPC gets the social term (mpc::SocialCost,
/// `bystander_zone_m`, `bystander_weight`) with their true positions and velocities every step.
/// Operator variation (reaction delay, speed, clearance, circle radius and place, following
/// distance) is drawn per episode from Rng::Stream(seed, "operator").

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string_view>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/core/pose2.h"
#include "g2p/grid/distance_field.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/sim/world.h"

namespace g2p::expert {

/// The `expert:` config section. Ranges [lo, hi] are drawn uniformly per episode.
struct ExpertConfig {
  std::array<double, 2> reaction_delay_s = {0.3, 0.8};  // operator reaction after the onset
  std::array<double, 2> speed_mps = {0.3, 0.4};         // cruise speed limit given to the MPC
  double circle_speed_scale = 1.5;    // the operator drives the longer circle a little faster
  double follow_cruise_scale = 0.75;  // ... and the approach and the way to the goal after a
                                      // follow more slowly (the person sets the pace in between)
  std::array<double, 2> pass_clearance_m = {1.0, 1.5};   // left/right: lateral centre distance
  std::array<double, 2> circle_radius_m = {0.9, 1.1};    // circle radius
  std::array<double, 2> circle_distance_m = {2.0, 2.4};  // circle entry ahead of the person
  std::array<double, 2> follow_distance_m = {1.2, 1.5};  // trail distance behind the person
  double follow_speed_mps = 1.2;   // speed limit while following (the person walks ~1.1 m/s)
  double follow_lag_s = 1.0;       // follow: the waypoint leads by person speed * this
  double follow_min_lead_m = 0.5;  // follow: ... but stays at least this far behind the person
  double follow_settle_s = 3.0;    // follow: after the walk, close up for at most this long
  double follow_wait_m = 1.8;      // follow: stop this far in front of the person before the walk
  double pass_length_m = 1.5;      // left/right: the pass runs from x_P = +L to -L
  double lookahead_m = 1.0;        // waypoint distance ahead of the robot along the reference
  double reference_step_m = 0.05;  // spacing of the sampled reference
  // bystanders: the operator sees them and keeps out of their personal zone (the MPC's social
  // term on their true positions and velocities; added only when the scenario has bystanders)
  double bystander_zone_m = 1.2;       // centre distance
  double bystander_weight = 20.0;      // per m^2 inside the zone
  mpc::MpcConfig mpc;              // the tracking controller (v_max is set per episode)

  template <class V>
  void Visit(V& v) {
    v("reaction_delay_s", reaction_delay_s, "[lo, hi] operator reaction after the onset, s");
    v("speed_mps", speed_mps, "[lo, hi] cruise speed limit, m/s");
    v("circle_speed_scale", circle_speed_scale, "speed factor for the circle gesture");
    v("follow_cruise_scale", follow_cruise_scale, "cruise speed factor for the follow gesture");
    v("pass_clearance_m", pass_clearance_m, "[lo, hi] left/right lateral centre distance, m");
    v("circle_radius_m", circle_radius_m, "[lo, hi] circle radius, m");
    v("circle_distance_m", circle_distance_m, "[lo, hi] circle entry ahead of the person, m");
    v("follow_distance_m", follow_distance_m, "[lo, hi] following distance along the trail, m");
    v("follow_speed_mps", follow_speed_mps, "speed limit while following, m/s");
    v("follow_lag_s", follow_lag_s, "follow: waypoint lead = person speed * this, s");
    v("follow_min_lead_m", follow_min_lead_m, "follow: least waypoint distance behind the person");
    v("follow_settle_s", follow_settle_s, "follow: longest close-up after the walk, s");
    v("follow_wait_m", follow_wait_m, "follow: waiting distance in front of the person, m");
    v("pass_length_m", pass_length_m, "left/right: half length of the pass, m");
    v("lookahead_m", lookahead_m, "waypoint look-ahead along the reference, m");
    v("reference_step_m", reference_step_m, "reference sampling step, m");
    v("bystander_zone_m", bystander_zone_m, "bystanders: personal zone the operator keeps, m");
    v("bystander_weight", bystander_weight, "bystanders: weight of the social term inside it");
    v("mpc", mpc, "the tracking MPC");
  }
  void Validate() const;
};

/// One episode's operator.
struct OperatorDraw {
  double reaction_delay_s = 0.5;
  double speed_mps = 0.5;
  double clearance_m = 1.2;
  double circle_radius_m = 1.0;
  double circle_distance_m = 2.2;
  double follow_distance_m = 1.5;
};
OperatorDraw DrawOperator(const ExpertConfig& config, uint64_t seed);

enum class ExpertPhase { kApproach, kReference, kFollowWait, kFollowTrail, kToGoal };
std::string_view PhaseName(ExpertPhase p);

class Teleoperator {
 public:
  /// The operator of `robot` (its MPCs plan with the robot's limits, capped at the operator's
  /// speeds). Throws g2p::Error on an invalid config.
  Teleoperator(const ExpertConfig& config, const sim::Scenario& scenario, uint64_t seed,
               const RobotDescription& robot = {});

  /// One 10 Hz step: picks the waypoint and tracks it with the MPC on the observation's grid.
  /// Never throws for runtime trouble (a failed MPC solve gives its stop command).
  Twist Act(const sim::Observation& obs, const sim::StepInfo& info);

  ExpertPhase phase() const { return phase_; }
  const OperatorDraw& draw() const { return draw_; }
  const Eigen::Vector2d& waypoint_W() const { return waypoint_W_; }
  /// The reference path (world frame) once it exists.
  const std::vector<Eigen::Vector2d>& reference_W() const { return reference_; }
  const mpc::MpcResult* last_mpc() const { return last_; }

 private:
  void BuildReference(const Pose2& X_WR);
  Eigen::Vector2d AlongReference(const Eigen::Vector2d& p_W);
  Eigen::Vector2d FollowWaypoint(const sim::StepInfo& info);

  ExpertConfig config_;
  sim::Scenario scenario_;
  OperatorDraw draw_;
  std::unique_ptr<mpc::MpcController> mpc_, follow_mpc_;
  grid::DistanceField field_;
  ExpertPhase phase_ = ExpertPhase::kApproach;
  std::vector<Eigen::Vector2d> reference_;
  std::vector<double> reference_s_;
  double progress_s_ = 0.0;
  std::vector<Eigen::Vector2d> trail_;
  std::vector<double> trail_s_;
  bool walked_ = false;
  double walk_end_t_ = -1.0;
  Eigen::Vector2d waypoint_W_ = Eigen::Vector2d::Zero();
  const mpc::MpcResult* last_ = nullptr;
  std::vector<mpc::PersonState> people_;  // the bystanders in the robot frame, this step
};

}  // namespace g2p::expert
