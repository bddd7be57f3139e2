#include "g2p/sim/person.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/sim/world.h"
#include "g2p_test_support.h"

namespace g2p::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// keypoints in the person's body frame H (x forward, y the person's left, z up)
struct BodyPoints {
  std::array<Eigen::Vector3d, kNumKeypoints> p;
  const Eigen::Vector3d& operator[](int k) const { return p[k]; }
};

BodyPoints HoldPose(Gesture g, Distractor d, int participant, Pool pool, const Pose2& X_WH) {
  PersonConfig pc;
  const ParticipantStyle st = DrawParticipant(participant, pool);
  PersonAnimator a(st, pc, g, d, X_WH, MakeFollowPath(X_WH.translation(), X_WH.theta,
                                                     X_WH * Eigen::Vector2d(-4, -1), 4.0),
                   11);
  a.set_onset(1.0);
  PersonPose pose;
  GesturePhase phase;
  a.Evaluate(1.0 + a.rise_time() + 0.5 * a.hold_time(), &pose, &phase);
  EXPECT_EQ(phase, GesturePhase::kHold);
  SkeletonState sk;
  ForwardKinematics(a.dims(), pose, &sk);
  BodyPoints out;
  for (int k = 0; k < kNumKeypoints; ++k) {
    const Eigen::Vector2d xy = X_WH.InverseTransformPoint(sk.keypoints[k].head<2>());
    out.p[k] = Eigen::Vector3d(xy.x(), xy.y(), sk.keypoints[k].z());
  }
  return out;
}

// several participants and a rotated, shifted body frame: sides must follow the body, not world
class GestureHandsTest : public ::testing::TestWithParam<int> {};

TEST_P(GestureHandsTest, CircleRaisesRightHandAboveHead) {
  const BodyPoints b =
      HoldPose(Gesture::kCircle, Distractor::kNone, GetParam(), Pool::kTrain, Pose2(1, -2, 2.5));
  EXPECT_GT(b[kRightHand].z(), b[kHead].z() + 0.2);
  EXPECT_LT(b[kRightHand].y(), 0.0);  // the right arm, on the person's right
  EXPECT_NEAR(b[kRightHand].y(), b[kRightShoulder].y(), 0.15);  // straight up
  EXPECT_LT(b[kLeftHand].z(), b[kLeftShoulder].z() - 0.3);      // the other arm stays down
}

TEST_P(GestureHandsTest, LeftPutsLeftHandOutAtShoulderHeightOnThePersonsLeft) {
  const BodyPoints b =
      HoldPose(Gesture::kLeft, Distractor::kNone, GetParam(), Pool::kEval, Pose2(-1, 3, -0.7));
  EXPECT_GT(b[kLeftHand].y(), b[kLeftShoulder].y() + 0.45);
  EXPECT_NEAR(b[kLeftHand].z(), b[kLeftShoulder].z(), 0.2);
  EXPECT_LT(b[kRightHand].z(), b[kRightShoulder].z() - 0.3);
  EXPECT_GT(b[kNeck].y(), b[kPelvis].y() + 0.03);  // leaning to the left
}

TEST_P(GestureHandsTest, RightPutsRightHandOutOnThePersonsRight) {
  const BodyPoints b =
      HoldPose(Gesture::kRight, Distractor::kNone, GetParam(), Pool::kTrain, Pose2(0, 0, kPi));
  EXPECT_LT(b[kRightHand].y(), b[kRightShoulder].y() - 0.45);
  EXPECT_NEAR(b[kRightHand].z(), b[kRightShoulder].z(), 0.2);
  EXPECT_LT(b[kLeftHand].z(), b[kLeftShoulder].z() - 0.3);
  EXPECT_LT(b[kNeck].y(), b[kPelvis].y() - 0.03);  // leaning to the right
}

TEST_P(GestureHandsTest, FollowMakesATWithFeetTogether) {
  const BodyPoints b =
      HoldPose(Gesture::kFollow, Distractor::kNone, GetParam(), Pool::kTrain, Pose2(0.3, 0, 3.0));
  EXPECT_GT(b[kLeftHand].y(), b[kLeftShoulder].y() + 0.45);
  EXPECT_LT(b[kRightHand].y(), b[kRightShoulder].y() - 0.45);
  EXPECT_NEAR(b[kLeftHand].z(), b[kLeftShoulder].z(), 0.12);
  EXPECT_NEAR(b[kRightHand].z(), b[kRightShoulder].z(), 0.12);
  EXPECT_LT(std::abs(b[kLeftFoot].y() - b[kRightFoot].y()), 0.15);
}

