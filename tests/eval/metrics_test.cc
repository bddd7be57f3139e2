#include "g2p/eval/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "g2p/core/error.h"

namespace g2p::eval {
namespace {

using judge::Gesture;

// The robot starts at (0, 0) heading +x towards a goal at (10, 0); the person stands at (5, 0)
// facing the robot (theta = pi), so the person's left is the world's -y.
judge::JudgeInput Scene(Gesture g) {
  judge::JudgeInput in;
  in.gesture = g;
  in.start = Pose2(0, 0, 0);
  in.goal = {10, 0};
  in.gesture_start_s = 2.0;
  in.person.t = {0.0, 100.0};
  in.person.X_WH = {Pose2(5, 0, std::numbers::pi), Pose2(5, 0, std::numbers::pi)};
  return in;
}

// a path through waypoints at 0.5 m/s sampled at 10 Hz, heading along the motion
void Drive(judge::JudgeInput* in, const std::vector<Eigen::Vector2d>& waypoints) {
  double time = 0;
  for (size_t k = 0; k + 1 < waypoints.size(); ++k) {
    const Eigen::Vector2d a = waypoints[k], b = waypoints[k + 1];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.05)));
    const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
    for (int i = 0; i < steps; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (double(i) / steps);
      in->robot.t.push_back(time);
      in->robot.X_WR.push_back(Pose2(p, heading));
      time += 0.1;
    }
  }
  in->robot.t.push_back(time);
  in->robot.X_WR.push_back(Pose2(waypoints.back(), in->robot.X_WR.back().theta));
}

TEST(Metrics, LeftPassIsCorrectLegibleAndSafe) {
  auto in = Scene(Gesture::kLeft);
  // swerve to world -y (the person's left) from x = 2, pass at y = -1.5, return
  Drive(&in, {{0, 0}, {2, 0}, {4, -1.5}, {6, -1.5}, {8, 0}, {10, 0}});
  const auto verdict = judge::Judge(in);
  ASSERT_TRUE(verdict.answered) << verdict.reason;
  const auto m = ComputeMetrics(in, verdict, {});
  EXPECT_TRUE(m.correct);
  EXPECT_EQ(m.collisions, 0);
  // centre distance 1.5 m at the pass, minus radii 0.3 + 0.25
  EXPECT_NEAR(m.min_clearance_m, 1.5 - 0.55, 0.05);
  EXPECT_DOUBLE_EQ(m.time_within_045_s, 0.0);
  EXPECT_GT(m.time_within_12_s, 0.0);
  // robot reaches 0.5 m lateral offset 2/3 of the way from x = 2 to x = 4, about t = 5.2 s
  ASSERT_TRUE(std::isfinite(m.legibility_s));
  EXPECT_GT(m.legibility_s, 2.0);
  EXPECT_LT(m.legibility_s, 4.5);
  // departs 0.5 m from the straight line a bit earlier than it commits
  ASSERT_TRUE(std::isfinite(m.response_latency_s));
  EXPECT_LE(m.response_latency_s, m.legibility_s + 1e-9);
  EXPECT_GT(m.path_irregularity_rad, 1.0);
}

TEST(Metrics, WrongSideHasNoLegibility) {
  auto in = Scene(Gesture::kRight);
  Drive(&in, {{0, 0}, {2, 0}, {4, -1.5}, {6, -1.5}, {8, 0}, {10, 0}});
  const auto m = ComputeMetrics(in, judge::Judge(in), {});
  EXPECT_FALSE(m.correct);
  EXPECT_TRUE(std::isnan(m.legibility_s));
}

TEST(Metrics, StraightLineNeverDepartsAndHasNoIrregularity) {
  auto in = Scene(Gesture::kNone);
  in.person.X_WH = {Pose2(5, 3, std::numbers::pi), Pose2(5, 3, std::numbers::pi)};  // aside
  Drive(&in, {{0, 0}, {10, 0}});
  const auto verdict = judge::Judge(in);
  const auto m = ComputeMetrics(in, verdict, {});
  EXPECT_TRUE(std::isnan(m.response_latency_s));
  EXPECT_NEAR(m.path_irregularity_rad, 0.0, 1e-9);
  EXPECT_NEAR(m.path_length_m, 10.0, 1e-6);
  EXPECT_NEAR(m.jerk_rms, 0.0, 1e-6);  // constant speed
  ASSERT_TRUE(verdict.goal_reached);
  EXPECT_NEAR(m.duration_s, verdict.time_to_goal_s, 1e-12);
}

