// Closed loop with the kinematic model: the robot reaches the goal, keeps the margin and sends
// only commands inside the limits, on the person scene and on a map_server map file; on
// the maps the tests make (a maze, pillars, an unknown doorway), with and without the global path.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "g2p/grid/distance_field.h"
#include "g2p/grid/map_io.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/reference/scenes.h"
#include "../grid/test_maps.h"

namespace g2p::mpc {
namespace {

void ExpectCommandsInLimits(const ClosedLoopResult& r, const Limits& lim) {
  for (const Twist& c : r.commands) {
    ASSERT_TRUE(c.IsFinite());
    EXPECT_GE(c.v, lim.v_min);
    EXPECT_LE(c.v, lim.v_max);
    EXPECT_LE(std::abs(c.w), lim.w_max);
  }
  for (const MpcStatus s : r.statuses)
    EXPECT_TRUE(s == MpcStatus::kOk || s == MpcStatus::kNotConverged) << ToString(s);
}

TEST(ClosedLoopTest, PassesAPersonOnTheStraightLine) {
  const reference::Scene scene = reference::MakePersonScene(0.05);
  ASSERT_NEAR((scene.goal - scene.start.translation()).norm(), 8.0, 1e-12);
  const grid::DistanceField field(scene.grid);
  const MpcConfig config;
  MpcController mpc(config);
  const ClosedLoopResult r = RunClosedLoop(mpc, scene.start, scene.goal, field);
  EXPECT_TRUE(r.reached);
  EXPECT_LE(r.final_distance, 0.2);
  ExpectCommandsInLimits(r, mpc.limits());
  // clearance against the exact geometry (walls and the 0.3 m person), every pose
  const Footprint fp = mpc.cost().collision().footprint();
  double min_clearance = std::numeric_limits<double>::infinity();
  double max_lateral = 0.0;
  for (const Pose2& p : r.poses) {
    min_clearance = std::min(min_clearance, scene.FootprintClearance(fp, State(p.x, p.y, p.theta)));
    max_lateral = std::max(max_lateral, std::abs(p.y - 4.0));
  }
  EXPECT_GE(min_clearance, config.costs.collision.margin);
  // it went around the person (0.3 m + 0.27 m footprint + 0.1 m margin) rather than through
  EXPECT_GT(max_lateral, 0.3 + fp.radius + config.costs.collision.margin);
  std::printf("person scene: %zu steps, final distance %.3f m, min clearance %.3f m\n",
              r.commands.size(), r.final_distance, min_clearance);
}

// The real-time iteration budget: a cold cycle may run to solver.max_iterations, a warm one stops
// at warm_max_iterations (candidate solves at candidates.max_iterations) and reports
// kNotConverged when it does; the capped controller still gets around the person.
TEST(ClosedLoopTest, WarmCyclesKeepTheirIterationBudget) {
  const reference::Scene scene = reference::MakePersonScene(0.05);
  const grid::DistanceField field(scene.grid);
  MpcConfig config;
  config.warm_max_iterations = 3;
  config.candidates.max_iterations = 2;
  MpcController mpc(config);
  Pose2 pose = scene.start;
  Twist velocity;
  int capped = 0, cycles = 0;
  const Footprint fp = mpc.cost().collision().footprint();
  double min_clearance = std::numeric_limits<double>::infinity();
  for (; cycles < 600 && (pose.translation() - scene.goal).norm() > 0.1; ++cycles) {
    const MpcResult& r = mpc.Solve(pose, velocity, scene.goal, field);
    if (cycles > 0) {
      EXPECT_LE(r.solver.iterations, r.candidate_won ? 2 : 3) << "cycle " << cycles;
    }
    if (cycles > 0 && r.status == MpcStatus::kNotConverged) {
      EXPECT_EQ(r.solver.iterations, r.candidate_won ? 2 : 3);
      ++capped;
    }
    const State next = mpc.model().Step(State(pose.x, pose.y, pose.theta),
                                        Control(r.command.v, r.command.w));
    pose = Pose2(next[0], next[1], WrapAngle(next[2]));
    velocity = r.command;
    min_clearance = std::min(min_clearance, scene.FootprintClearance(fp, next));
  }
  EXPECT_GT(capped, 0) << "a budget of 3 iterations should bind somewhere on this scene";
  EXPECT_LE((pose.translation() - scene.goal).norm(), 0.2);
  EXPECT_GE(min_clearance, config.costs.collision.margin);
}

// exact distance from p to the nearest occupied cell (as a square), m
double OccupiedDistance(const grid::OccupancyGrid& g, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  const double h = 0.5 * g.resolution();
  for (int cy = 0; cy < g.height(); ++cy)
    for (int cx = 0; cx < g.width(); ++cx) {
      if (g.at(cx, cy) < 65) continue;
      const Eigen::Vector2d q = (p - g.CellCenter(cx, cy)).cwiseAbs() - Eigen::Vector2d(h, h);
      best = std::min(best, q.cwiseMax(0.0).norm());
    }
  return best;
}

TEST(ClosedLoopTest, DrivesAcrossAMapServerMap) {
  // tests/mpc/data/room.yaml: a 10 x 8 m room (walls 0.1 m), a 0.3 m person at (5, 4.1), a
  // 1.2 x 0.8 m box at (3, 2), a 2 x 0.6 m shelf at (7, 6.5); written with grid::SaveMap
  const grid::OccupancyGrid map =
      grid::LoadMap(std::string(G2P_SOURCE_DIR) + "/tests/mpc/data/room.yaml");
  ASSERT_EQ(map.width(), 204);
  const grid::DistanceField field(map);
  const MpcConfig config;
  MpcController mpc(config);
  const Pose2 start(1.0, 4.0, 0.0);
  const Eigen::Vector2d goal(9.0, 4.0);
  const ClosedLoopResult r = RunClosedLoop(mpc, start, goal, field);
  EXPECT_TRUE(r.reached);
  EXPECT_LE(r.final_distance, 0.2);
  ExpectCommandsInLimits(r, mpc.limits());
  const Footprint fp = mpc.cost().collision().footprint();
  double min_clearance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < r.poses.size(); i += 1) {
    const Pose2 X(r.poses[i].x, r.poses[i].y, r.poses[i].theta);
    for (int c = 0; c < fp.count; ++c)
      min_clearance =
          std::min(min_clearance, OccupiedDistance(map, X.TransformPoint(fp.centers[c])) - fp.radius);
  }
  EXPECT_GE(min_clearance, config.costs.collision.margin);
  std::printf("map scene: %zu steps, final distance %.3f m, min clearance %.3f m\n",
              r.commands.size(), r.final_distance, min_clearance);
}

}  // namespace
}  // namespace g2p::mpc

