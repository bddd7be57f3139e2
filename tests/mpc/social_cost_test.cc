// The extensible cost context: a term added at run time (the social term) reads the people the
// caller sets, and the controller then keeps out of their personal zone; callers that set no
// people see no change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "g2p/grid/distance_field.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/reference/scenes.h"

namespace g2p::mpc {
namespace {

const RobotDescription kRobot;  // the default robot every controller here plans for

// an empty 10 x 8 m room: the straight line from (1, 4) to (9, 4) runs through (5, 4)
reference::Scene EmptyRoom() {
  reference::Scene s = reference::MakeRoom(10.0, 8.0, {}, 0.05);
  s.start = Pose2(1.0, 4.0, 0.0);
  s.goal = Eigen::Vector2d(9.0, 4.0);
  return s;
}

double MinDistance(const ClosedLoopResult& r, const PersonState& p, double dt) {
  double m = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < r.poses.size(); ++i)
    m = std::min(m, (r.poses[i].translation() - (p.position + p.velocity * (dt * i))).norm());
  return m;
}

TEST(SocialCost, GradientMatchesFiniteDifferences) {
  SocialCost term({20.0, 1.2});
  CostContext ctx;
  const PersonState people[] = {{{1.0, 0.5}, {0.2, -0.1}}, {{0.3, -0.4}, {0.0, 0.0}}};
  ctx.people = people;
  const State x(0.6, 0.2, 0.3);
  const Control u(0.5, 0.1);
  StageQuadratic q;
  q.SetZero();
  term.Accumulate(x, u, 3, ctx, &q);
  EXPECT_NEAR(q.l, term.Value(x, u, 3, ctx), 1e-12);
  ASSERT_GT(q.l, 0.0);
  for (int i = 0; i < 3; ++i) {
    State a = x, b = x;
    a[i] -= 1e-6;
    b[i] += 1e-6;
    EXPECT_NEAR(q.lx[i], (term.Value(b, u, 3, ctx) - term.Value(a, u, 3, ctx)) / 2e-6, 1e-5) << i;
  }
  const Eigen::Matrix2d h = q.lxx.topLeftCorner(2, 2);
  EXPECT_GE(h.eigenvalues().real().minCoeff(), -1e-12);
  // nobody inside the zone: no cost
  const PersonState far[] = {{{50.0, 50.0}, {0.0, 0.0}}};
  ctx.people = far;
  EXPECT_EQ(term.Value(x, u, 0, ctx), 0.0);
}

TEST(SocialCost, TheControllerKeepsOutOfThePersonalZone) {
  const reference::Scene scene = EmptyRoom();
  const grid::DistanceField field(scene.grid);
  const PersonState person{{5.0, 4.05}, {0.0, 0.0}};  // on the straight line (not in the grid)
  const MpcConfig config;
  MpcController plain(config);
  const ClosedLoopResult a = RunClosedLoop(plain, scene.start, scene.goal, field);
  // the people alone change nothing while no term reads them
  MpcController unread(config);
  unread.SetPeople({&person, 1});
  const ClosedLoopResult b = RunClosedLoop(unread, scene.start, scene.goal, field);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (size_t i = 0; i < a.poses.size(); ++i) EXPECT_EQ(a.poses[i].y, b.poses[i].y);
  EXPECT_LT(MinDistance(a, person, kRobot.dt), 0.2);  // drives through where the person stands
  MpcController social(config);
  social.AddTerm(std::make_unique<SocialCost>(SocialCostConfig{20.0, 1.2}));
  social.SetPeople({&person, 1});
  const ClosedLoopResult c = RunClosedLoop(social, scene.start, scene.goal, field);
  EXPECT_TRUE(c.reached);
  EXPECT_GT(MinDistance(c, person, kRobot.dt), 1.0);
}

TEST(SocialCost, PredictsAWalkingPerson) {
  // a person crossing the line from below at 0.5 m/s meets the robot mid-room
  const reference::Scene scene = EmptyRoom();
  const grid::DistanceField field(scene.grid);
  const PersonState walker{{5.0, 1.0}, {0.0, 0.5}};
  const MpcConfig config;
  MpcController social(config);
  social.AddTerm(std::make_unique<SocialCost>(SocialCostConfig{20.0, 1.2}));
  // the caller updates the people every cycle (here: from the known walk)
  ClosedLoopOptions loop;
  int cycle = 0;
  const auto update = [&](const ClosedLoopCycle& c) {
    cycle = c.cycle + 1;
    const PersonState now{walker.position + walker.velocity * (kRobot.dt * cycle), walker.velocity};
    social.SetPeople({&now, 1});
    return true;
  };
  social.SetPeople({&walker, 1});
  const ClosedLoopResult r = RunClosedLoop(social, scene.start, scene.goal, field, loop, update);
  EXPECT_TRUE(r.reached);
  EXPECT_GT(MinDistance(r, walker, kRobot.dt), 0.9);
}

}  // namespace
}  // namespace g2p::mpc
