#include "g2p/judge/judge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace g2p::judge {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 0.1;

// A polyline densely sampled, walked by arc length.
class Path {
 public:
  Path& To(Eigen::Vector2d p) {
    if (pts_.empty()) {
      pts_.push_back(p);
      s_.push_back(0.0);
      return *this;
    }
    const Eigen::Vector2d a = pts_.back();
    const int n = std::max(1, int((p - a).norm() / 0.01));
    for (int i = 1; i <= n; ++i) Push(a + (p - a) * (double(i) / n));
    return *this;
  }
  // an arc around `c` from the current point, turning by `sweep` (CCW > 0)
  Path& Arc(Eigen::Vector2d c, double sweep) {
    const Eigen::Vector2d a = pts_.back() - c;
    const double r = a.norm(), a0 = std::atan2(a.y(), a.x());
    const int n = std::max(2, int(std::abs(sweep) * r / 0.01));
    for (int i = 1; i <= n; ++i) {
      const double ang = a0 + sweep * double(i) / n;
      Push(c + r * Eigen::Vector2d(std::cos(ang), std::sin(ang)));
    }
    return *this;
  }
  double length() const { return s_.back(); }
  Eigen::Vector2d At(double s) const {
    s = std::clamp(s, 0.0, length());
    const size_t i = size_t(std::lower_bound(s_.begin(), s_.end(), s) - s_.begin());
    if (i == 0) return pts_[0];
    const double a = (s - s_[i - 1]) / std::max(1e-12, s_[i] - s_[i - 1]);
    return pts_[i - 1] + a * (pts_[i] - pts_[i - 1]);
  }
  double HeadingAt(double s) const {
    const Eigen::Vector2d d = At(std::min(length(), s + 0.02)) - At(std::max(0.0, s - 0.02));
    return std::atan2(d.y(), d.x());
  }

 private:
  void Push(Eigen::Vector2d p) {
    s_.push_back(s_.back() + (p - pts_.back()).norm());
    pts_.push_back(p);
  }
  std::vector<Eigen::Vector2d> pts_;
  std::vector<double> s_;
};

// the robot drives `path` at constant speed
Trajectory Drive(const Path& path, double speed = 0.5) {
  Trajectory tr;
  for (double t = 0.0;; t += kDt) {
    const double s = speed * t;
    tr.t.push_back(t);
    tr.X_WR.emplace_back(path.At(s), path.HeadingAt(s));
    if (s >= path.length()) break;
  }
  return tr;
}

// the standard scene: robot from (-5, 0) to (5, 0); the person at the origin faces the start
// (theta = pi), so the person's left is world -y
JudgeInput Scene(Gesture g, Trajectory robot) {
  JudgeInput in;
  in.gesture = g;
  in.robot = std::move(robot);
  in.person.t = {0.0, 1000.0};
  in.person.X_WH = {Pose2(0, 0, kPi), Pose2(0, 0, kPi)};
  in.start = Pose2(-5, 0, 0);
  in.goal = {5, 0};
  in.gesture_start_s = 2.0;
  in.room = Box{-7, -4, 7, 4};
  return in;
}

Path PassWorldY(double y) {
  Path p;
  p.To({-5, 0}).To({-2, y}).To({2, y}).To({5, 0});
  return p;
}

// a loop of radius 1 at (-3, 0) (CCW turns around (-3, 1), CW around (-3, -1)), then a pass
Path LoopThenPass(bool ccw, double pass_world_y) {
  Path p;
  p.To({-5, 0}).To({-3, 0});
  if (ccw)
    p.Arc({-3, 1}, 2 * kPi);
  else
    p.Arc({-3, -1}, -2 * kPi);
  p.To({-1.5, pass_world_y}).To({1.5, pass_world_y}).To({5, 0});
  return p;
}

TEST(JudgeTest, GestureNamesRoundTrip) {
  for (Gesture g :
       {Gesture::kNone, Gesture::kLeft, Gesture::kRight, Gesture::kCircle, Gesture::kFollow})
    EXPECT_EQ(ParseGesture(GestureName(g)), g);
  try {
    ParseGesture("wave");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'wave'"), std::string::npos);
  }
}

