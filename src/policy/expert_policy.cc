#include "g2p/policy/expert_policy.h"

#include <chrono>

#include "g2p/core/error.h"

namespace g2p::policy {

ExpertPolicy::ExpertPolicy(const expert::ExpertConfig& config, const RobotDescription& robot)
    : config_(config), robot_(robot) {
  config_.Validate();
}

void ExpertPolicy::Reset(const Eigen::Vector2d&, uint64_t) { op_.reset(); }

void ExpertPolicy::ResetWithScenario(const sim::Scenario& scenario, uint64_t seed) {
  op_ = std::make_unique<expert::Teleoperator>(config_, scenario, seed, robot_);
}

Twist ExpertPolicy::Act(const sim::Observation& obs) {
  Require(op_ != nullptr, "ExpertPolicy::Act before ResetWithScenario (the expert needs the scenario)");
  const auto t0 = std::chrono::steady_clock::now();
  record_.t = obs.t;
  const Twist cmd = op_->Act(obs, info_);
  record_.command = cmd;
  record_.target_W = op_->waypoint_W();
  record_.fallback = false;
  if (const mpc::MpcResult* r = op_->last_mpc()) {
    record_.mpc_status = r->status;
    record_.mpc_ms = r->solver.solve_ms;
    record_.planned_W.resize(r->planned_states.size());
    for (size_t i = 0; i < r->planned_states.size(); ++i)
      record_.planned_W[i] = obs.pose * Eigen::Vector2d(r->planned_states[i].x(), r->planned_states[i].y());
  }
  record_.cycle_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return cmd;
}

}  // namespace g2p::policy