TEST_P(GestureHandsTest, DistractorsKeepHandsNearTheBody) {
  const BodyPoints face =
      HoldPose(Gesture::kNone, Distractor::kTouchFace, GetParam(), Pool::kTrain, Pose2());
  EXPECT_LT((face[kRightHand] - face[kHead]).norm(), 0.3);
  const BodyPoints cross =
      HoldPose(Gesture::kNone, Distractor::kCrossArms, GetParam(), Pool::kTrain, Pose2());
  EXPECT_GT(cross[kLeftHand].x(), 0.15);   // in front of the chest
  EXPECT_GT(cross[kRightHand].x(), 0.15);
  EXPECT_LT(cross[kLeftHand].y(), cross[kRightHand].y() + 0.05);  // crossed over
  for (const BodyPoints* b : {&face, &cross})
    EXPECT_LT(std::abs((*b)[kLeftHand].y()), 0.4);  // nothing sticks out sideways
}

TEST_P(GestureHandsTest, ShiftSwaysTheHipsWithTheArmsDown) {
  const BodyPoints shift =
      HoldPose(Gesture::kNone, Distractor::kShift, GetParam(), Pool::kTrain, Pose2());
  for (int hand : {kLeftHand, kRightHand})
    EXPECT_LT(shift[hand].z(), shift[kRightShoulder].z() - 0.3);  // no arm raised
  // the pelvis moved sideways from where the person stands (y = 0 of the body frame)
  EXPECT_GT(std::abs(shift[kPelvis].y()), 0.01);
  EXPECT_LT(std::abs(shift[kPelvis].y()), 0.1);
}

TEST_P(GestureHandsTest, WaveAwayRaisesTheRightHandTurnedAwayFromTheRobot) {
  const BodyPoints b =
      HoldPose(Gesture::kNone, Distractor::kWaveAway, GetParam(), Pool::kTrain, Pose2());
  EXPECT_GT(b[kRightHand].z(), b[kRightShoulder].z());  // a hand up, like a gesture...
  // ...but the shoulders turned to the person's left: the right shoulder comes forward, the
  // left one goes back (the robot is at +x of the body frame)
  EXPECT_GT(b[kRightShoulder].x() - b[kLeftShoulder].x(), 0.2);
  EXPECT_LT(b[kLeftHand].z(), b[kLeftShoulder].z() - 0.3);
}

TEST(Distractors, NamesRoundTripAndNoneScenariosDrawEveryKind) {
  for (Distractor d : {Distractor::kNone, Distractor::kTouchFace, Distractor::kCrossArms,
                       Distractor::kShift, Distractor::kWaveAway})
    EXPECT_EQ(ParseDistractor(DistractorName(d)), d);
  EXPECT_THROW(ParseDistractor("juggle"), Error);
  EXPECT_EQ(FindDistractor("wave_away"), Distractor::kWaveAway);
  EXPECT_EQ(FindDistractor("juggle"), std::nullopt);
  std::map<Distractor, int> seen;
  ScenarioConfig cfg;
  for (uint64_t seed = 0; seed < 200; ++seed)
    ++seen[MakeScenario(cfg, RoomConfig{}, Gesture::kNone, 1, Pool::kEval, seed).distractor];
  EXPECT_EQ(seen.size(), 5u);
  EXPECT_GT(seen[Distractor::kNone], 60);  // distractor_probability 0.5: standing half the time
  EXPECT_EQ(MakeScenario(cfg, RoomConfig{}, Gesture::kLeft, 1, Pool::kEval, 3).distractor,
            Distractor::kNone);
}

INSTANTIATE_TEST_SUITE_P(Participants, GestureHandsTest, ::testing::Values(0, 3, 17));

TEST(PersonAnimator, PhasesFollowRiseHoldReturnAfterOnset) {
  const ParticipantStyle st = DrawParticipant(2, Pool::kTrain);
  PersonAnimator a(st, PersonConfig{}, Gesture::kLeft, Distractor::kNone, Pose2(),
                   FollowPath{}, 1);
  PersonPose p;
  GesturePhase ph;
  a.Evaluate(5.0, &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kNotStarted);  // no onset yet: the robot has not moved
  a.set_onset(2.0);
  a.Evaluate(1.9, &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kNotStarted);
  a.Evaluate(2.0 + 0.5 * a.rise_time(), &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kRising);
  a.Evaluate(2.0 + a.rise_time() + 0.5 * a.hold_time(), &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kHold);
  a.Evaluate(2.0 + a.rise_time() + a.hold_time() + 0.5 * a.return_time(), &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kReturn);
  a.Evaluate(2.0 + a.rise_time() + a.hold_time() + a.return_time() + 0.1, &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kDone);
  const double total = a.rise_time() + a.hold_time() + a.return_time();
  EXPECT_GE(total, 2.0 - 1e-9);  // the paper's 2-3 s
  EXPECT_LE(total, 3.0 + 1e-9);
}

