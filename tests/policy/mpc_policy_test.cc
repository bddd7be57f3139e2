#include <gtest/gtest.h>

#include "g2p/policy/mpc_policy.h"
#include "policy_test_support.h"

namespace g2p::policy {
namespace {

TEST_F(PolicyTest, BaselineReachesTheGoalWithoutCollision) {
  MpcPolicy mpc;
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  const auto log = RunEpisode(*world_, mpc, scenario, 5);
  const auto verdict = judge::Judge(JudgeInputOf(log, *world_));
  EXPECT_TRUE(verdict.goal_reached) << verdict.reason;
  EXPECT_EQ(verdict.collisions, 0);
  EXPECT_FALSE(log.timed_out);
  EXPECT_GT(verdict.min_person_clearance_m, 0.05);  // the MPC keeps a 0.1 m margin
  ExpectCommandsWithinLimits(log, RobotDescription{});
}

// A policy may opt in to the global path (mpc.global_path, off by default): planned on each
// step's egocentric grid (allow_unknown: a LiDAR grid is mostly unknown), the MPC's target its
// carrot. The baseline with it still reaches the goal without a collision.
TEST_F(PolicyTest, BaselineWithTheGlobalPathReachesTheGoal) {
  mpc::MpcConfig config;
  config.global_path.enabled = true;
  config.global_path.allow_unknown = true;
  MpcPolicy mpc(config);
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  const auto log = RunEpisode(*world_, mpc, scenario, 5);
  const auto verdict = judge::Judge(JudgeInputOf(log, *world_));
  EXPECT_TRUE(verdict.goal_reached) << verdict.reason;
  EXPECT_EQ(verdict.collisions, 0);
  EXPECT_FALSE(log.timed_out);
  ExpectCommandsWithinLimits(log, RobotDescription{});
}

// The baseline's nominal speed: the same controller and limits, its forward speed held to the
// cruise speed (the demonstrators'), so it still reaches the goal, only later.
TEST_F(PolicyTest, BaselineCruisesAtItsNominalSpeed) {
  mpc::MpcConfig mpc;
  RobotDescription robot;
  robot.v_max = 1.4;
  MpcPolicy racing(mpc, std::numeric_limits<double>::infinity(), robot);
  MpcPolicy cruising(mpc, 0.35, robot);
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  const auto fast = RunEpisode(*world_, racing, scenario, 5);
  const auto slow = RunEpisode(*world_, cruising, scenario, 5);
  double fast_max = 0, slow_max = 0;
  for (const auto& s : fast.steps) fast_max = std::max(fast_max, s.command.v);
  for (const auto& s : slow.steps) slow_max = std::max(slow_max, s.command.v);
  EXPECT_GT(fast_max, 0.8);
  EXPECT_LE(slow_max, 0.35 + 1e-6);
  EXPECT_GT(slow_max, 0.3);
  const auto fv = judge::Judge(JudgeInputOf(fast, *world_));
  const auto sv = judge::Judge(JudgeInputOf(slow, *world_));
  ASSERT_TRUE(fv.goal_reached && sv.goal_reached) << fv.reason << " / " << sv.reason;
  EXPECT_GT(sv.time_to_goal_s, 2.0 * fv.time_to_goal_s);
}

}  // namespace
}  // namespace g2p::policy
