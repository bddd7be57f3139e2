// The iLQR solver and the controller: convergence, limits, warm starts, statuses, config.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "g2p/core/config.h"
#include "g2p/core/rng.h"
#include "g2p/grid/distance_field.h"
#include "g2p/mpc/ilqr.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/reference/scenes.h"

namespace g2p::mpc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct OpenProblem {
  UnicycleModel model{0.1};
  CostSum cost{CostsConfig{}, Footprint::Of(RobotDescription{}, 3)};
  std::vector<Control> lower = std::vector<Control>(30, Control(-0.2, -1.2));
  std::vector<Control> upper = std::vector<Control>(30, Control(0.8, 1.2));
  Problem problem;
  OpenProblem(const Eigen::Vector2d& goal) {
    cost.context().horizon = 30;
    cost.context().goal = goal;
    problem.model = &model;
    problem.cost = &cost;
    problem.lower = lower;
    problem.upper = upper;
  }
};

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

class ControllerTest : public ::testing::Test {
 protected:
  reference::Scene scene = reference::MakePersonScene(0.05);
  grid::DistanceField field{scene.grid};
};

TEST_F(ControllerTest, NaNInputGivesStopAndStatus) {
  MpcController mpc(MpcConfig{});
  for (int which = 0; which < 3; ++which) {
    Pose2 pose(1, 4, 0);
    Twist vel{0.2, 0.0};
    Eigen::Vector2d goal(9, 4);
    if (which == 0) pose.theta = kNaN;
    if (which == 1) vel.w = kNaN;
    if (which == 2) goal.y() = kNaN;
    const MpcResult& r = mpc.Solve(pose, vel, goal, field);
    EXPECT_EQ(r.status, MpcStatus::kInvalidInput) << which;
    EXPECT_EQ(r.command.v, 0.0);
    EXPECT_EQ(r.command.w, 0.0);
  }
  // recovers on the next valid input
  const MpcResult& r = mpc.Solve(Pose2(1, 4, 0), Twist{}, {9, 4}, field);
  EXPECT_EQ(r.status, MpcStatus::kOk) << ToString(r.solver.termination);
  EXPECT_GT(r.command.v, 0.1);
  EXPECT_EQ(r.planned_states.size(), 31u);
  EXPECT_EQ(r.planned_controls.size(), 30u);
  EXPECT_GT(r.term_costs[int(CostTerm::kGoal)], 0.0);
}

TEST_F(ControllerTest, CommandsRespectLimitsEvenTowardsAGoalBehind) {
  const RobotDescription robot;
  MpcController mpc(MpcConfig{}, robot);
  for (double yaw : {0.0, 1.5, 3.1, -2.0}) {
    mpc.Reset();
    const MpcResult& r = mpc.Solve(Pose2(5, 2, yaw), Twist{}, {2, 2}, field);
    EXPECT_TRUE(r.command.IsFinite());
    EXPECT_GE(r.command.v, robot.v_min);
    EXPECT_LE(r.command.v, robot.v_max);
    EXPECT_LE(std::abs(r.command.w), robot.w_max);
  }
}

TEST_F(ControllerTest, AccelerationLimitsBoundTheFirstCommand) {
  MpcConfig config;
  config.accel_limits = true;
  RobotDescription robot;
  robot.a_max = 0.5;
  robot.alpha_max = 1.0;
  MpcController mpc(config, robot);
  const MpcResult& r = mpc.Solve(Pose2(1, 2, 0), Twist{0.1, 0.0}, {9, 2}, field);
  EXPECT_LE(r.command.v, 0.1 + 0.5 * 0.1 + 1e-12);
  EXPECT_GT(r.command.v, 0.1);  // it does accelerate towards the goal
  EXPECT_LE(std::abs(r.command.w), 0.1 + 1e-12);
}

TEST_F(ControllerTest, WarmStartNeedsFewerIterations) {
  // a robot whose cold plan does not end at its speed bound after one iteration (with the default
  // v_max of 1 m/s it does: the projected gradient vanishes there and the cold solve stops)
  RobotDescription robot;
  robot.v_max = 0.8;
  MpcController mpc(MpcConfig{}, robot);
  const MpcResult& cold = mpc.Solve(Pose2(1, 4, 0), Twist{}, {9, 4}, field);
  const int cold_iterations = cold.solver.iterations;
  const Twist cmd = cold.command;
  // one step of the plan later, the shifted plan is almost optimal
  const State next = mpc.model().Step(State(1, 4, 0), Control(cmd.v, cmd.w));
  const MpcResult& warm = mpc.Solve(Pose2(next[0], next[1], next[2]), cmd, {9, 4}, field);
  EXPECT_LT(warm.solver.iterations, cold_iterations);
  EXPECT_LE(warm.solver.cost, warm.solver.initial_cost);
}

struct File {
  RobotDescription robot;
  MpcConfig mpc;
  template <class V>
  void Visit(V& v) {
    v("robot", robot);
    v("mpc", mpc);
  }
};

TEST(MpcConfigTest, ExampleFileParsesAndUnknownKeysNameTheKey) {
  const File f = LoadConfig<File>(std::string(G2P_SOURCE_DIR) + "/configs/mpc.yaml");
  EXPECT_EQ(f.mpc.horizon, 30);
  EXPECT_DOUBLE_EQ(f.robot.v_max, RobotDescription{}.v_max);
  EXPECT_EQ(f.mpc.footprint_circles, 3);
  try {
    ParseConfigString<File>("mpc: {costs: {goal: {wieght: 1}}}", "test.yaml");
    FAIL() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mpc.costs.goal.wieght"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseConfigString<File>("robot: {w_max: -1}"), Error);
  EXPECT_THROW(ParseConfigString<File>("robot: {v_max: .inf}"), Error);
  MpcConfig bad;
  bad.horizon = 1;
  EXPECT_THROW(MpcController{bad}, Error);
}

}  // namespace
}  // namespace g2p::mpc
