#pragma once
/// The baseline (paper section III-A-2): the iLQR MPC driving from the current pose to the goal
/// on the egocentric occupancy grid, with no visual input.

#include <limits>

#include "g2p/grid/distance_field.h"
#include "g2p/grid/global_planner.h"
#include "g2p/policy/policy.h"

namespace g2p::policy {

/// Shared by MpcPolicy and Gesture2PathPolicy: the distance field of the observation's grid and
/// one MPC cycle towards a world point, recorded into `record`.
class MpcDriver {
 public:
  /// An MPC for `robot` (sim.robot of the world the policy drives in).
  explicit MpcDriver(const mpc::MpcConfig& config, const RobotDescription& robot = {});
  void Reset();
  /// Builds the field of obs.occupancy (robot frame) and solves towards target_W. With
  /// mpc.global_path.enabled (off by default) the MPC's target is the carrot on a global path to
  /// target_W planned on this step's grid (the target itself when that finds none, e.g. a target
  /// off the egocentric grid); LiDAR grids are mostly unknown, so such a config sets
  /// global_path.allow_unknown too.
  /// `speed_cap`: forward speed limit for this cycle below the MPC's own (m/s; +inf: none).
  Twist Drive(const sim::Observation& obs, const Eigen::Vector2d& target_W, StepRecord* record,
              double speed_cap = std::numeric_limits<double>::infinity());
  const mpc::MpcController& controller() const { return mpc_; }

 private:
  // the carrot of a global path from the robot (the grid's frame origin) to target_R
  Eigen::Vector2d Carrot(const grid::OccupancyGrid& grid, const Eigen::Vector2d& target_R);

  mpc::MpcController mpc_;
  grid::DistanceField field_;
  grid::GlobalPlanner planner_;
};

class MpcPolicy : public Policy {
 public:
  /// `cruise_mps`: the nominal forward speed (a cap below the MPC's v_max; +inf: none).
  explicit MpcPolicy(const mpc::MpcConfig& config = {},
                     double cruise_mps = std::numeric_limits<double>::infinity(),
                     const RobotDescription& robot = {});
  std::string name() const override { return "mpc"; }
  void Reset(const Eigen::Vector2d& goal_W, uint64_t seed) override;
  Twist Act(const sim::Observation& obs) override;
  const StepRecord& record() const override { return record_; }

 private:
  MpcDriver driver_;
  double cruise_mps_;
  Eigen::Vector2d goal_W_ = Eigen::Vector2d::Zero();
  StepRecord record_;
};

}  // namespace g2p::policy
