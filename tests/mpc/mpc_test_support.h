#pragma once
// Shared by the mpc tests: an open problem (no obstacles, no field) the iLQR and IPOPT tests solve.

#include <Eigen/Core>

#include <vector>

#include "g2p/mpc/costs.h"
#include "g2p/mpc/ilqr.h"
#include "g2p/mpc/model.h"

namespace g2p::mpc::mpc_testing {

// 30 steps of 0.1 s towards `goal`, the default costs and robot, boxes v in [-0.2, 0.8], |w| <= 1.2
struct OpenProblem {
  UnicycleModel model{0.1};
  CostSum cost{CostsConfig{}, Footprint::Of(RobotDescription{}, 3)};
  std::vector<Control> lower = std::vector<Control>(30, Control(-0.2, -1.2));
  std::vector<Control> upper = std::vector<Control>(30, Control(0.8, 1.2));
  Problem problem;
  explicit OpenProblem(const Eigen::Vector2d& goal) {
    cost.context().horizon = 30;
    cost.context().goal = goal;
    problem.model = &model;
    problem.cost = &cost;
    problem.lower = lower;
    problem.upper = upper;
  }
};

}  // namespace g2p::mpc::mpc_testing