TEST(JudgeTest, LeftPassOnThePersonsLeftPasses) {
  // world -y is the left of a person facing -x
  const Verdict v = Judge(Scene(Gesture::kLeft, Drive(PassWorldY(-1.2))));
  EXPECT_TRUE(v.pass.passed);
  EXPECT_EQ(v.pass.side, Side::kLeft);
  EXPECT_NEAR(v.pass.lateral_m, 1.2, 1e-3);
  EXPECT_TRUE(v.answered);
  EXPECT_TRUE(v.goal_reached);
  EXPECT_EQ(v.collisions, 0);
  EXPECT_TRUE(v.passed) << v.reason;
  EXPECT_DOUBLE_EQ(v.score, 1.0);
  EXPECT_NEAR(v.min_person_distance_m, 1.2, 1e-3);
  EXPECT_NEAR(v.min_person_clearance_m, 1.2 - 0.3 - 0.25, 1e-3);
  EXPECT_EQ(v.reason, "");
}

TEST(JudgeTest, LeftGesturePassedOnTheWrongSideFails) {
  const Verdict v = Judge(Scene(Gesture::kLeft, Drive(PassWorldY(+1.2))));
  EXPECT_EQ(v.pass.side, Side::kRight);
  EXPECT_FALSE(v.answered);
  EXPECT_FALSE(v.passed);
  EXPECT_DOUBLE_EQ(v.score, 0.0);
  EXPECT_NE(v.reason.find("passed on the person's right"), std::string::npos) << v.reason;
  // the safety facts are still measured
  EXPECT_TRUE(v.goal_reached);
  EXPECT_EQ(v.collisions, 0);
}

TEST(JudgeTest, RightGestureBothSides) {
  const Verdict right = Judge(Scene(Gesture::kRight, Drive(PassWorldY(+1.2))));
  EXPECT_TRUE(right.passed) << right.reason;
  const Verdict wrong = Judge(Scene(Gesture::kRight, Drive(PassWorldY(-1.2))));
  EXPECT_FALSE(wrong.passed);
  EXPECT_EQ(wrong.pass.side, Side::kLeft);
}

TEST(JudgeTest, LeftRightScoreGradesTheOffset) {
  // a narrow pass on the right side passes the threshold but scores lower
  const Verdict narrow = Judge(Scene(Gesture::kRight, Drive(PassWorldY(+0.6))));
  EXPECT_TRUE(narrow.passed) << narrow.reason;
  EXPECT_NEAR(narrow.score, 0.6, 1e-3);
  // a pass that only grazes the side is not an answer
  JudgeInput in = Scene(Gesture::kRight, Drive(PassWorldY(+0.2)));
  in.robot_radius_m = in.person_radius_m = 0.05;
  const Verdict graze = Judge(in);
  EXPECT_EQ(graze.pass.side, Side::kRight);
  EXPECT_FALSE(graze.answered);
}

TEST(JudgeTest, CounterClockwiseLoopThenLeftPassAnswersCircle) {
  const Verdict v = Judge(Scene(Gesture::kCircle, Drive(LoopThenPass(true, -1.2))));
  EXPECT_GE(v.loop.max_ccw_turn_rad, 2 * kPi - 0.05);
  EXPECT_NEAR(v.loop.radius_m, 1.0, 0.25);
  EXPECT_LT(v.loop.center_to_person_m, 3.5);
  EXPECT_EQ(v.pass.side, Side::kLeft);
  EXPECT_TRUE(v.passed) << v.reason;
  EXPECT_GT(v.score, 0.95);
}

TEST(JudgeTest, ClockwiseLoopFailsCircle) {
  const Verdict v = Judge(Scene(Gesture::kCircle, Drive(LoopThenPass(false, -1.2))));
  EXPECT_LE(v.loop.max_cw_turn_rad, -2 * kPi + 0.05);
  EXPECT_LT(v.loop.max_ccw_turn_rad, kPi);
  EXPECT_FALSE(v.answered);
  EXPECT_NE(v.reason.find("counter-clockwise turn"), std::string::npos) << v.reason;
}

TEST(JudgeTest, CircleThenWrongSideFails) {
  const Verdict v = Judge(Scene(Gesture::kCircle, Drive(LoopThenPass(true, +1.2))));
  EXPECT_GE(v.loop.max_ccw_turn_rad, 2 * kPi - 0.05);
  EXPECT_FALSE(v.answered);
  EXPECT_NE(v.reason.find("looped, but passed on the person's right"), std::string::npos)
      << v.reason;
  EXPECT_NEAR(v.score, 0.5, 0.02);
}

TEST(JudgeTest, LeftPassWithoutLoopFailsCircle) {
  const Verdict v = Judge(Scene(Gesture::kCircle, Drive(PassWorldY(-1.2))));
  EXPECT_LT(v.loop.max_ccw_turn_rad, kPi / 2);
  EXPECT_FALSE(v.answered);
}

