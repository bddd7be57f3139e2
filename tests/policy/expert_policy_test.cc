#include <gtest/gtest.h>

#include "g2p/policy/expert_policy.h"
#include "policy_test_support.h"

namespace g2p::policy {
namespace {

TEST_F(PolicyTest, ExpertPassesItsJudgeForEveryGesture) {
  ExpertPolicy expert;
  for (auto g : {sim::Gesture::kLeft, sim::Gesture::kRight, sim::Gesture::kCircle,
                 sim::Gesture::kFollow}) {
    const auto scenario = ScenarioFor(g, 2, 11);
    const auto log = RunEpisode(*world_, expert, scenario, 11);
    const auto verdict = judge::Judge(JudgeInputOf(log, *world_));
    EXPECT_TRUE(verdict.passed) << sim::GestureName(g) << ": " << verdict.reason;
  }
}

}  // namespace
}  // namespace g2p::policy
