#pragma once
/// The expert oracle: the scripted teleoperator that made the demonstrations, as a policy (the
/// study's upper bound). It alone sees the simulator's truth.

#include <memory>
#include <optional>

#include "g2p/expert/teleoperator.h"
#include "g2p/policy/policy.h"

namespace g2p::policy {

class ExpertPolicy : public PrivilegedPolicy {
 public:
  /// The operator of `robot` (sim.robot of the world it drives in).
  explicit ExpertPolicy(const expert::ExpertConfig& config = {},
                        const RobotDescription& robot = {});
  std::string name() const override { return "expert"; }
  void Reset(const Eigen::Vector2d& goal_W, uint64_t seed) override;
  void ResetWithScenario(const sim::Scenario& scenario, uint64_t seed) override;
  void Observe(const sim::StepInfo& info) override { info_ = info; }
  /// Throws g2p::Error when called before ResetWithScenario.
  Twist Act(const sim::Observation& obs) override;
  const StepRecord& record() const override { return record_; }
  /// The operator of the current episode (null before ResetWithScenario).
  const expert::Teleoperator* teleoperator() const { return op_.get(); }

 private:
  expert::ExpertConfig config_;
  RobotDescription robot_;
  std::unique_ptr<expert::Teleoperator> op_;
  sim::StepInfo info_;
  StepRecord record_;
};

}  // namespace g2p::policy
