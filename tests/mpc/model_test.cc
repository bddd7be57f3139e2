// The unicycle the MPC plans with: the exact arc discretization, its Jacobians, its limits.

#include "g2p/mpc/model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "g2p_test_support.h"

namespace g2p::mpc {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(UnicycleModelTest, StraightLineAndTurnInPlace) {
  const UnicycleModel m(0.1);
  EXPECT_EQ(m.dt(), 0.1);
  const State x(1.0, 2.0, kPi / 2);
  const State straight = m.Step(x, Control(0.5, 0.0));
  EXPECT_NEAR(straight.x(), 1.0, 1e-12);
  EXPECT_NEAR(straight.y(), 2.05, 1e-12);
  EXPECT_NEAR(straight.z(), kPi / 2, 1e-12);
  const State spin = m.Step(x, Control(0.0, 1.0));
  EXPECT_NEAR((spin.head<2>() - x.head<2>()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(spin.z(), kPi / 2 + 0.1, 1e-12);
}

TEST(UnicycleModelTest, StepIsTheExactCircularArc) {
  // v = 1, w = 1 from the origin facing +x: the robot drives on the circle of radius 1 around
  // (0, 1); after t it is at (sin t, 1 - cos t) facing t
  const UnicycleModel m(0.5);
  State x = State::Zero();
  for (int i = 1; i <= 6; ++i) {
    x = m.Step(x, Control(1.0, 1.0));
    const double t = 0.5 * i;
    EXPECT_NEAR(x.x(), std::sin(t), 1e-12) << i;
    EXPECT_NEAR(x.y(), 1.0 - std::cos(t), 1e-12) << i;
    EXPECT_NEAR(x.z(), t, 1e-12) << i;
  }
  // exact for a held control: two steps of dt are one step of 2 dt
  const State x0(0.3, -0.2, 0.7);
  const Control u(0.8, -0.9);
  const State twice = UnicycleModel(0.1).Step(UnicycleModel(0.1).Step(x0, u), u);
  EXPECT_LT((twice - UnicycleModel(0.2).Step(x0, u)).norm(), 1e-12);
}

TEST(UnicycleModelTest, SmoothThroughZeroYawRate) {
  // the series branch for |w dt / 2| < 1e-3 meets the closed form without a jump
  const UnicycleModel m(0.1);
  const State x(0.0, 0.0, 0.3);
  for (double w : {1.9e-2, 1.99e-2, 2.01e-2, 2.1e-2, 1e-4, -1e-4, -2.01e-2}) {
    const State a = m.Step(x, Control(0.6, w));
    const double r = 0.6 / w;  // the arc's exact end point
    const double ex = r * (std::sin(0.3 + w * 0.1) - std::sin(0.3));
    const double ey = -r * (std::cos(0.3 + w * 0.1) - std::cos(0.3));
    EXPECT_NEAR(a.x(), ex, 1e-9) << w;
    EXPECT_NEAR(a.y(), ey, 1e-9) << w;
  }
}

TEST(UnicycleModelTest, JacobiansMatchCentralDifferences) {
  const UnicycleModel m(0.1);
  for (const auto& [x, u] : {std::pair{State(1.0, -2.0, 0.4), Control(0.7, 0.9)},
                             std::pair{State(-3.0, 0.5, -2.5), Control(-0.2, -1.2)},
                             std::pair{State(0.0, 0.0, 3.0), Control(0.5, 1e-5)},
                             std::pair{State(2.0, 2.0, 0.0), Control(0.0, 0.0)}}) {
    StateMatrix A;
    InputMatrix B;
    const State f = m.Linearize(x, u, &A, &B);
    EXPECT_LT((f - m.Step(x, u)).norm(), 1e-15);
    const double h = 1e-6;
    for (int j = 0; j < kNx; ++j) {
      State xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      const State col = (m.Step(xp, u) - m.Step(xm, u)) / (2 * h);
      EXPECT_LT((A.col(j) - col).norm(), 1e-7) << "A col " << j << " at u = " << u.transpose();
    }
    for (int j = 0; j < kNu; ++j) {
      Control up = u, um = u;
      up[j] += h;
      um[j] -= h;
      const State col = (m.Step(x, up) - m.Step(x, um)) / (2 * h);
      EXPECT_LT((B.col(j) - col).norm(), 1e-7) << "B col " << j << " at u = " << u.transpose();
    }
  }
}

TEST(UnicycleModelTest, RejectsABadTimeStep) {
  using test_support::ErrorOf;
  for (double dt : {0.0, -0.1, std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::quiet_NaN()})
    EXPECT_NE(ErrorOf([&] { UnicycleModel m(dt); }).find("dt must be > 0 and finite"),
              std::string::npos)
        << dt;
}

TEST(LimitsTest, AreTheRobotsWithTheAccelerationSwitch) {
  RobotDescription robot;
  robot.v_min = -0.1;
  robot.v_max = 1.3;
  robot.w_max = 0.9;
  robot.a_max = 0.7;
  robot.alpha_max = 2.0;
  const Limits l = Limits::Of(robot, true);
  EXPECT_EQ(l.v_min, -0.1);
  EXPECT_EQ(l.v_max, 1.3);
  EXPECT_EQ(l.w_max, 0.9);
  EXPECT_EQ(l.a_max, 0.7);
  EXPECT_EQ(l.alpha_max, 2.0);
  EXPECT_TRUE(l.accel_enabled);
  EXPECT_FALSE(Limits::Of(robot, false).accel_enabled);
}

}  // namespace
}  // namespace g2p::mpc
