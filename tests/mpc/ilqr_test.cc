// The iLQR solver: convergence, limits, statuses, the box QP (the controller is tested in
// mpc_controller_test.cc).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "g2p/core/config.h"
#include "g2p/core/rng.h"
#include "g2p/grid/distance_field.h"
#include "g2p/mpc/ilqr.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/reference/scenes.h"
#include "mpc_test_support.h"

namespace g2p::mpc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using mpc_testing::OpenProblem;

TEST(IlqrTest, ConvergesTowardsAGoalWithoutObstacles) {
  OpenProblem p({2.0, 1.0});
  IlqrSolver solver(30);
  Trajectory traj(30);
  const IlqrResult r = solver.Solve(IlqrOptions{}, p.problem, &traj);
  EXPECT_TRUE(Usable(r.termination)) << ToString(r.termination);
  EXPECT_NE(r.termination, Termination::kMaxIterations);
  EXPECT_LT(r.cost, r.initial_cost);
  EXPECT_GT(r.iterations, 0);
  // the plan ends near the goal (2.24 m away, 3 s at <= 0.8 m/s) and respects the boxes
  EXPECT_LT((traj.x.back().head<2>() - Eigen::Vector2d(2.0, 1.0)).norm(), 0.3);
  for (const Control& u : traj.u) {
    EXPECT_GE(u[0], -0.2);
    EXPECT_LE(u[0], 0.8);
    EXPECT_LE(std::abs(u[1]), 1.2);
  }
  // the reported cost is the cost of the returned trajectory
  Trajectory check = traj;
  EXPECT_NEAR(Rollout(p.problem, &check), r.cost, 1e-9);
}

TEST(IlqrTest, SaturatesSpeedTowardsADistantGoal) {
  OpenProblem p({20.0, 0.0});
  IlqrSolver solver(30);
  Trajectory traj(30);
  solver.Solve(IlqrOptions{}, p.problem, &traj);
  // full speed ahead, never above the limit
  EXPECT_GT(traj.u[0][0], 0.75);
  EXPECT_LE(traj.u[0][0], 0.8);
}

TEST(IlqrTest, RejectsMalformedProblems) {
  OpenProblem p({2.0, 0.0});
  IlqrSolver solver(30);
  Trajectory traj(30);
  p.lower[3] = Control(1.0, 0.0);  // lower > upper
  EXPECT_EQ(solver.Solve(IlqrOptions{}, p.problem, &traj).termination,
            Termination::kInvalidProblem);
  OpenProblem q({2.0, 0.0});
  q.problem.x0 = State(kNaN, 0, 0);
  EXPECT_EQ(solver.Solve(IlqrOptions{}, q.problem, &traj).termination,
            Termination::kInvalidProblem);
  Trajectory short_traj(10);
  OpenProblem s({2.0, 0.0});
  EXPECT_EQ(solver.Solve(IlqrOptions{}, s.problem, &short_traj).termination,
            Termination::kInvalidProblem);
}

TEST(IlqrTest, NonFiniteCostIsAStatus) {
  OpenProblem p({kNaN, 0.0});
  IlqrSolver solver(30);
  Trajectory traj(30);
  const IlqrResult r = solver.Solve(IlqrOptions{}, p.problem, &traj);
  EXPECT_EQ(r.termination, Termination::kNonFinite);
  EXPECT_FALSE(Usable(r.termination));
}

TEST(IlqrTest, BoxQpMatchesBruteForce) {
  Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    // a random convex 2-D QP over a random box containing 0
    Eigen::Matrix2d L;
    L << rng.Uniform(0.1, 2), 0, rng.Uniform(-1, 1), rng.Uniform(0.1, 2);
    const Eigen::Matrix2d H = L * L.transpose();
    const Control g(rng.Uniform(-3, 3), rng.Uniform(-3, 3));
    const Control lo(-rng.Uniform(0, 1), -rng.Uniform(0, 1)), hi(rng.Uniform(0, 1), rng.Uniform(0, 1));
    bool free[2];
    const Control d = SolveBoxQp(H, g, lo, hi, free);
    ASSERT_TRUE((d.array() >= lo.array() - 1e-12).all() && (d.array() <= hi.array() + 1e-12).all());
    const auto f = [&](const Control& x) { return 0.5 * x.dot(H * x) + g.dot(x); };
    double best = 1e300;
    for (int i = 0; i <= 200; ++i)
      for (int j = 0; j <= 200; ++j) {
        const Control x(lo[0] + (hi[0] - lo[0]) * i / 200.0, lo[1] + (hi[1] - lo[1]) * j / 200.0);
        best = std::min(best, f(x));
      }
    EXPECT_LE(f(d), best + 1e-12) << trial;
    for (int i = 0; i < 2; ++i)
      EXPECT_EQ(free[i], d[i] > lo[i] && d[i] < hi[i]) << trial;
  }
}

}  // namespace
}  // namespace g2p::mpc
