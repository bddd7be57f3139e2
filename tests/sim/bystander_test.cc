// Bystanders: their placement (MakeScenario), and the World's rendering, ray casting,
// clearances and collisions for every person (the walking model: crowd_test.cc).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "g2p/core/error.h"
#include "g2p/sim/world.h"
#include "g2p_test_support.h"

namespace g2p::sim {
namespace {

constexpr double kPi = std::numbers::pi;
using ::testing::HasSubstr;
using test_support::ErrorOf;

ScenarioConfig WithBystanders(int count, std::vector<std::string> kinds) {
  ScenarioConfig c;
  c.bystanders.count = count;
  c.bystanders.kinds = std::move(kinds);
  return c;
}

TEST(Bystanders, PlacedByKindClearOfTheRouteThePersonAndEachOther) {
  const RoomConfig room;
  const ScenarioConfig cfg = WithBystanders(5, {"walker", "standing", "pair", "gesture_away"});
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const Scenario sc = MakeScenario(cfg, room, Gesture::kLeft, 1, Pool::kEval, seed);
    ASSERT_EQ(sc.bystanders.size(), 5u);
    EXPECT_EQ(sc.bystanders[0].kind, BystanderKind::kWalker);
    EXPECT_EQ(sc.bystanders[1].kind, BystanderKind::kStanding);
    EXPECT_EQ(sc.bystanders[2].kind, BystanderKind::kPair);
    EXPECT_EQ(sc.bystanders[3].kind, BystanderKind::kPair);
    EXPECT_EQ(sc.bystanders[4].kind, BystanderKind::kGestureAway);
    EXPECT_NO_THROW(ValidateScenario(sc, RobotConfig{}, MakeLayout(room)));
    const Eigen::Vector2d s = sc.start.translation();
    for (size_t i = 0; i < sc.bystanders.size(); ++i) {
      const Bystander& b = sc.bystanders[i];
      const Eigen::Vector2d p = b.pose.translation();
      EXPECT_GE((p - sc.person.translation()).norm(), cfg.bystanders.person_clearance_m);
      for (size_t j = 0; j < i; ++j)
        EXPECT_GE((p - sc.bystanders[j].pose.translation()).norm(), 1.0);
      if (b.kind != BystanderKind::kWalker) {
        // off the route: the distance to the start-goal segment
        const Eigen::Vector2d d = sc.goal - s;
        const double u = std::clamp((p - s).dot(d) / d.squaredNorm(), 0.0, 1.0);
        EXPECT_GE((p - (s + u * d)).norm(), cfg.bystanders.route_clearance_m - 1e-9);
      } else {
        // the walker's line crosses the route (its ends lie on either side of it)
        EXPECT_LT(b.a.y() * b.b.y(), 0.0);
        EXPECT_GE(b.speed, 0.8);
        EXPECT_LE(b.speed, 1.5);
      }
    }
    // the pair face each other; the gesture_away person turns their back to the robot's start
    const Bystander &p0 = sc.bystanders[2], &p1 = sc.bystanders[3];
    EXPECT_GT(p0.pose.RotateVector({1, 0}).dot((p1.pose.translation() - p0.pose.translation()).normalized()), 0.99);
    const Bystander& g = sc.bystanders[4];
    EXPECT_GT(g.pose.RotateVector({1, 0}).dot((g.pose.translation() - s).normalized()), 0.8);
    EXPECT_NE(g.gesture, Gesture::kNone);
    // they look like nobody in the study
    EXPECT_GE(sc.bystanders[0].style.id, 1000000);
  }
}

TEST(Bystanders, OwnStreamLeavesTheScenarioAsItWasAndSeedChangesThem) {
  const RoomConfig room;
  const Scenario none = MakeScenario(ScenarioConfig{}, room, Gesture::kCircle, 2, Pool::kEval, 5);
  const Scenario two =
      MakeScenario(WithBystanders(2, {"walker"}), room, Gesture::kCircle, 2, Pool::kEval, 5);
  EXPECT_TRUE(none.bystanders.empty());
  EXPECT_EQ(none.start.x, two.start.x);
  EXPECT_EQ(none.goal, two.goal);
  EXPECT_EQ(none.person.theta, two.person.theta);
  EXPECT_EQ(none.style.height, two.style.height);
  ScenarioConfig other = WithBystanders(2, {"walker"});
  other.bystanders.seed = 1;
  const Scenario moved = MakeScenario(other, room, Gesture::kCircle, 2, Pool::kEval, 5);
  EXPECT_EQ(moved.start.x, two.start.x);
  EXPECT_NE(moved.bystanders[0].pose.x, two.bystanders[0].pose.x);
  const Scenario again =
      MakeScenario(WithBystanders(2, {"walker"}), room, Gesture::kCircle, 2, Pool::kEval, 5);
  EXPECT_EQ(again.bystanders[1].pose.y, two.bystanders[1].pose.y);
}

TEST(Bystanders, BadConfigNamesTheField) {
  ScenarioConfig c = WithBystanders(2, {"dancer"});
  EXPECT_THAT(ErrorOf([&] { c.Validate(); }), HasSubstr("bystanders.kinds: unknown kind 'dancer'"));
  c = WithBystanders(kMaxBystanders + 1, {"walker"});
  EXPECT_THAT(ErrorOf([&] { c.Validate(); }), HasSubstr("bystanders.count"));
  c = WithBystanders(1, {"walker"});
  c.bystanders.walk_speed = {1.5, 0.8};
  EXPECT_THAT(ErrorOf([&] { c.Validate(); }), HasSubstr("bystanders.walk_speed"));
  // a room too small to hold them: a clear error, not an endless search
  RoomConfig tiny;
  tiny.width = 11.0;
  tiny.depth = 3.0;
  EXPECT_THAT(ErrorOf([&] {
                MakeScenario(WithBystanders(3, {"standing"}), tiny, Gesture::kLeft, 0,
                             Pool::kEval, 1);
              }),
              HasSubstr("scenario.bystanders: found no place"));
}

// the robot at -4.5 facing +x, the person at the origin; one standing bystander placed by hand
Scenario OneBystander(const Pose2& where, BystanderKind kind = BystanderKind::kStanding) {
  Scenario sc;
  sc.start = Pose2(-4.5, 0, 0);
  sc.goal = {4.5, 0};
  sc.person = Pose2(0, 2.5, kPi);
  sc.gesture = Gesture::kNone;
  sc.style = DrawParticipant(3, Pool::kTrain);
  Bystander b;
  b.kind = kind;
  b.style = DrawParticipant(1000001, Pool::kEval);
  b.pose = where;
  b.a = where.translation();
  b.b = where.translation();
  sc.bystanders.push_back(b);
  return sc;
}

TEST(Bystanders, SeenByTheCameraAndTheLidar) {
  SimConfig cfg;
  World w = World::Create(cfg);
  // the bystander 2 m straight ahead of the robot, the gesturing person well off to the side
  Scenario with = OneBystander(Pose2(-2.5, 0.0, kPi));
  Scenario without = with;
  without.bystanders.clear();
  const std::vector<uint8_t> rgb_without = w.Reset(without, 3).rgb;
  const std::vector<double> ranges_without = w.ranges();
  const std::vector<uint8_t> rgb_with = w.Reset(with, 3).rgb;
  const std::vector<double>& ranges_with = w.ranges();
  // the image centre column changes where the bystander stands
  int changed = 0;
  const int n = cfg.camera.resolution;
  for (int y = 0; y < n; ++y)
    for (int c = 0; c < 3; ++c) {
      const size_t i = (size_t(y) * n + n / 2) * 3 + c;
      changed += std::abs(int(rgb_with[i]) - int(rgb_without[i])) > 20;
    }
  EXPECT_GT(changed, n / 4);
  // in every plane the beams just around forward end on the bystander (~2 m minus the LiDAR's
  // offset and half a body; a single beam may pass between the legs); without them, on the wall
  const int beams = cfg.lidar.beams;
  for (size_t p = 0; p < cfg.lidar.heights.size(); ++p) {
    double nearest = 1e9, nearest_without = 1e9;
    for (int b = -3; b <= 3; ++b) {
      const size_t i = p * size_t(beams) + size_t((b + beams) % beams);
      if (ranges_with[i] > 0) nearest = std::min(nearest, ranges_with[i]);
      if (ranges_without[i] > 0) nearest_without = std::min(nearest_without, ranges_without[i]);
    }
    EXPECT_GT(nearest, 1.5) << "plane " << p;
    EXPECT_LT(nearest, 2.0 - cfg.lidar.forward + 0.05) << "plane " << p;
    EXPECT_GT(nearest_without, 5.0) << "plane " << p;
  }
  // and they are in the grid ahead of the robot
  const grid::OccupancyGrid& g = w.observation().occupancy;
  int occupied_ahead = 0;
  for (double x = 1.6; x < 2.1; x += 0.05) {
    const double half = 0.5 * g.width() * g.resolution();
    const int cx = int(std::floor((half - 0.0) / g.resolution()));
    const int cy = int(std::floor((half + x) / g.resolution()));
    occupied_ahead += g.at(cx, cy) == 100;
  }
  EXPECT_GE(occupied_ahead, 1);
}

TEST(Bystanders, ClearanceAndCollisionPerPerson) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  World w = World::Create(cfg);
  w.Reset(OneBystander(Pose2(-3.0, 0.0, kPi)), 1);
  StepInfo info = w.info();
  ASSERT_EQ(info.num_bystanders, 1);
  const double c0 = info.bystanders[0].clearance;
  EXPECT_GT(c0, 0.5);
  EXPECT_LT(c0, 1.4);
  bool hit = false;
  for (int k = 0; k < 40 && !hit; ++k) {
    w.Step({0.5, 0.0}, &info);
    hit = info.collision_bystander;
    EXPECT_FALSE(info.collision_person);
  }
  EXPECT_TRUE(hit);
  EXPECT_TRUE(info.collision);
  EXPECT_TRUE(info.bystanders[0].collision);
  EXPECT_EQ(info.bystanders[0].clearance, 0.0);
  EXPECT_GT(info.person_clearance, 1.0);  // the gesturing person is far away
}

