// The bystanders' walking model (sim/crowd.h): they get around the robot and each other without
// contact, turn back at their ends and keep off the walls.
#include "g2p/sim/crowd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace g2p::sim {
namespace {

SceneLayout EmptyRoom() { return MakeLayout(RoomConfig{}); }

// a walker from (x, -3.5) to (x, +3.5) at 1.2 m/s
Walker CrossingWalker(double x, double y0 = -3.5, double y1 = 3.5) {
  Walker w;
  w.p = {x, y0};
  w.a = {x, y0};
  w.b = {x, y1};
  w.yaw = std::atan2(y1 - y0, 0.0);
  w.speed = 1.2;
  return w;
}

TEST(Crowd, WalkerGoesAroundAStandingRobotWithoutTouchingIt) {
  const SceneLayout L = EmptyRoom();
  Walker w[1] = {CrossingWalker(0.0)};
  const CrowdAgent robot{{0.0, 0.0}, {0.0, 0.0}, 0.4};
  double closest = 1e9;
  bool reached = false;
  for (int k = 0; k < 120; ++k) {
    StepWalkers(w, std::span<const CrowdAgent>(&robot, 1), L, CrowdParams{}, 0.1 * k, 0.1);
    closest = std::min(closest, (w[0].p - robot.p).norm());
    reached = reached || w[0].p.y() > 3.0;
  }
  EXPECT_GE(closest, 0.7 - 1e-9);  // never inside the two discs' sum of radii
  EXPECT_TRUE(reached) << "the walker should get past the robot, it is at " << w[0].p.transpose();
  EXPECT_GT(closest, 0.75) << "the push keeps it clear, not only the no-contact rule";
}

TEST(Crowd, TwoWalkersHeadOnPassEachOther) {
  const SceneLayout L = EmptyRoom();
  Walker w[2] = {CrossingWalker(0.0, -3.5, 3.5), CrossingWalker(0.0, 3.5, -3.5)};
  double closest = 1e9;
  for (int k = 0; k < 80; ++k) {
    StepWalkers(w, {}, L, CrowdParams{}, 0.1 * k, 0.1);
    closest = std::min(closest, (w[0].p - w[1].p).norm());
  }
  EXPECT_GE(closest, 0.6 - 1e-9);
  EXPECT_GT(w[0].p.y(), 2.5);  // both got through
  EXPECT_LT(w[1].p.y(), -2.5);
}

TEST(Crowd, WalkerYieldsToARobotDrivingAcrossItsPath) {
  const SceneLayout L = EmptyRoom();
  // they would meet at the origin: the robot gets there at 3.1 s, the walker at 2.5 s
  Walker w[1] = {CrossingWalker(0.0, -3.0, 3.0)};
  CrowdAgent robot{{-2.5, 0.0}, {0.8, 0.0}, 0.4};
  double closest = 1e9, max_y = -9;
  for (int k = 0; k < 60; ++k) {
    StepWalkers(w, std::span<const CrowdAgent>(&robot, 1), L, CrowdParams{}, 0.1 * k, 0.1);
    robot.p += 0.1 * robot.v;  // the robot drives on, whatever the walker does
    closest = std::min(closest, (w[0].p - robot.p).norm());
    max_y = std::max(max_y, w[0].p.y());
  }
  EXPECT_GT(closest, 0.75);
  EXPECT_GT(max_y, 2.5);  // and it got across
}

TEST(Crowd, WalkerTurnsBackAtItsEndsAndPausesThere) {
  const SceneLayout L = EmptyRoom();
  Walker w[1] = {CrossingWalker(2.0, -1.0, 1.0)};
  double max_y = -9, then_min_y = 9;
  for (int k = 0; k < 60; ++k) {
    StepWalkers(w, {}, L, CrowdParams{}, 0.1 * k, 0.1);
    max_y = std::max(max_y, w[0].p.y());
    if (k > 40) then_min_y = std::min(then_min_y, w[0].p.y());
  }
  EXPECT_GT(max_y, 0.6);
  EXPECT_LT(then_min_y, 0.0);  // on its way back
}

TEST(Crowd, WallsPushWalkersBack) {
  const SceneLayout L = EmptyRoom();  // floor y in [-4.5, 4.5]
  Walker w[1] = {CrossingWalker(0.0, 0.0, 4.6)};  // a turning point inside the wall
  double max_y = -9;
  for (int k = 0; k < 100; ++k) {
    StepWalkers(w, {}, L, CrowdParams{}, 0.1 * k, 0.1);
    max_y = std::max(max_y, w[0].p.y());
  }
  EXPECT_LT(max_y, 4.5 - 0.15);
}

}  // namespace
}  // namespace g2p::sim
