#include "g2p/eval/policies.h"

#include <algorithm>
#include <cctype>

#include "g2p/core/error.h"
#include "g2p/policy/expert_policy.h"
#include "g2p/policy/gesture2path_policy.h"
#include "g2p/policy/mpc_policy.h"

namespace g2p::eval {

namespace {

std::unique_ptr<policy::Policy> MakeMpc(const ProjectConfig& c, const std::string&) {
  return std::make_unique<policy::MpcPolicy>(c.policy.mpc, BaselineCruise(c), c.sim.robot);
}

std::unique_ptr<policy::Policy> MakeExpert(const ProjectConfig& c, const std::string&) {
  return std::make_unique<policy::ExpertPolicy>(c.expert, c.sim.robot);
}

// Gesture2Path with policy.g2p's loop, or with the paper's loop
PolicyFactory MakeGesture2Path(std::string name, bool paper_loop) {
  return [name, paper_loop](const ProjectConfig& c, const std::string& checkpoint) {
    const policy::Gesture2PathConfig loop = paper_loop ? PaperLoop(c.policy.g2p) : c.policy.g2p;
    return std::make_unique<policy::Gesture2PathPolicy>(
        policy::LoadDeltaPredictor(checkpoint, c.policy.net_threads), loop, c.policy.mpc, name,
        c.sim.robot);
  };
}

// the built-in families, in report order: name, label, trained, multi_model, paper_loop, colour,
// trial counts, factory
std::vector<PolicyFamily>& Families() {
  static std::vector<PolicyFamily> families = {
      {"mpc", "MPC", false, false, false, Color::Rgb(150, 150, 150), &StudySection::mpc_trials,
       MakeMpc},
      {"g2p", "Gesture2Path", true, false, false, Color::Rgb(40, 110, 200),
       &StudySection::g2p_trials, MakeGesture2Path("g2p", false)},
      {"g2p_paper", "G2P (paper loop)", true, false, true, Color::Rgb(130, 185, 235),
       &StudySection::g2p_trials, MakeGesture2Path("g2p_paper", true)},
      {"g2p_all", "G2P multi", true, true, false, Color::Rgb(110, 80, 180),
       &StudySection::g2p_trials, MakeGesture2Path("g2p_all", false)},
      {"expert", "Expert", false, false, false, Color::Rgb(60, 160, 80),
       &StudySection::expert_trials, MakeExpert},
  };
  return families;
}

// the built-in rows come first; registered ones are appended after them
size_t BuiltInCount() {
  static const size_t n = Families().size();
  return n;
}

}  // namespace

const std::vector<PolicyFamily>& PolicyFamilies() { return Families(); }

void RegisterPolicyFamily(PolicyFamily family) {
  Require(!family.name.empty() && family.name.size() <= 64 &&
              std::all_of(family.name.begin(), family.name.end(),
                          [](char c) { return std::isalnum(static_cast<unsigned char>(c)) ||
                                              c == '_' || c == '-'; }),
          "policy name '{}' must be 1-64 characters of [A-Za-z0-9_-]", family.name);
  Require(bool(family.factory), "policy '{}' needs a factory", family.name);
  auto& all = Families();
  for (size_t i = 0; i < BuiltInCount(); ++i)
    Require(all[i].name != family.name, "policy name '{}' is a built-in family's", family.name);
  family.trained = family.multi_model = family.paper_loop = false;
  family.registered = true;
  if (family.label.empty()) family.label = family.name;
  for (auto& f : all)
    if (f.name == family.name) {
      f = std::move(family);
      return;
    }
  all.push_back(std::move(family));
}

void UnregisterPolicyFamily(const std::string& name) {
  auto& all = Families();
  for (size_t i = BuiltInCount(); i < all.size(); ++i)
    if (all[i].name == name) {
      all.erase(all.begin() + std::ptrdiff_t(i));
      return;
    }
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

const TrialCounts& TrialsOf(const PolicyFamily& family, const StudySection& study) {
  return study.*family.trials;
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
  Require(!family.trained || !checkpoint.empty(),
          "policy '{}' needs a trained checkpoint (--model FILE.pt)", name);
  std::unique_ptr<policy::Policy> p = family.factory(config, checkpoint);
  Require(p != nullptr, "policy '{}': its factory returned no policy", name);
  return p;
}

}  // namespace g2p::eval