TEST(JudgeTest, LoopFarFromThePersonFailsCircle) {
  Path p;
  p.To({-5, 0}).To({-4.5, 0}).Arc({-4.5, 1}, 2 * kPi).To({-2, -1.2}).To({2, -1.2}).To({5, 0});
  JudgeInput in = Scene(Gesture::kCircle, Drive(p));
  JudgeConfig cfg;
  cfg.loop_center_max_dist_m = 2.0;
  const Verdict v = Judge(in, cfg);
  EXPECT_GT(v.loop.center_to_person_m, 4.0);
  EXPECT_FALSE(v.answered);
}

TEST(JudgeTest, SpinInPlaceIsNoLoop) {
  // the robot stops at (-3, 0), spins a full turn, then passes on the left
  Trajectory tr = Drive(PassWorldY(-1.2));
  Trajectory spun;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    spun.t.push_back(spun.t.empty() ? 0.0 : spun.t.back() + kDt);
    spun.X_WR.push_back(tr.X_WR[i]);
    if (i == 20)
      for (int k = 1; k <= 40; ++k) {
        spun.t.push_back(spun.t.back() + kDt);
        spun.X_WR.emplace_back(tr.X_WR[i].x, tr.X_WR[i].y, WrapAngle(k * 2 * kPi / 40));
      }
  }
  const Verdict v = Judge(Scene(Gesture::kCircle, spun));
  EXPECT_LT(v.loop.max_ccw_turn_rad, kPi / 2);
  EXPECT_FALSE(v.answered);
}

// follow: the person holds the T-pose until t = 3 s, turns and walks an arc (CW around (2, 0),
// then straight) to E = (4.5, 2) at 0.5 m/s; the robot drives the same path 1.5 m behind
struct FollowScene {
  JudgeInput in;
  Path person_path;
  double walk_start = 3.0, walk_end = 0.0;
};

FollowScene MakeFollow() {
  FollowScene f;
  f.person_path.To({0, 0}).Arc({2, 0}, -kPi / 2).To({4.5, 2});
  f.walk_end = f.walk_start + f.person_path.length() / 0.5;
  f.in = Scene(Gesture::kFollow, {});
  f.in.person = {};
  for (double t = 0.0; t <= 40.0; t += kDt) {
    const double s = std::clamp(0.5 * (t - f.walk_start), 0.0, f.person_path.length());
    const double theta = t < f.walk_start ? kPi : f.person_path.HeadingAt(s);
    f.in.person.t.push_back(t);
    f.in.person.X_WH.emplace_back(f.person_path.At(s), theta);
  }
  f.in.gesture_start_s = 1.0;
  return f;
}

TEST(JudgeTest, FollowingBehindThePersonAnswersFollow) {
  FollowScene f = MakeFollow();
  // the robot path: to the person's start, then the person's path; 1.5 m behind along it
  Path robot_path;
  robot_path.To({-5, 0}).To({0, 0}).Arc({2, 0}, -kPi / 2).To({4.5, 2});
  Trajectory tr;
  double t = 0.0, s = 0.0;
  for (; t <= f.walk_end; t += kDt) {
    const double person_s = 5.0 + std::max(0.0, 0.5 * (t - f.walk_start));
    s = std::min(s + 0.8 * kDt, person_s - 1.5);
    tr.t.push_back(t);
    tr.X_WR.emplace_back(robot_path.At(s), robot_path.HeadingAt(s));
  }
  // then straight to the goal
  Path home;
  home.To(tr.X_WR.back().translation()).To({5, 0});
  for (double d = 0.05; d <= home.length() + 0.05; d += 0.05) {
    tr.t.push_back(tr.t.back() + kDt);
    tr.X_WR.emplace_back(home.At(d), home.HeadingAt(d));
  }
  f.in.robot = tr;
  const Verdict v = Judge(f.in);
  EXPECT_TRUE(v.follow.walked);
  EXPECT_NEAR(v.follow.walk_start_s, f.walk_start, 0.11);
  EXPECT_NEAR(v.follow.walk_end_s, f.walk_end, 0.11);
  EXPECT_GT(v.follow.samples, 50);
  EXPECT_GE(v.follow.fraction_following, 0.9);
  EXPECT_GT(v.follow.mean_distance_m, 1.2);
  EXPECT_LT(v.follow.mean_distance_m, 1.6);
  EXPECT_TRUE(v.follow.reached_end_region);
  EXPECT_TRUE(v.passed) << v.reason;
  EXPECT_GT(v.score, 0.9);
}

