#pragma once
/// The policy families of the study and of `gesture2path run`, in one table: name, report label,
/// which trained model each needs and which checkpoint of its run folder it loads, and the one
/// factory that builds them from the project config.
///
///   mpc        the baseline: the MPC alone, cruising at the demonstrators' speed
///              (policy.baseline_cruise_mps; the paper: "MPC alone")
///   g2p        Gesture2Path with policy.g2p's loop (the project's tuned loop in the demo) and
///              study.checkpoint
///   g2p_paper  the same networks with the paper's loop: a prediction every k steps, the target
///              p_n + sum delta (no lead, no speed cap), the best-validation checkpoint
///   g2p_all    the multi-gesture network (models all/), policy.g2p's loop
///   expert     the scripted teleoperator (privileged, the upper bound)

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "g2p/core/canvas.h"
#include "g2p/eval/project_config.h"
#include "g2p/policy/policy.h"

namespace g2p::eval {

/// Builds a family's policy from the project config and, for trained families, the checkpoint
/// (already checked to exist by the study; MakePolicy checks it is not empty).
using PolicyFactory = std::function<std::unique_ptr<policy::Policy>(const ProjectConfig& config,
                                                                    const std::string& checkpoint)>;

struct PolicyFamily {
  std::string name;   // as in --policies, trial JSON and summary.json
  std::string label;  // in the report's tables and figures
  bool trained = false;       // needs a Gesture2Path checkpoint
  bool multi_model = false;   // one model for every gesture (models all/)
  bool paper_loop = false;    // runs the paper's planning loop instead of policy.g2p
  Color color = Color::Rgb(225, 130, 40);                 // in the report's figures
  TrialCounts StudySection::*trials = &StudySection::g2p_trials;  // its trials per gesture
  PolicyFactory factory;  // what MakePolicy calls
  // registered at run time (RegisterPolicyFamily, e.g. a Python callable): the study runs it in
  // this process (one worker) and its report compares it with the MPC when there is no g2p
  bool registered = false;
};

/// Every family, in report order: mpc, g2p, g2p_paper, g2p_all, expert, then the registered ones.
const std::vector<PolicyFamily>& PolicyFamilies();
/// Adds a family built by `family.factory` (registered; not trained: no checkpoint, no model
/// folder), or
/// replaces a registered one of the same name. Throws g2p::Error when the name is empty, has
/// characters other than [A-Za-z0-9_-], is a built-in family's, or the factory is empty.
void RegisterPolicyFamily(PolicyFamily family);
/// Removes a registered family (no-op when there is none of that name; built-ins stay).
void UnregisterPolicyFamily(const std::string& name);
/// Throws g2p::Error naming the known families when `name` is not one.
const PolicyFamily& FindPolicyFamily(const std::string& name);
/// The label of a family, or the name itself when it is not in the table.
std::string PolicyLabel(const std::string& name);
/// The study's trial counts of a family (study.mpc_trials, .expert_trials or .g2p_trials).
const TrialCounts& TrialsOf(const PolicyFamily& family, const StudySection& study);

/// The paper's planning loop on top of `tuned`: period k, no lead, no speed cap (the other
/// settings, such as the hand-over radius and the late-prediction limit, are kept).
policy::Gesture2PathConfig PaperLoop(const policy::Gesture2PathConfig& tuned);
/// The checkpoint file a trained family loads from its run folder: best.pt for g2p_paper (the
/// paper's rule), study.checkpoint otherwise.
std::string CheckpointFile(const PolicyFamily& family, const ProjectConfig& config);
/// The baseline's cruise speed: policy.baseline_cruise_mps, or when 0 the demonstrators' mean
/// cruise speed (the middle of expert.speed_mps).
double BaselineCruise(const ProjectConfig& config);

/// Builds a family's policy. `checkpoint` is the network file for trained families (ignored
/// otherwise). Throws g2p::Error when a trained family gets no checkpoint or a bad one.
std::unique_ptr<policy::Policy> MakePolicy(const ProjectConfig& config, const std::string& family,
                                           const std::string& checkpoint = "");

}  // namespace g2p::eval
