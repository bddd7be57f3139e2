// The policy families' table, the run-time registry and MakePolicy.
#include "g2p/eval/policies.h"

#include <gtest/gtest.h>

#include <string>

#include "eval_test_support.h"
#include "g2p/policy/mpc_policy.h"
#include "g2p_test_support.h"

namespace g2p::eval {
namespace {

using test_support::ErrorOf;

TEST(PolicyRegistry, RegisteredFamiliesAreBuiltByTheirFactory) {
  PolicyFamily f;
  f.name = "test_stop";
  f.factory = [](const ProjectConfig& c, const std::string&) -> std::unique_ptr<policy::Policy> {
    return std::make_unique<policy::MpcPolicy>(c.policy.mpc, 0.1);
  };
  RegisterPolicyFamily(f);
  EXPECT_EQ(FindPolicyFamily("test_stop").label, "test_stop");
  EXPECT_TRUE(FindPolicyFamily("test_stop").registered);
  EXPECT_FALSE(FindPolicyFamily("mpc").registered);
  EXPECT_EQ(PolicyFamilies().back().name, "test_stop");
  EXPECT_EQ(MakePolicy(DemoConfig(), "test_stop")->name(), "mpc");
  UnregisterPolicyFamily("test_stop");
  EXPECT_NE(ErrorOf([] { FindPolicyFamily("test_stop"); }).find("unknown policy"),
            std::string::npos);
  PolicyFamily builtin = f;
  builtin.name = "mpc";
  EXPECT_NE(ErrorOf([&] { RegisterPolicyFamily(builtin); }).find("built-in"), std::string::npos);
  PolicyFamily spaces = f;
  spaces.name = "my policy";
  EXPECT_NE(ErrorOf([&] { RegisterPolicyFamily(spaces); }).find("[A-Za-z0-9_-]"),
            std::string::npos);
  PolicyFamily none = f;
  none.factory = nullptr;
  EXPECT_NE(ErrorOf([&] { RegisterPolicyFamily(none); }).find("factory"), std::string::npos);
}

TEST(PolicyFamilies, BuiltInsInReportOrderWithTheirTrialsAndCheckpoints) {
  std::vector<std::string> names;
  for (const auto& f : PolicyFamilies())
    if (!f.registered) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"mpc", "g2p", "g2p_paper", "g2p_all", "expert"}));
  EXPECT_FALSE(FindPolicyFamily("mpc").trained);
  EXPECT_TRUE(FindPolicyFamily("g2p").trained);
  EXPECT_TRUE(FindPolicyFamily("g2p_all").multi_model);
  EXPECT_TRUE(FindPolicyFamily("g2p_paper").paper_loop);
  EXPECT_EQ(PolicyLabel("mpc"), "MPC");
  EXPECT_EQ(PolicyLabel("g2p"), "Gesture2Path");
  EXPECT_EQ(PolicyLabel("nobody"), "nobody") << "unknown names label themselves";

  StudySection study;
  study.g2p_trials = Trials(1, 2, 3, 4);
  study.mpc_trials = Trials(5, 6, 7, 8);
  study.expert_trials = Trials(9, 9, 9, 9);
  EXPECT_EQ(&TrialsOf(FindPolicyFamily("mpc"), study), &study.mpc_trials);
  EXPECT_EQ(&TrialsOf(FindPolicyFamily("expert"), study), &study.expert_trials);
  EXPECT_EQ(&TrialsOf(FindPolicyFamily("g2p_paper"), study), &study.g2p_trials);

  ProjectConfig config;
  config.study.checkpoint = "last.pt";
  EXPECT_EQ(CheckpointFile(FindPolicyFamily("g2p"), config), "last.pt");
  EXPECT_EQ(CheckpointFile(FindPolicyFamily("g2p_paper"), config), "best.pt")
      << "the paper's rule: the best validation checkpoint";
}

TEST(PolicyFamilies, UnknownNameListsTheKnownOnes) {
  const std::string e = ErrorOf([] { FindPolicyFamily("g2p2"); });
  EXPECT_NE(e.find("unknown policy 'g2p2'"), std::string::npos) << e;
  EXPECT_NE(e.find("mpc, g2p, g2p_paper, g2p_all, expert"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([] { MakePolicy(ProjectConfig{}, "g2p2"); }).find("unknown policy"),
            std::string::npos);
}

TEST(PolicyFamilies, ReRegisteringReplacesAndBuiltInsStay) {
  PolicyFamily f;
  f.name = "test_twice";
  f.label = "first";
  f.trained = true;  // ignored: a registered family needs no checkpoint
  f.factory = [](const ProjectConfig& c, const std::string&) -> std::unique_ptr<policy::Policy> {
    return std::make_unique<policy::MpcPolicy>(c.policy.mpc);
  };
  const size_t before = PolicyFamilies().size();
  RegisterPolicyFamily(f);
  f.label = "second";
  RegisterPolicyFamily(f);
  EXPECT_EQ(PolicyFamilies().size(), before + 1);
  EXPECT_EQ(PolicyLabel("test_twice"), "second");
  EXPECT_FALSE(FindPolicyFamily("test_twice").trained);
  EXPECT_EQ(MakePolicy(ProjectConfig{}, "test_twice")->name(), "mpc");
  UnregisterPolicyFamily("test_twice");
  UnregisterPolicyFamily("mpc");  // a no-op for built-ins
  EXPECT_EQ(PolicyFamilies().size(), before);
  EXPECT_EQ(FindPolicyFamily("mpc").name, "mpc");
}

TEST(MakePolicy, TrainedFamiliesNeedACheckpointOthersAreBuilt) {
  const ProjectConfig config;
  EXPECT_NE(ErrorOf([&] { MakePolicy(config, "g2p"); }).find("needs a trained checkpoint"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { MakePolicy(config, "g2p_all", ""); }).find("'g2p_all'"),
            std::string::npos);
  EXPECT_EQ(MakePolicy(config, "mpc")->name(), "mpc");
  EXPECT_EQ(MakePolicy(config, "expert")->name(), "expert");
}

TEST(PaperLoop, KeepsTheTunedSettingsButThePlanningLoop) {
  policy::Gesture2PathConfig tuned;
  tuned.period = 3;
  tuned.lead_steps = 2.5;
  tuned.speed_cap_factor = 1.2;
  tuned.handover_radius_m = 1.7;
  tuned.max_net_ms = 55;
  const policy::Gesture2PathConfig paper = PaperLoop(tuned);
  EXPECT_EQ(paper.period, 0) << "every k steps";
  EXPECT_EQ(paper.lead_steps, 0.0);
  EXPECT_EQ(paper.speed_cap_factor, 0.0);
  EXPECT_EQ(paper.handover_radius_m, 1.7);
  EXPECT_EQ(paper.max_net_ms, 55);
}

TEST(BaselineCruise, ConfiguredSpeedOrTheDemonstratorsMean) {
  ProjectConfig config;
  config.expert.speed_mps = {0.3, 0.5};
  config.policy.baseline_cruise_mps = 0;
  EXPECT_DOUBLE_EQ(BaselineCruise(config), 0.4);
  config.policy.baseline_cruise_mps = 0.65;
  EXPECT_DOUBLE_EQ(BaselineCruise(config), 0.65);
}

}  // namespace
}  // namespace g2p::eval
