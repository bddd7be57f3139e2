#pragma once
/// iLQR against IPOPT on a scene (library g2p_mpc_reference): drive the closed loop with the
/// controller and, every `sample_every` cycles, solve that cycle's problem twice from the same
/// initial guess (the controller's warm start): once with IlqrSolver, once with IPOPT.

#include <vector>

#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/reference/ipopt_reference.h"
#include "g2p/mpc/reference/scenes.h"

namespace g2p::mpc::reference {

struct CycleComparison {
  int cycle = 0;
  double ilqr_cost = 0.0, ipopt_cost = 0.0, initial_cost = 0.0;
  double ilqr_ms = 0.0, ipopt_ms = 0.0;
  int ilqr_iterations = 0, ipopt_iterations = 0;
  bool ipopt_success = false;
  double gap_pct = 0.0;  // 100 (ilqr - ipopt) / |ipopt|; negative: iLQR found the lower cost
  bool collision_active = false;  // the collision term is part of the iLQR optimum's cost
};

struct SceneComparison {
  std::vector<CycleComparison> cycles;
  ClosedLoopResult closed_loop;
  double exact_min_clearance = 0.0;  // m, footprint vs the exact geometry along the closed loop
  double gap_pct_max = 0.0;
};

/// The smallest clearance of the footprint to the scene's exact geometry over poses[1..] (the
/// states the robot moved to).
double ExactMinClearance(const Scene& scene, const Footprint& footprint,
                         const std::vector<Pose2>& poses);

/// Runs the comparison on the one closed loop (RunClosedLoop; the first cycle is always sampled); with `max_samples` > 0 the closed loop
/// stops after that many samples. Throws g2p::Error on a bad config.
SceneComparison CompareOnScene(const Scene& scene, const MpcConfig& config, int sample_every = 10,
                               const IpoptOptions& ipopt = {},
                               const ClosedLoopOptions& loop = {}, int max_samples = 0,
                               const RobotDescription& robot = {});

}  // namespace g2p::mpc::reference
