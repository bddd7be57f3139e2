#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/sim/world.h"
#include "g2p_test_support.h"

namespace g2p::sim {
namespace {

using ::testing::HasSubstr;

using test_support::ErrorOf;

TEST(MakeScenario, StartAndGoalOnOppositeSidesPersonFacingStart) {
  const RoomConfig room;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Scenario sc = MakeScenario(ScenarioConfig{}, room, Gesture::kLeft, 1, Pool::kTrain, seed);
    EXPECT_LT(sc.start.x, sc.person.x - 4.0);
    EXPECT_GT(sc.goal.x(), sc.person.x + 4.0);
    const Eigen::Vector2d to_start = sc.start.translation() - sc.person.translation();
    const Eigen::Vector2d facing = sc.person.RotateVector({1, 0});
    EXPECT_GT(facing.dot(to_start.normalized()), std::cos(10.0 * M_PI / 180));
    EXPECT_NO_THROW(ValidateScenario(sc, RobotConfig{}, MakeLayout(room)));
  }
  const Scenario a = MakeScenario(ScenarioConfig{}, room, Gesture::kNone, 2, Pool::kEval, 9);
  const Scenario b = MakeScenario(ScenarioConfig{}, room, Gesture::kNone, 2, Pool::kEval, 9);
  EXPECT_EQ(a.start.x, b.start.x);
  EXPECT_EQ(a.distractor, b.distractor);
  EXPECT_EQ(a.style.height, DrawParticipant(2, Pool::kEval).height);
}

TEST(MakeScenario, NoneGetsDistractorsAndGesturesDoNot) {
  int distractors = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    distractors += MakeScenario(ScenarioConfig{}, RoomConfig{}, Gesture::kNone, 0, Pool::kTrain,
                                seed).distractor != Distractor::kNone;
    EXPECT_EQ(MakeScenario(ScenarioConfig{}, RoomConfig{}, Gesture::kRight, 0, Pool::kTrain, seed)
                  .distractor,
              Distractor::kNone);
  }
  EXPECT_GT(distractors, 8);
  EXPECT_LT(distractors, 32);
}

TEST(MakeScenario, DistractorsListsTheMotionsDrawnFrom) {
  ScenarioConfig only_wave, reversed;
  only_wave.distractor_probability = reversed.distractor_probability = 1;
  only_wave.distractors = {"wave_away"};
  reversed.distractors = {"wave_away", "shift", "cross_arms", "touch_face"};
  ScenarioConfig all = reversed;
  all.distractors = ScenarioConfig{}.distractors;
  const std::map<Distractor, Distractor> mirrored = {
      {Distractor::kTouchFace, Distractor::kWaveAway}, {Distractor::kCrossArms, Distractor::kShift},
      {Distractor::kShift, Distractor::kCrossArms}, {Distractor::kWaveAway, Distractor::kTouchFace}};
  std::map<Distractor, int> seen;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const auto make = [seed](const ScenarioConfig& c) {
      return MakeScenario(c, RoomConfig{}, Gesture::kNone, 0, Pool::kTrain, seed);
    };
    const Scenario a = make(all);
    ++seen[a.distractor];
    EXPECT_EQ(make(only_wave).distractor, Distractor::kWaveAway);
    // the list is indexed by the draw: the reversed list gives the mirrored motion, and the
    // rest of the scenario is the same
    const Scenario r = make(reversed);
    EXPECT_EQ(r.distractor, mirrored.at(a.distractor));
    EXPECT_EQ(r.start.x, a.start.x);
    EXPECT_EQ(r.follow_end.x(), a.follow_end.x());
  }
  EXPECT_EQ(seen.size(), 4u);  // every motion of the default list, and never standing still
}

TEST(Validation, GoalInsideAWallOrStartOverlappingIsRejected) {
  const RoomConfig room;
  const SceneLayout layout = MakeLayout(room);
  Scenario sc = MakeScenario(ScenarioConfig{}, room, Gesture::kLeft, 0, Pool::kTrain, 1);
  Scenario bad = sc;
  bad.goal = {6.1, 0.0};  // the east wall spans x in [6.0, 6.2]
  EXPECT_THAT(ErrorOf([&] { ValidateScenario(bad, RobotConfig{}, layout); }),
              AllOf(HasSubstr("scenario.goal"), HasSubstr("wall_east")));
  bad = sc;
  bad.start = Pose2(-5.9, 0, 0);
  EXPECT_THAT(ErrorOf([&] { ValidateScenario(bad, RobotConfig{}, layout); }),
              AllOf(HasSubstr("scenario.start"), HasSubstr("wall_west")));
  bad = sc;
  bad.goal = {40.0, 0.0};
  EXPECT_THAT(ErrorOf([&] { ValidateScenario(bad, RobotConfig{}, layout); }),
              HasSubstr("outside the room"));
  RoomConfig pillared;
  pillared.pillars.push_back({2.0, 0.0, 0.4, 3.0});
  bad = sc;
  bad.goal = {2.1, 0.0};
  EXPECT_THAT(ErrorOf([&] { ValidateScenario(bad, RobotConfig{}, MakeLayout(pillared)); }),
              HasSubstr("pillar_0"));
  bad = sc;
  bad.style.duration = -1;
  EXPECT_THAT(ErrorOf([&] { ValidateScenario(bad, RobotConfig{}, layout); }),
              HasSubstr("duration"));
}

}  // namespace
}  // namespace g2p::sim
