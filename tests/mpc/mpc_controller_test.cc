// The controller (MpcController): statuses, limits, warm starts, and its config.

#include "g2p/mpc/mpc_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "g2p/core/config.h"
#include "g2p/grid/distance_field.h"
#include "g2p/mpc/reference/scenes.h"

namespace g2p::mpc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