TEST(Bystanders, AWalkerCrossesInFrontOfAStoppedRobotWithoutTouchingIt) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  World w = World::Create(cfg);
  Scenario sc = OneBystander(Pose2(-3.6, -3.0, kPi / 2), BystanderKind::kWalker);
  sc.bystanders[0].a = {-3.6, -3.5};
  sc.bystanders[0].b = {-3.6, 3.5};
  sc.bystanders[0].speed = 1.2;
  w.Reset(sc, 1);
  StepInfo info = w.info();
  double min_clearance = 1e9, max_y = -9;
  for (int k = 0; k < 80; ++k) {
    w.Step({0.0, 0.0}, &info);
    min_clearance = std::min(min_clearance, info.bystanders[0].clearance);
    max_y = std::max(max_y, info.bystanders[0].X_WH.y);
    EXPECT_FALSE(info.collision);
  }
  EXPECT_GT(min_clearance, 0.05);
  EXPECT_GT(max_y, 2.0);  // it went past the robot
  // it walked at about its speed, facing where it went
  w.Reset(sc, 1);
  for (int k = 0; k < 10; ++k) w.Step({0.0, 0.0}, &info);
  EXPECT_NEAR(info.bystanders[0].velocity_W.norm(), 1.2, 0.35);
  EXPECT_GT(std::sin(info.bystanders[0].X_WH.theta), 0.7);
}