namespace g2p::mpc {
namespace {

// SetSpeedCap: the plan's forward speed stays under the cap; above it the controller brakes as
// hard as the acceleration limit allows (never an empty box); +inf lifts the cap again
TEST(ClosedLoopTest, SpeedCapBoundsTheCommandAndBrakesFromAbove) {
  const reference::Scene scene = reference::MakePersonScene(0.05);
  const grid::DistanceField field(scene.grid);
  MpcConfig config;
  RobotDescription robot;
  robot.v_max = 1.4;
  MpcController mpc(config, robot);
  mpc.SetSpeedCap(0.3);
  Pose2 pose = scene.start;
  Twist velocity;
  for (int cycle = 0; cycle < 30; ++cycle) {
    const MpcResult& r = mpc.Solve(pose, velocity, scene.goal, field);
    ASSERT_TRUE(r.command.IsFinite());
    EXPECT_LE(r.command.v, 0.3 + 1e-9) << "cycle " << cycle;
    const State next = mpc.model().Step(State(pose.x, pose.y, pose.theta),
                                        Control(r.command.v, r.command.w));
    pose = Pose2(next[0], next[1], WrapAngle(next[2]));
    velocity = r.command;
  }
  EXPECT_GT(velocity.v, 0.25);  // it still drives, at the cap
  // from 1.2 m/s under a 0.3 m/s cap: one step of the deceleration limit, no more
  config.accel_limits = true;
  MpcController fast(config, robot);
  fast.SetSpeedCap(0.3);
  const MpcResult& braking = fast.Solve(scene.start, Twist{1.2, 0.0}, scene.goal, field);
  ASSERT_TRUE(braking.command.IsFinite());
  EXPECT_NEAR(braking.command.v, 1.2 - robot.a_max * robot.dt, 1e-6);
  fast.SetSpeedCap(std::numeric_limits<double>::infinity());
  EXPECT_GT(fast.Solve(scene.start, Twist{1.2, 0.0}, scene.goal, field).command.v, 0.3);
}

}  // namespace
}  // namespace g2p::mpc

