// The `mpc.global_path` block and the carrot of PathFollower: lookahead along the path, the final
// goal at the end, progress that never goes back (a serpentine path passing near itself).

#include "g2p/mpc/global_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "g2p/core/config.h"
#include "g2p/core/error.h"

namespace g2p::mpc {
namespace {

TEST(PathFollower, CarrotIsLookaheadAlongThePath) {
  // an L: 4 m along x, then 3 m up
  PathFollower f({{0, 0}, {4, 0}, {4, 3}}, 1.5);
  EXPECT_DOUBLE_EQ(f.length(), 7.0);
  Eigen::Vector2d t = f.Target({0.0, 0.2});
  EXPECT_NEAR((t - Eigen::Vector2d(1.5, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(f.progress(), 0.0, 1e-12);
  // past the corner's arc length the carrot goes up the second leg
  t = f.Target({3.0, -0.3});
  EXPECT_NEAR(f.progress(), 3.0, 1e-12);
  EXPECT_NEAR((t - Eigen::Vector2d(4.0, 0.5)).norm(), 0.0, 1e-12);
  // within the lookahead of the end: the final goal
  t = f.Target({4.2, 1.8});
  EXPECT_NEAR((t - Eigen::Vector2d(4.0, 3.0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(f.PointAt(-1.0), Eigen::Vector2d(0, 0));
  EXPECT_EQ(f.PointAt(100.0), Eigen::Vector2d(4, 3));
  f.Reset();
  EXPECT_EQ(f.progress(), 0.0);
}

// a hairpin: out along y = 0, back along y = 1. At the turn the robot is as close to the way
// back as to the way out; the progress stays on the way out, then follows the way back
TEST(PathFollower, ProgressNeverGoesBack) {
  PathFollower f({{0, 0}, {6, 0}, {6, 1}, {0, 1}}, 1.0);
  f.Target({0.5, 0.0});
  EXPECT_NEAR(f.progress(), 0.5, 1e-12);
  // half-way between the legs, near the start: the way out wins (the way back's points are
  // beyond the search window)
  Eigen::Vector2d t = f.Target({1.0, 0.5});
  EXPECT_NEAR(f.progress(), 1.0, 1e-12);
  EXPECT_NEAR((t - Eigen::Vector2d(2.0, 0.0)).norm(), 0.0, 1e-12);
  // the robot falls behind: the progress stays where it was
  f.Target({0.2, 0.0});
  EXPECT_NEAR(f.progress(), 1.0, 1e-12);
  // up the path to the turn and round it
  for (double x = 1.0; x <= 6.0; x += 0.25) f.Target({x, 0.0});
  f.Target({6.0, 0.6});
  t = f.Target({5.0, 1.0});
  EXPECT_NEAR(f.progress(), 8.0, 1e-12);
  EXPECT_NEAR((t - Eigen::Vector2d(4.0, 1.0)).norm(), 0.0, 1e-12);
}

TEST(PathFollower, EdgeCases) {
  PathFollower empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.Target({1, 2}), Eigen::Vector2d(1, 2));
  PathFollower single({{3, 4}}, 1.0);
  EXPECT_EQ(single.Target({0, 0}), Eigen::Vector2d(3, 4));
  // repeated points (zero-length segments) are harmless
  PathFollower repeated({{0, 0}, {0, 0}, {2, 0}, {2, 0}}, 1.0);
  EXPECT_NEAR((repeated.Target({0, 0}) - Eigen::Vector2d(1, 0)).norm(), 0.0, 1e-12);
  EXPECT_THROW(PathFollower({}, 1.0), Error);
  EXPECT_THROW(PathFollower({{0, 0}}, 0.0), Error);
  EXPECT_THROW(PathFollower({{0, 0}}, std::nan("")), Error);
  EXPECT_THROW(PathFollower({{0, 0}, {std::nan(""), 0}}, 1.0), Error);
}

TEST(GlobalPathConfig, DefaultsOffAndParsesStrictly) {
  const GlobalPathConfig d;
  EXPECT_FALSE(d.enabled);  // policies drive as before unless their config opts in
  EXPECT_FALSE(d.allow_unknown);
  const grid::GlobalPlannerOptions o = d.planner();
  EXPECT_EQ(o.inflation_radius, d.inflation);
  EXPECT_EQ(o.cost_weight, d.cost_weight);
  EXPECT_EQ(o.cost_decay, d.cost_decay);
  EXPECT_FALSE(o.allow_unknown);
  const GlobalPathConfig c = ParseConfigString<GlobalPathConfig>(
      "enabled: true\nallow_unknown: true\ninflation: 0.3\nlookahead: 2.0\n");
  EXPECT_TRUE(c.enabled);
  EXPECT_TRUE(c.planner().allow_unknown);
  EXPECT_EQ(c.planner().inflation_radius, 0.3);
  EXPECT_EQ(c.lookahead, 2.0);
  EXPECT_THROW(ParseConfigString<GlobalPathConfig>("lookahead: 0\n"), Error);
  EXPECT_THROW(ParseConfigString<GlobalPathConfig>("inflation: -1\n"), Error);
  EXPECT_THROW(ParseConfigString<GlobalPathConfig>("inflaton: 0.3\n"), Error);
}

}  // namespace
}  // namespace g2p::mpc