TEST(PersonAnimator, FollowTurnsOverTheLeftShoulderAndWalksToTheEnd) {
  const ParticipantStyle st = DrawParticipant(4, Pool::kTrain);
  // the person at the origin faces -x (toward a robot start at -x); the end lies at +x
  const Pose2 X_WH(0, 0, kPi);
  const Eigen::Vector2d end(3.5, -1.2);
  const FollowPath path = MakeFollowPath(X_WH.translation(), X_WH.theta, end, st.arc_radius);
  EXPECT_NEAR((path.At(path.length()).translation() - end).norm(), 0.0, 1e-9);
  PersonAnimator a(st, PersonConfig{}, Gesture::kFollow, Distractor::kNone, X_WH, path, 1);
  a.set_onset(0.0);
  const double t_walk = a.rise_time() + a.hold_time() + a.return_time();
  PersonPose p;
  GesturePhase ph;
  // during the turn the person faces their own left first (counter-clockwise from above)
  a.Evaluate(t_walk + 0.3 * a.turn_time(), &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kWalking);
  const Eigen::Vector2d facing = p.root.RotateVector({1, 0});
  const Eigen::Vector2d left0 = X_WH.RotateVector({0, 1});
  EXPECT_GT(facing.dot(left0), 0.3);
  // half-way along the arc the person is on their original left side of the straight line
  a.Evaluate(t_walk + a.turn_time() + 0.5 * a.walk_time(), &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kWalking);
  const Eigen::Vector2d chord = (end - X_WH.translation()).normalized();
  const Eigen::Vector2d rel = p.root.translation() - X_WH.translation();
  EXPECT_GT(rel.dot(left0) - chord.dot(left0) * rel.dot(chord), 0.1);
  // and finally stands in the end region
  a.Evaluate(t_walk + a.turn_time() + a.walk_time() + 1.0, &p, &ph);
  EXPECT_EQ(ph, GesturePhase::kDone);
  EXPECT_LT((p.root.translation() - end).norm(), 1e-6);
}

TEST(Participants, SameIdSamePersonAndPoolsAreDisjoint) {
  const ParticipantStyle a = DrawParticipant(3, Pool::kTrain);
  const ParticipantStyle b = DrawParticipant(3, Pool::kTrain);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.shirt, b.shirt);
  EXPECT_EQ(a.onset_delay, b.onset_delay);
  std::set<double> train, eval;
  for (int id = 0; id < 40; ++id) {
    const ParticipantStyle t = DrawParticipant(id, Pool::kTrain);
    const ParticipantStyle e = DrawParticipant(id, Pool::kEval);
    train.insert(t.height);
    eval.insert(e.height);
    EXPECT_GE(t.duration, 2.0);
    EXPECT_LE(t.duration, 3.0);
    EXPECT_GE(t.height, 1.55);
    EXPECT_LE(t.height, 1.95);
  }
  for (double h : eval) EXPECT_EQ(train.count(h), 0u);
  EXPECT_EQ(train.size(), 40u);
  EXPECT_THROW(DrawParticipant(-1, Pool::kTrain), Error);
}

// the ranges are the config's (scenario.participants.<pool>); the hard pool reaches past the
// demonstrators' on every axis
TEST(Participants, PoolsDrawFromTheirConfiguredRanges) {
  const ParticipantPools pools;
  const ParticipantRanges& train = pools.Of(Pool::kTrain);
  const ParticipantRanges& hard = pools.Of(Pool::kHard);
  EXPECT_EQ(&pools.Of(Pool::kEval), &pools.eval);
  // the hard defaults are wider on every range
  for (auto m : {&ParticipantRanges::height, &ParticipantRanges::leg_ratio,
                 &ParticipantRanges::arm_ratio, &ParticipantRanges::shoulder_ratio,
                 &ParticipantRanges::girth, &ParticipantRanges::shirt_saturation,
                 &ParticipantRanges::shirt_value, &ParticipantRanges::onset_delay,
                 &ParticipantRanges::duration, &ParticipantRanges::follow_hold,
                 &ParticipantRanges::amplitude, &ParticipantRanges::reach,
                 &ParticipantRanges::speed, &ParticipantRanges::lean_deg,
                 &ParticipantRanges::walk_speed, &ParticipantRanges::arc_radius}) {
    EXPECT_LE((hard.*m)[0], (train.*m)[0]);
    EXPECT_GE((hard.*m)[1], (train.*m)[1]);
    EXPECT_GT((hard.*m)[1] - (hard.*m)[0], (train.*m)[1] - (train.*m)[0]);
  }
  // the default pools' people are who they always were: the one-argument draw is the default
  EXPECT_EQ(DrawParticipant(5, Pool::kEval, pools.eval).height,
            DrawParticipant(5, Pool::kEval).height);
  int grey = 0, halfway = 0, outside = 0;
  for (int id = 0; id < 60; ++id) {
    const ParticipantStyle h = DrawParticipant(id, Pool::kHard);
    EXPECT_EQ(h.pool, Pool::kHard);
    grey += h.shirt[0] == h.shirt[1] ? 1 : 0;
    halfway += h.reach < 0.8 ? 1 : 0;
    outside += h.height < train.height[0] || h.height > train.height[1] ||
                       h.speed < train.speed[0] || h.speed > train.speed[1]
                   ? 1
                   : 0;
    EXPECT_GE(h.reach, hard.reach[0]);
    EXPECT_NE(h.height, DrawParticipant(id, Pool::kEval).height);  // other people
    EXPECT_EQ(DrawParticipant(id, Pool::kTrain).reach, 1.0);
  }
  EXPECT_GT(grey, 10);
  EXPECT_GT(halfway, 10);
  EXPECT_GT(outside, 15);
  // a fixed value (lo == hi) takes no draw and is that value
  ParticipantRanges fixed = train;
  fixed.walk_speed = {1.25, 1.25};
  EXPECT_EQ(DrawParticipant(2, Pool::kTrain, fixed).walk_speed, 1.25);
  ParticipantRanges bad = train;
  bad.reach = {0.5, 1.5};
  EXPECT_THAT(test_support::ErrorOf([&] { DrawParticipant(1, Pool::kTrain, bad); }),
              ::testing::HasSubstr("reach must lie in [0, 1]"));
}

