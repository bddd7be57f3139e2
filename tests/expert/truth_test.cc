#include "g2p/expert/truth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace g2p::expert {
namespace {

sim::StepInfo InfoAt(double t, double robot_x, double onset = -1.0, bool collision = false) {
  sim::StepInfo info;
  info.t = t;
  info.X_WR = Pose2(robot_x, 0.5, 0.1);
  info.X_WH = Pose2(1.0, -robot_x, 3.0);
  info.gesture_onset_t = onset;
  info.collision = collision;
  return info;
}

// a room box with one round and one box obstacle (only circles reach the judge)
sim::SceneLayout TwoObstacleLayout() {
  sim::SceneLayout layout;
  layout.x_min = -6;
  layout.x_max = 6;
  layout.y_min = -4;
  layout.y_max = 5;
  sim::StaticObstacle pillar;
  pillar.kind = sim::StaticObstacle::Kind::kCircle;
  pillar.centre = {2.0, 3.0};
  pillar.radius = 0.3;
  sim::StaticObstacle table;
  table.kind = sim::StaticObstacle::Kind::kBox;
  table.centre = {-1.0, 1.0};
  table.half_x = table.half_y = 0.5;
  layout.obstacles = {table, pillar};
  return layout;
}

TEST(TruthRecorder, RecordsTracksOnsetAndCollisionsUntilCleared) {
  TruthRecorder truth;
  EXPECT_EQ(truth.size(), 0);
  EXPECT_EQ(truth.gesture_onset_t(), -1.0);
  truth.Add(InfoAt(0.0, -4.0));
  truth.Add(InfoAt(0.1, -3.9, 0.05));
  truth.Add(InfoAt(0.2, -3.8, 0.05, true));
  truth.Add(InfoAt(0.3, -3.7, 0.05));
  ASSERT_EQ(truth.size(), 4);
  EXPECT_EQ(truth.t()[2], 0.2);
  EXPECT_EQ(truth.robot()[3].x, -3.7);
  EXPECT_EQ(truth.person()[1].y, 3.9);
  EXPECT_EQ(truth.gesture_onset_t(), 0.05);
  EXPECT_TRUE(truth.ever_collided()) << "a contact is remembered after it ends";
  truth.Clear();
  EXPECT_EQ(truth.size(), 0);
  EXPECT_FALSE(truth.ever_collided());
  EXPECT_EQ(truth.gesture_onset_t(), -1.0);
  sim::StepInfo earlier = InfoAt(0.0, 0.0);
  earlier.ever_collided = true;  // the world's own flag counts too
  truth.Add(earlier);
  EXPECT_TRUE(truth.ever_collided());
}

TEST(TruthRecorder, JudgeInputCarriesTracksScenarioAndScene) {
  TruthRecorder truth;
  for (int i = 0; i < 5; ++i) truth.Add(InfoAt(0.1 * i, -4.0 + 0.1 * i, i >= 2 ? 0.15 : -1.0));
  sim::Scenario sc;
  sc.gesture = sim::Gesture::kCircle;
  sc.start = Pose2(-4.0, 0.5, 0.0);
  sc.goal = {4.5, -0.5};
  sim::RobotConfig robot;
  robot.length = 0.6;
  robot.width = 0.8;
  const judge::JudgeInput in = truth.JudgeInputFor(sc, TwoObstacleLayout(), robot, 0.3);
  EXPECT_EQ(in.gesture, sim::Gesture::kCircle);
  ASSERT_EQ(in.robot.t.size(), 5u);
  ASSERT_EQ(in.person.X_WH.size(), 5u);
  EXPECT_EQ(in.robot.X_WR[4].x, truth.robot()[4].x);
  EXPECT_EQ(in.person.t, in.robot.t);
  EXPECT_EQ(in.start.x, -4.0);
  EXPECT_EQ(in.goal, Eigen::Vector2d(4.5, -0.5));
  EXPECT_EQ(in.gesture_start_s, 0.15);
  EXPECT_NEAR(in.robot_radius_m, 0.5, 1e-12) << "the disc circumscribing 0.6 x 0.8";
  EXPECT_EQ(in.person_radius_m, 0.3);
  ASSERT_TRUE(in.room.has_value());
  EXPECT_EQ(in.room->x_min, -6);
  EXPECT_EQ(in.room->y_max, 5);
  ASSERT_EQ(in.obstacles.size(), 1u) << "only the round obstacle";
  EXPECT_EQ(in.obstacles[0].center, Eigen::Vector2d(2.0, 3.0));
  EXPECT_EQ(in.obstacles[0].radius, 0.3);

  TruthRecorder no_onset;
  no_onset.Add(InfoAt(0.0, 0.0));
  EXPECT_EQ(no_onset.JudgeInputFor(sc, TwoObstacleLayout(), robot).gesture_start_s, 0.0)
      << "no onset recorded: 0";
}

TEST(SetJudgeScene, ReplacesTheObstaclesOfAnEarlierScene) {
  judge::JudgeInput in;
  in.obstacles = {{{9.0, 9.0}, 1.0}, {{8.0, 8.0}, 1.0}};
  sim::RobotConfig robot;
  robot.length = 0.3;
  robot.width = 0.4;
  SetJudgeScene(TwoObstacleLayout(), robot, 0.2, &in);
  ASSERT_EQ(in.obstacles.size(), 1u);
  EXPECT_EQ(in.obstacles[0].center.x(), 2.0);
  EXPECT_NEAR(in.robot_radius_m, 0.25, 1e-12);
  EXPECT_EQ(in.person_radius_m, 0.2);
}

}  // namespace
}  // namespace g2p::expert