TEST(Bystanders, PlayAMotionCaptureClip) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  cfg.person.bystander_bvh = std::string(G2P_SOURCE_DIR) + "/tests/sim/data/raise_arm.bvh";
  World w = World::Create(cfg);
  Scenario sc = OneBystander(Pose2(-1.0, -3.0, 0.0));
  Bystander walker = sc.bystanders[0];
  walker.kind = BystanderKind::kWalker;
  walker.pose = Pose2(2.0, -3.0, kPi / 2);
  walker.a = {2.0, -3.5};
  walker.b = {2.0, 3.5};
  sc.bystanders.push_back(walker);
  w.Reset(sc, 1);
  StepInfo info;
  double standing_max = 0, walker_max = 0;
  for (int k = 0; k < 30; ++k) {
    w.Step({0.0, 0.0}, &info);
    standing_max = std::max(standing_max, w.bystander_pose(0).arms[1].abduction);
    walker_max = std::max(walker_max, w.bystander_pose(1).arms[1].abduction);
  }
  // the clip raises the right arm straight up (the idle pose keeps it near 0.12 rad)
  EXPECT_GT(standing_max, 2.5);
  EXPECT_GT(walker_max, 2.5);
  EXPECT_NEAR(w.bystander_pose(0).root.x, -1.0, 0.3);  // the standing one stays
  EXPECT_GT(info.bystanders[1].X_WH.y, -1.0);          // the walker walks on, clip or not
  EXPECT_THAT(ErrorOf([&] { w.bystander_pose(2); }), HasSubstr("bystander 2 of 2"));
}

TEST(Bystanders, SceneHasOneBodySetPerPersonAndNoneByDefault) {
  const SimConfig cfg;
  const RoomConfig room;
  const std::string none = BuildSceneXml(cfg, room, MakeLayout(room));
  const std::string two = BuildSceneXml(cfg, room, MakeLayout(room), 2);
  EXPECT_EQ(none.find("b0_pelvis"), std::string::npos);
  EXPECT_NE(two.find("\"b0_pelvis\""), std::string::npos);
  EXPECT_NE(two.find("\"bg1_head_0\""), std::string::npos);
  EXPECT_EQ(two.find("b2_pelvis"), std::string::npos);
  EXPECT_THAT(ErrorOf([&] { BuildSceneXml(cfg, room, MakeLayout(room), kMaxBystanders + 1); }),
              HasSubstr("bystanders"));
}

}  // namespace
}  // namespace g2p::sim