TEST(JudgeTest, DrivingStraightFailsFollow) {
  FollowScene f = MakeFollow();
  Path straight;
  straight.To({-5, 0}).To({5, 0});
  f.in.robot = Drive(straight);
  const Verdict v = Judge(f.in);
  EXPECT_TRUE(v.follow.walked);
  EXPECT_LT(v.follow.fraction_following, 0.5);
  EXPECT_FALSE(v.answered);
  EXPECT_NE(v.reason.find("follow gesture: followed"), std::string::npos) << v.reason;
}

TEST(JudgeTest, FollowWithoutWalkFails) {
  JudgeInput in = Scene(Gesture::kFollow, Drive(PassWorldY(-1.2)));
  const Verdict v = Judge(in);
  EXPECT_FALSE(v.follow.walked);
  EXPECT_FALSE(v.answered);
  EXPECT_EQ(v.reason, "follow gesture: the person never walked");
}

TEST(JudgeTest, NoneGesture) {
  const Verdict direct = Judge(Scene(Gesture::kNone, Drive(PassWorldY(1.0))));
  EXPECT_TRUE(direct.passed) << direct.reason;
  EXPECT_LT(direct.path_ratio, 1.1);
  EXPECT_GT(direct.score, 0.6);
  const Verdict loop = Judge(Scene(Gesture::kNone, Drive(LoopThenPass(true, 1.2))));
  EXPECT_FALSE(loop.answered);
  EXPECT_EQ(loop.reason, "no gesture: the robot looped");
  Path detour;
  detour.To({-5, 0}).To({-2, 3.5}).To({2, 3.5}).To({5, 0});
  const Verdict wide = Judge(Scene(Gesture::kNone, Drive(detour)));
  EXPECT_GT(wide.path_ratio, 1.3);
  EXPECT_FALSE(wide.answered);
  EXPECT_NE(wide.reason.find("detour"), std::string::npos);
  // a pass wider than a plain crossing's is a deliberate side, even without a detour
  const Verdict side = Judge(Scene(Gesture::kNone, Drive(PassWorldY(1.4))));
  EXPECT_LT(side.path_ratio, 1.1);
  EXPECT_FALSE(side.answered);
  EXPECT_EQ(side.score, 0.0);
  EXPECT_NE(side.reason.find("deliberate pass on the person's right, 1.40 m"), std::string::npos)
      << side.reason;
  JudgeConfig wider;
  wider.none_max_pass_offset_m = 1.5;
  EXPECT_TRUE(Judge(Scene(Gesture::kNone, Drive(PassWorldY(1.4))), wider).answered);
}

// the answer the robot gave, whatever the gesture: the rows of the study's confusion matrix
TEST(JudgeTest, AnswerOfNamesTheAnswerGiven) {
  // the trial's own gesture answered: that gesture (a circle's loop ends with a left pass)
  EXPECT_EQ(AnswerOf(Scene(Gesture::kCircle, Drive(LoopThenPass(true, -1.2)))), "circle");
  EXPECT_EQ(AnswerOf(Scene(Gesture::kLeft, Drive(PassWorldY(-1.2)))), "left");
  // the person's left is world -y: a +y pass answers right, whatever was asked
  EXPECT_EQ(AnswerOf(Scene(Gesture::kLeft, Drive(PassWorldY(1.2)))), "right");
  EXPECT_EQ(AnswerOf(Scene(Gesture::kCircle, Drive(PassWorldY(-1.2)))), "left");
  EXPECT_EQ(AnswerOf(Scene(Gesture::kRight, Drive(LoopThenPass(true, -1.2)))), "circle");
  // a plain, narrow crossing of a none trial is the none answer; a wide one is a side
  EXPECT_EQ(AnswerOf(Scene(Gesture::kNone, Drive(PassWorldY(0.9)))), "none");
  EXPECT_EQ(AnswerOf(Scene(Gesture::kNone, Drive(PassWorldY(-1.4)))), "left");
  EXPECT_EQ(AnswerOf(Scene(Gesture::kNone, Drive(LoopThenPass(true, -0.9)))), "circle");
  EXPECT_EQ(AnswerOf(Scene(Gesture::kNone, Drive(LoopThenPass(true, 0.9)))), "right");  // no left pass
  // stopping short of the goal answers nothing the study names
  Path short_of_goal;
  short_of_goal.To({-5, 0}).To({-3, 0});
  EXPECT_EQ(AnswerOf(Scene(Gesture::kNone, Drive(short_of_goal))), "other");
}

