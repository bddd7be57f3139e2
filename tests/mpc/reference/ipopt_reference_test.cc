#include "g2p/mpc/reference/ipopt_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "g2p/mpc/ilqr.h"
#include "g2p_test_support.h"
#include "../mpc_test_support.h"

namespace g2p::mpc::reference {
namespace {

// the goal cost alone, no obstacles: a smooth problem both solvers must agree on
using mpc_testing::OpenProblem;

TEST(IpoptReferenceTest, AgreesWithIlqrOnAnOpenProblemInsideTheBoxes) {
  OpenProblem p({2.0, 1.0});
  const std::vector<Control> guess(30, Control(0.0, 0.0));
  const IpoptResult r = SolveWithIpopt(p.problem, guess);
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_GT(r.iterations, 0);
  ASSERT_EQ(r.trajectory.u.size(), 30u);
  ASSERT_EQ(r.trajectory.x.size(), 31u);
  for (const Control& u : r.trajectory.u) {
    EXPECT_GE(u[0], -0.2 - 1e-9);
    EXPECT_LE(u[0], 0.8 + 1e-9);
    EXPECT_LE(std::abs(u[1]), 1.2 + 1e-9);
  }
  // the reported cost is the rolled-out cost of the returned controls, below the guess's
  Trajectory check = r.trajectory;
  EXPECT_NEAR(Rollout(p.problem, &check), r.cost, 1e-6 * (1 + std::abs(r.cost)));
  Trajectory start(30);
  const double initial = Rollout(p.problem, &start);
  EXPECT_LT(r.cost, initial);
  // and iLQR from the same guess lands on the same optimum (within 1 %)
  IlqrSolver solver(30);
  Trajectory ilqr(30);
  const IlqrResult ir = solver.Solve(IlqrOptions{}, p.problem, &ilqr);
  ASSERT_TRUE(Usable(ir.termination)) << ToString(ir.termination);
  EXPECT_NEAR(ir.cost, r.cost, 0.01 * std::abs(r.cost));
}

TEST(IpoptReferenceTest, MalformedProblemsAreErrors) {
  using test_support::ErrorOf;
  OpenProblem p({2.0, 1.0});
  const std::vector<Control> guess(30, Control(0.0, 0.0));
  Problem no_cost = p.problem;
  no_cost.cost = nullptr;
  EXPECT_NE(ErrorOf([&] { SolveWithIpopt(no_cost, guess); }).find("needs a model and a cost"),
            std::string::npos);
  const std::vector<Control> short_guess(10, Control(0.0, 0.0));
  EXPECT_NE(ErrorOf([&] { SolveWithIpopt(p.problem, short_guess); })
                .find("30 lower, 30 upper bounds and 10 initial controls must match"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p::mpc::reference