// the table of a pool's people: one row per id, each the draw DrawParticipant gives
TEST(Participants, CsvListsEachPersonsDrawnStyle) {
  const ParticipantPools pools;
  const std::string csv = ParticipantsCsv(Pool::kHard, pools.hard, 5);
  auto split = [](const std::string& text, char sep) {
    std::vector<std::string> out;
    size_t a = 0;
    for (size_t b; (b = text.find(sep, a)) != std::string::npos; a = b + 1)
      out.push_back(text.substr(a, b - a));
    out.push_back(text.substr(a));
    return out;
  };
  const std::vector<std::string> lines = split(csv, '\n');
  ASSERT_EQ(lines.size(), 7u);  // the header, five people and the empty rest after the last \n
  EXPECT_EQ(lines.back(), "");
  const auto header = split(lines[0], ',');
  ASSERT_EQ(header.size(), 26u);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return size_t(it - header.begin());
  };
  for (int id = 0; id < 5; ++id) {
    const auto row = split(lines[id + 1], ',');
    ASSERT_EQ(row.size(), header.size());
    const ParticipantStyle s = DrawParticipant(id, Pool::kHard, pools.hard);
    EXPECT_EQ(row[column("pool")], "hard");
    EXPECT_EQ(std::stoi(row[column("id")]), id);
    EXPECT_NEAR(std::stod(row[column("height")]), s.height, 5e-4);
    EXPECT_NEAR(std::stod(row[column("reach")]), s.reach, 5e-4);
    EXPECT_NEAR(std::stod(row[column("shirt_g")]), s.shirt[1], 5e-4);
    EXPECT_NEAR(std::stod(row[column("duration")]), s.duration, 5e-4);
  }
  EXPECT_NE(lines[1].substr(5), lines[2].substr(5));  // other people
  EXPECT_THROW(ParticipantsCsv(Pool::kEval, pools.eval, 0), Error);
}

TEST(Participants, ReachTakesTheArmPartOfTheWay) {
  ParticipantStyle st = DrawParticipant(3, Pool::kTrain);
  auto hand_height = [&](double reach) {
    st.reach = reach;
    PersonAnimator a(st, PersonConfig{}, Gesture::kCircle, Distractor::kNone, Pose2(), {}, 2);
    a.set_onset(0.0);
    PersonPose pose;
    a.Evaluate(a.rise_time() + 0.5 * a.hold_time(), &pose, nullptr);
    SkeletonState sk;
    ForwardKinematics(a.dims(), pose, &sk);
    return sk.keypoints[kRightHand].z() - sk.keypoints[kRightShoulder].z();
  };
  const double full = hand_height(1.0), half = hand_height(0.5);
  EXPECT_GT(full, 0.4);                 // straight up
  EXPECT_LT(half, 0.75 * full);         // halfway: well below
  EXPECT_GT(half, hand_height(0.0) + 0.2);
}

TEST(Names, UnknownNamesGiveClearErrors) {
  EXPECT_EQ(ParseGesture("follow"), Gesture::kFollow);
  EXPECT_EQ(ParsePool("eval"), Pool::kEval);
  try {
    ParseGesture("wave");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("unknown gesture 'wave'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("none|circle|follow|left|right"));
  }
  EXPECT_THROW(ParseDistractor("dance"), Error);
  EXPECT_THROW(ParsePool("test"), Error);
  EXPECT_EQ(ParsePool("hard"), Pool::kHard);
}

}  // namespace
}  // namespace g2p::sim
