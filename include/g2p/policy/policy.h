#pragma once
/// Policies in the closed loop (paper section III-A-2, Fig. 2).
///
/// A policy turns the robot's Observation (camera image, egocentric occupancy grid, pose, goal,
/// measured velocity, time) into a velocity command at 10 Hz. Policies read only the Observation:
/// the privileged sim::StepInfo reaches the expert alone, through PrivilegedPolicy, by design.
///
///   MpcPolicy           the baseline: the iLQR MPC from the pose straight to the goal.
///   Gesture2PathPolicy  every `period` steps the network predicts l deltas from the last k
///                       observations; p_t = p_n + R_n sum(delta); the MPC drives to p_t at 10 Hz.
///   ExpertPolicy        the scripted teleoperator (upper bound; sees StepInfo).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "g2p/core/pose2.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/sim/world.h"

namespace g2p::policy {

/// What a policy did in one step (for logs, pictures and timing). Buffers are reused.
struct StepRecord {
  double t = 0.0;
  Twist command;
  mpc::MpcStatus mpc_status = mpc::MpcStatus::kOk;
  Eigen::Vector2d target_W = Eigen::Vector2d::Zero();  // the point the MPC drove towards
  bool predicted = false;      // the network made a new prediction this step
  bool fallback = false;       // the plain MPC to the final goal drove this step
  std::string reason;          // why it fell back ("" when it did not)
  std::vector<Eigen::Vector2d> predicted_path_W;  // p_n + cumulative deltas of the latest prediction
  std::vector<Eigen::Vector2d> planned_W;         // the MPC's planned positions, world frame
  double net_ms = 0.0, mpc_ms = 0.0, cycle_ms = 0.0;
  int answer = -1;  // answer heads: the gesture class whose deltas drive (0 none); -1: no heads
  std::vector<double> answer_probs;  // answer heads: the gesture head's probabilities, one per
                                     // class (none, circle, follow, left, right); else empty
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  /// Starts an episode towards `goal_W`; `seed` seeds any randomness of the policy.
  virtual void Reset(const Eigen::Vector2d& goal_W, uint64_t seed) = 0;
  /// One 10 Hz step. Always returns a finite command inside the MPC's limits.
  virtual Twist Act(const sim::Observation& obs) = 0;
  /// The record of the last Act.
  virtual const StepRecord& record() const = 0;
};

/// A policy that may see the simulator's truth (only the expert implements it). The episode
/// runner calls ResetWithScenario after Reset and Observe before each Act.
class PrivilegedPolicy : public Policy {
 public:
  virtual void ResetWithScenario(const sim::Scenario& scenario, uint64_t seed) = 0;
  virtual void Observe(const sim::StepInfo& info) = 0;
};

}  // namespace g2p::policy
