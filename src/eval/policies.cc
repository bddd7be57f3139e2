#include "g2p/eval/policies.h"

#include "g2p/core/error.h"
#include "g2p/policy/expert_policy.h"
#include "g2p/policy/gesture2path_policy.h"
#include "g2p/policy/mpc_policy.h"

namespace g2p::eval {

const std::vector<PolicyFamily>& PolicyFamilies() {
  static const std::vector<PolicyFamily> families = {
      {"mpc", "MPC", false, false, false},
      {"g2p", "Gesture2Path", true, false, false},
      {"g2p_paper", "G2P (paper loop)", true, false, true},
      {"g2p_all", "G2P multi", true, true, false},
      {"expert", "Expert", false, false, false},
  };
  return families;
}

const PolicyFamily& FindPolicyFamily(const std::string& name) {
  std::string known;
  for (const auto& f : PolicyFamilies()) {
    if (f.name == name) return f;
    known += (known.empty() ? "" : ", ") + f.name;
  }
  Fail("unknown policy '{}' (expected one of {})", name, known);
}

std::string PolicyLabel(const std::string& name) {
  for (const auto& f : PolicyFamilies())
    if (f.name == name) return f.label;
  return name;
}

policy::Gesture2PathConfig PaperLoop(const policy::Gesture2PathConfig& tuned) {
  policy::Gesture2PathConfig c = tuned;
  c.period = 0;  // k of the network
  c.lead_steps = 0;
  c.speed_cap_factor = 0;
  return c;
}

std::string CheckpointFile(const PolicyFamily& family, const ProjectConfig& config) {
  return family.paper_loop ? "best.pt" : config.study.checkpoint;
}

double BaselineCruise(const ProjectConfig& config) {
  if (config.policy.baseline_cruise_mps > 0) return config.policy.baseline_cruise_mps;
  return 0.5 * (config.expert.speed_mps[0] + config.expert.speed_mps[1]);
}

std::unique_ptr<policy::Policy> MakePolicy(const ProjectConfig& config, const std::string& name,
                                           const std::string& checkpoint) {
  const PolicyFamily& family = FindPolicyFamily(name);
  if (name == "mpc")
    return std::make_unique<policy::MpcPolicy>(config.policy.mpc, BaselineCruise(config));
  if (name == "expert") return std::make_unique<policy::ExpertPolicy>(config.expert);
  Require(!checkpoint.empty(), "policy '{}' needs a trained checkpoint (--model FILE.pt)", name);
  const policy::Gesture2PathConfig loop =
      family.paper_loop ? PaperLoop(config.policy.g2p) : config.policy.g2p;
  return std::make_unique<policy::Gesture2PathPolicy>(
      policy::LoadDeltaPredictor(checkpoint, config.policy.net_threads), loop, config.policy.mpc,
      name);
}

}  // namespace g2p::eval