TEST(Metrics, CounterClockwiseLoopCommitsOnceTurnedAQuarter) {
  auto in = Scene(Gesture::kCircle);
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {2.5, 0}};
  // a CCW circle of radius 1 m centred at (2.5, 1), then pass on the person's left (-y)
  for (int i = 1; i <= 36; ++i) {
    const double a = -std::numbers::pi / 2 + 2 * std::numbers::pi * i / 36;
    pts.push_back({2.5 + std::cos(a), 1 + std::sin(a)});
  }
  pts.insert(pts.end(), {{4, -1.5}, {6, -1.5}, {8, 0}, {10, 0}});
  Drive(&in, pts);
  const auto verdict = judge::Judge(in);
  ASSERT_TRUE(verdict.answered) << verdict.reason;
  const auto m = ComputeMetrics(in, verdict, {});
  ASSERT_TRUE(std::isfinite(m.legibility_s));
  // the loop starts at t = 5 s (2.5 m at 0.5 m/s); a quarter turn takes another ~3 s
  EXPECT_GT(m.legibility_s, 2.5);
  EXPECT_LT(m.legibility_s, 7.0);
  EXPECT_GT(m.path_irregularity_rad, 2 * std::numbers::pi * 0.9);
}

TEST(Metrics, NamesAndJson) {
  EpisodeMetrics m;
  m.correct = true;
  m.duration_s = 12.5;
  EXPECT_EQ(MetricValue(m, "correct"), 1.0);
  const auto j = ToJson(m);
  EXPECT_EQ(j["duration_s"].get<double>(), 12.5);
  EXPECT_TRUE(j["legibility_s"].is_null());
  EXPECT_EQ(j.size(), MetricNames().size());
  EXPECT_THROW(MetricValue(m, "nope"), Error);
}

}  // namespace
}  // namespace g2p::eval

namespace g2p::eval {
namespace {

TEST(Metrics, BystandersGetTheirOwnSafetyAndTheirCollisionsCount) {
  auto in = Scene(Gesture::kLeft);
  Drive(&in, {{0, 0}, {2, 0}, {4, -1.5}, {6, -1.5}, {8, 0}, {10, 0}});
  const auto alone_in = in;
  const auto alone = judge::Judge(alone_in);
  ASSERT_TRUE(alone.passed) << alone.reason;
  // one bystander stands on the robot's way back to the goal, one far away in a corner
  judge::PersonTrack on_path{{0.0, 100.0}, {Pose2(8.6, 0.0, 0.0), Pose2(8.6, 0.0, 0.0)}};
  judge::PersonTrack far{{0.0, 100.0}, {Pose2(1.0, 4.0, 0.0), Pose2(1.0, 4.0, 0.0)}};
  in.bystanders = {on_path, far};
  const auto v = judge::Judge(in);
  EXPECT_EQ(v.bystanders, 2);
  EXPECT_EQ(v.bystander_collisions, 1);  // one contact event (a rising edge)
  EXPECT_EQ(v.collisions, 1);
  EXPECT_EQ(v.person_collisions, 0);
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.reason.find("bystanders 1"), std::string::npos) << v.reason;
  EXPECT_LT(v.min_bystander_clearance_m, 0.0);
  const auto m = ComputeMetrics(in, v, {});
  ASSERT_EQ(m.bystanders.size(), 2u);
  EXPECT_LT(m.bystanders[0].min_clearance_m, 0.0);
  EXPECT_EQ(m.bystanders[0].collisions, 1);
  EXPECT_GT(m.bystanders[0].time_within_12_s, m.bystanders[0].time_within_045_s);
  EXPECT_GT(m.bystanders[0].time_within_045_s, 0.0);
  // the far one: centre distance >= ~3.3 m all along, never inside a zone
  EXPECT_GT(m.bystanders[1].min_clearance_m, 2.5);
  EXPECT_EQ(m.bystanders[1].collisions, 0);
  EXPECT_DOUBLE_EQ(m.bystanders[1].time_within_12_s, 0.0);
  // the person's own metrics do not change
  const auto m0 = ComputeMetrics(alone_in, alone, {});
  EXPECT_DOUBLE_EQ(m.min_clearance_m, m0.min_clearance_m);
  EXPECT_DOUBLE_EQ(m.time_within_12_s, m0.time_within_12_s);
  // and the JSON lists them only when there are bystanders
  EXPECT_TRUE(ToJson(m).contains("bystanders"));
  EXPECT_FALSE(ToJson(m0).contains("bystanders"));
  EXPECT_TRUE(judge::ToJson(v).contains("bystander_collisions"));
  EXPECT_FALSE(judge::ToJson(alone).contains("bystander_collisions"));
  // a malformed bystander track is named
  in.bystanders[1].t = {0.0};
  try {
    judge::Judge(in);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bystanders[1]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace g2p::eval