namespace g2p::mpc {
namespace {

namespace test_maps = grid::test_maps;

// the maps through the project's map writer and reader, as `mpc plan` reads them
grid::OccupancyGrid MapFile(const grid::OccupancyGrid& grid, const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(G2P_BINARY_DIR) / "tmp" / "mpc_closed_loop" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return test_maps::ThroughMapFile(grid, dir.string(), name);
}

// stops the loop when the robot has moved less than 0.2 m in the last 10 s: it stalled
struct StallWatch {
  std::vector<Eigen::Vector2d> positions;
  bool stalled = false;
  ClosedLoopObserver Observer() {
    return [this](const ClosedLoopCycle& c) {
      positions.push_back(c.pose->translation());
      const size_t n = positions.size();
      if (n > 100 && (positions[n - 1] - positions[n - 101]).norm() < 0.2) stalled = true;
      return !stalled;
    };
  }
};

// The acceptance test: through the maze the MPC alone runs into wall B from below and
// stays there (a local minimum: the goal is straight above, the way round 12 m back); following
// the global path it reaches the goal.
TEST(ClosedLoopOnMap, TheGlobalPathGetsThroughTheMazeWhereTheMpcAloneStalls) {
  const grid::OccupancyGrid maze = MapFile(test_maps::MakeMaze(), "maze");
  const grid::DistanceField field(maze, grid::MapFieldOptions());
  MpcConfig config;
  config.global_path.enabled = true;
  MpcController guided(config);
  ClosedLoopOptions loop;
  loop.max_steps = 900;
  StallWatch watch;
  const MapRunResult with =
      RunClosedLoopOnMap(guided, maze, field, test_maps::kMazeStart, test_maps::kMazeGoal, loop,
                         watch.Observer());
  ASSERT_TRUE(with.path.ok()) << with.path.message;
  EXPECT_TRUE(with.followed_path);
  EXPECT_TRUE(with.loop.reached);
  EXPECT_FALSE(watch.stalled);
  EXPECT_GE(with.loop.min_clearance, config.costs.collision.margin);
  ExpectCommandsInLimits(with.loop, guided.limits());
  config.global_path.enabled = false;
  MpcController alone(config);
  StallWatch watch_alone;
  const MapRunResult without =
      RunClosedLoopOnMap(alone, maze, field, test_maps::kMazeStart, test_maps::kMazeGoal, loop,
                         watch_alone.Observer());
  EXPECT_FALSE(without.followed_path);
  EXPECT_FALSE(without.loop.reached);
  EXPECT_TRUE(watch_alone.stalled);
  // stuck in the middle corridor, under the goal
  const Eigen::Vector2d stuck = without.loop.poses.back().translation();
  EXPECT_GT(stuck.y(), 2.7);
  EXPECT_LT(stuck.y(), 5.1);
  EXPECT_GE(without.loop.min_clearance, config.costs.collision.margin);
  std::printf("maze: with the global path (%.1f m) reached in %zu steps; the MPC alone stalled "
              "at (%.2f, %.2f) after %zu steps, %.2f m from the goal\n",
              with.path.length, with.loop.commands.size(), stuck.x(), stuck.y(),
              without.loop.commands.size(), without.loop.final_distance);
}

TEST(ClosedLoopOnMap, ThroughThePillars) {
  const grid::OccupancyGrid pillars = MapFile(test_maps::MakePillars(), "pillars");
  const grid::DistanceField field(pillars, grid::MapFieldOptions());
  MpcConfig config;
  config.global_path.enabled = true;
  MpcController mpc(config);
  const MapRunResult r = RunClosedLoopOnMap(mpc, pillars, field, Pose2(0.8, 2.25, 0.0),
                                            Eigen::Vector2d(9.0, 3.75));
  ASSERT_TRUE(r.path.ok()) << r.path.message;
  EXPECT_TRUE(r.loop.reached);
  EXPECT_GE(r.loop.min_clearance, config.costs.collision.margin);
}

// unknown cells are lethal on a map file: the robot goes round by the known opening; with
// allow_unknown it drives through the unknown doorway; with the known opening closed there is no
// path, said before the loop runs
TEST(ClosedLoopOnMap, UnknownIsLethalUnlessAllowed) {
  const grid::OccupancyGrid door = MapFile(test_maps::MakeUnknownDoor(), "door");
  const Pose2 start(test_maps::kUnknownStart.x(), test_maps::kUnknownStart.y(), 0.0);
  MpcConfig config;
  config.global_path.enabled = true;
  MpcController lethal(config);
  const MapRunResult round = RunClosedLoopOnMap(
      lethal, door, grid::DistanceField(door, grid::MapFieldOptions(false)), start,
      test_maps::kUnknownGoal);
  ASSERT_TRUE(round.loop.reached);
  double lowest = 10.0;
  for (const Pose2& p : round.loop.poses)
    if (std::abs(p.x - 5.0) < 0.3) lowest = std::min(lowest, p.y);
  EXPECT_LT(lowest, 1.6);
  config.global_path.allow_unknown = true;
  MpcController through(config);
  const MapRunResult straight = RunClosedLoopOnMap(
      through, door, grid::DistanceField(door, grid::MapFieldOptions(true)), start,
      test_maps::kUnknownGoal);
  ASSERT_TRUE(straight.loop.reached);
  EXPECT_LT(straight.loop.commands.size(), round.loop.commands.size());
  const grid::OccupancyGrid closed = MapFile(test_maps::MakeUnknownDoor(false), "closed");
  const MapRunResult none = RunClosedLoopOnMap(
      lethal, closed, grid::DistanceField(closed, grid::MapFieldOptions(false)), start,
      test_maps::kUnknownGoal);
  EXPECT_EQ(none.path.status, grid::PathStatus::kNoPath);
  EXPECT_FALSE(none.followed_path);
  EXPECT_FALSE(none.loop.reached);
  EXPECT_EQ(none.loop.poses.size(), 1u);
  EXPECT_TRUE(none.loop.commands.empty());
}

}  // namespace
}  // namespace g2p::mpc
