#include "g2p/policy/mpc_policy.h"

#include <chrono>

#include "g2p/mpc/global_path.h"

namespace g2p::policy {

MpcDriver::MpcDriver(const mpc::MpcConfig& config, const RobotDescription& robot)
    : mpc_(config, robot), planner_(config.global_path.planner()) {}

void MpcDriver::Reset() { mpc_.Reset(); }

Twist MpcDriver::Drive(const sim::Observation& obs, const Eigen::Vector2d& target_W,
                       StepRecord* record, double speed_cap) {
  const auto t0 = std::chrono::steady_clock::now();
  // the grid is egocentric: plan in the robot frame of this step (the pose is the identity)
  field_.Update(obs.occupancy);
  Eigen::Vector2d target_R = obs.pose.InverseTransformPoint(target_W);
  if (mpc_.config().global_path.enabled) target_R = Carrot(obs.occupancy, target_R);
  mpc_.SetSpeedCap(speed_cap);
  const mpc::MpcResult& r = mpc_.Solve(Pose2(), obs.velocity, target_R, field_);
  record->command = r.command;
  record->mpc_status = r.status;
  record->target_W = target_W;
  record->planned_W.resize(r.planned_states.size());
  for (size_t i = 0; i < r.planned_states.size(); ++i)
    record->planned_W[i] = obs.pose * Eigen::Vector2d(r.planned_states[i].x(), r.planned_states[i].y());
  record->mpc_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r.command;
}

Eigen::Vector2d MpcDriver::Carrot(const grid::OccupancyGrid& grid, const Eigen::Vector2d& target_R) {
  const grid::GlobalPath& path = planner_.Plan(grid, field_, Eigen::Vector2d::Zero(), target_R);
  if (!path.ok()) return target_R;
  mpc::PathFollower follower(path.points, mpc_.config().global_path.lookahead);
  return follower.Target(Eigen::Vector2d::Zero());
}

MpcPolicy::MpcPolicy(const mpc::MpcConfig& config, double cruise_mps,
                     const RobotDescription& robot)
    : driver_(config, robot), cruise_mps_(cruise_mps) {}

void MpcPolicy::Reset(const Eigen::Vector2d& goal_W, uint64_t) {
  goal_W_ = goal_W;
  driver_.Reset();
  record_ = StepRecord();
}

Twist MpcPolicy::Act(const sim::Observation& obs) {
  record_.t = obs.t;
  const Twist cmd = driver_.Drive(obs, goal_W_, &record_, cruise_mps_);
  record_.cycle_ms = record_.mpc_ms;
  return cmd;
}

}  // namespace g2p::policy
