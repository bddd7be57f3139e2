// eval::Env (the step-by-step episode behind the Python Env).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "g2p/core/config.h"
#include "g2p/eval/env.h"
#include "g2p/eval/policies.h"
#include "g2p/policy/mpc_policy.h"
#include "eval_test_support.h"
#include "g2p_test_support.h"

namespace g2p::eval {
namespace {

using test_support::ErrorOf;

TEST(Env, StepsTheSameEpisodeAsRunEpisode) {
  const ProjectConfig c = DemoConfig();
  Env env(c);
  const sim::Scenario sc =
      sim::MakeScenario(c.scenario, c.sim.room, Gesture::kLeft, 2, sim::Pool::kEval, 5);
  // the loop driven from outside, one command per step
  policy::MpcPolicy outside(c.policy.mpc, BaselineCruise(c));
  env.Reset(sc, 5);
  outside.Reset(sc.goal, 5);
  EnvStep s;
  while (!env.done()) {
    const Twist cmd = outside.Act(env.observation());
    s = env.Step(cmd.v, cmd.w);
  }
  const policy::EpisodeLog& stepped = env.log();
  // RunEpisode with the same policy on the same world
  policy::MpcPolicy inside(c.policy.mpc, BaselineCruise(c));
  policy::EpisodeOptions o;
  o.max_time_s = c.policy.max_episode_s;
  const policy::EpisodeLog run = policy::RunEpisode(env.world(), inside, sc, 5, o);
  ASSERT_EQ(stepped.steps.size(), run.steps.size());
  for (size_t i = 0; i < run.steps.size(); ++i) {
    EXPECT_EQ(stepped.steps[i].X_WR.x, run.steps[i].X_WR.x) << i;
    EXPECT_EQ(stepped.steps[i].X_WR.theta, run.steps[i].X_WR.theta) << i;
    EXPECT_EQ(stepped.steps[i].command.v, run.steps[i].command.v) << i;
  }
  EXPECT_TRUE(s.truncated);  // 6 s cannot cross the room
  EXPECT_TRUE(run.timed_out && stepped.timed_out);
  EXPECT_EQ(env.Result()["verdict"]["goal_reached"], false);
}

TEST(Env, RewardIsGoalProgressAwayFromThePerson) {
  Env env(DemoConfig());
  env.Reset(Gesture::kLeft, 0, sim::Pool::kEval, 3);
  const double d0 = env.info().goal_distance;
  const EnvStep s = env.Step(0.6, 0.0);
  ASSERT_GT(env.info().person_clearance, 1.2);
  EXPECT_DOUBLE_EQ(s.reward, d0 - env.info().goal_distance);
  EXPECT_FALSE(s.terminated || s.truncated);
}

TEST(Env, RejectsMisuseWithAMessage) {
  Env env(DemoConfig());
  EXPECT_NE(ErrorOf([&] { env.Step(0, 0); }).find("before reset"), std::string::npos);
  env.Reset(Gesture::kCircle, 1, sim::Pool::kEval, 1);
  EXPECT_NE(ErrorOf([&] { env.Step(std::nan(""), 0); }).find("not finite"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseActionMode("torque"); }).find("velocity or waypoint"),
            std::string::npos);
  EnvOptions bad;
  bad.collision_penalty = -1;
  EXPECT_NE(ErrorOf([&] { Env e(DemoConfig(), bad); }).find(">= 0"), std::string::npos);
}

}  // namespace
}  // namespace g2p::eval