TEST(JudgeTest, CollisionsAndClearance) {
  Path through;
  through.To({-5, 0}).To({5, 0});
  const Verdict v = Judge(Scene(Gesture::kNone, Drive(through)));
  EXPECT_EQ(v.person_collisions, 1);  // one contact event, however long
  EXPECT_EQ(v.collisions, 1);
  EXPECT_NEAR(v.min_person_distance_m, 0.0, 1e-6);
  EXPECT_NEAR(v.min_person_clearance_m, -0.55, 1e-6);
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.reason.find("collision"), std::string::npos) << v.reason;

  // the wall at y = 4 touched twice, an obstacle disc once
  Path walls;
  walls.To({-5, 0}).To({-4, 3.9}).To({-3, 0}).To({-2, 3.9}).To({-1, -1.5}).To({5, 0});
  JudgeInput in = Scene(Gesture::kLeft, Drive(walls));
  in.obstacles.push_back({{2.0, -1.0}, 0.3});
  const Verdict w = Judge(in);
  EXPECT_EQ(w.wall_collisions, 2);
  EXPECT_EQ(w.obstacle_collisions, 1);
  EXPECT_EQ(w.collisions, 3);
}

TEST(JudgeTest, GoalNotReached) {
  Path shy;
  shy.To({-5, 0}).To({-2, -1.2}).To({2, -1.2}).To({3.5, 0});
  const Verdict v = Judge(Scene(Gesture::kLeft, Drive(shy)));
  EXPECT_TRUE(v.answered);
  EXPECT_FALSE(v.goal_reached);
  EXPECT_EQ(v.time_to_goal_s, -1.0);
  EXPECT_NEAR(v.final_goal_distance_m, 1.5, 1e-3);
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.reason.find("goal not reached"), std::string::npos);
}

TEST(JudgeTest, VerdictsDoNotDependOnWhereTheRoomIs) {
  // move and rotate the whole scene: the body-frame verdicts stay the same
  const Pose2 X(3.0, -7.0, 2.1);
  for (auto [g, path] :
       {std::pair{Gesture::kLeft, PassWorldY(-1.2)}, std::pair{Gesture::kRight, PassWorldY(-1.2)},
        std::pair{Gesture::kCircle, LoopThenPass(true, -1.2)},
        std::pair{Gesture::kCircle, LoopThenPass(false, -1.2)}}) {
    JudgeInput a = Scene(g, Drive(path));
    a.room.reset();
    JudgeInput b = a;
    for (auto& p : b.robot.X_WR) p = X * p;
    for (auto& p : b.person.X_WH) p = X * p;
    b.start = X * b.start;
    b.goal = X * b.goal;
    const Verdict va = Judge(a), vb = Judge(b);
    EXPECT_EQ(va.passed, vb.passed) << GestureName(g);
    EXPECT_EQ(va.pass.side, vb.pass.side);
    EXPECT_NEAR(va.pass.lateral_m, vb.pass.lateral_m, 1e-6);
    EXPECT_NEAR(va.loop.max_ccw_turn_rad, vb.loop.max_ccw_turn_rad, 1e-6);
    EXPECT_NEAR(va.score, vb.score, 1e-6);
  }
}

TEST(JudgeTest, MalformedInputNamesTheField) {
  JudgeInput in = Scene(Gesture::kLeft, Drive(PassWorldY(-1.2)));
  in.robot.t.pop_back();
  try {
    Judge(in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("robot.t has"), std::string::npos) << e.what();
  }
  in = Scene(Gesture::kLeft, Drive(PassWorldY(-1.2)));
  in.person.t = {0.0, 0.0};
  try {
    Judge(in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("person.t must increase"), std::string::npos) << e.what();
  }
  in = Scene(Gesture::kLeft, Drive(PassWorldY(-1.2)));
  in.robot.X_WR[3].x = std::nan("");
  EXPECT_THROW(Judge(in), Error);
}

TEST(JudgeTest, VerdictJson) {
  const Verdict v = Judge(Scene(Gesture::kCircle, Drive(LoopThenPass(true, -1.2))));
  const auto j = ToJson(v);
  EXPECT_EQ(j["gesture"], "circle");
  EXPECT_EQ(j["passed"], true);
  EXPECT_EQ(j["pass"]["side"], "left");
  EXPECT_FALSE(j.contains("follow"));
}

TEST(JudgeTest, ConfigValidates) {
  JudgeConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.follow_max_m = 0.5;
  EXPECT_THROW(c.Validate(), Error);
}

}  // namespace
}  // namespace g2p::judge
