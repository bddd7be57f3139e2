#pragma once
/// IPOPT reference solver for the MPC problem (library g2p_mpc_reference; verification only, never
/// linked into g2p_mpc).
///
/// It solves the same discretized problem as IlqrSolver: the same exact unicycle, the same
/// CostSum (same context), the same per-step control boxes (as IPOPT variable bounds), by single
/// shooting over the 2T controls: the objective is the rolled-out cost, its gradient comes from
/// the adjoint recursion with the analytic Jacobians and cost gradients, and the Hessian is IPOPT's
/// limited-memory (L-BFGS) approximation.

#include <span>
#include <string>
#include <vector>

#include "g2p/mpc/ilqr.h"

namespace g2p::mpc::reference {

struct IpoptOptions {
  double tol = 1e-7;           // IPOPT's `tol` (scaled NLP error)
  int max_iterations = 300;    // IPOPT's `max_iter`
  double acceptable_tol = 1e-4; // IPOPT's `acceptable_tol`: the bilinear distance field is not
                                // C1 across cells, and L-BFGS can stall short of `tol` there
  int acceptable_iter = 10;     // IPOPT's `acceptable_iter`
  int lbfgs_memory = 20;       // limited_memory_max_history
  int print_level = 0;         // 0: silent
};

struct IpoptResult {
  bool success = false;        // Solve_Succeeded or Solved_To_Acceptable_Level
  std::string status;          // IPOPT's ApplicationReturnStatus, as text
  int iterations = 0;
  double cost = 0.0;           // final objective (same definition as IlqrResult::cost)
  double solve_ms = 0.0;
  Trajectory trajectory;       // the optimal controls and their rollout
};

/// Solves `problem` from `initial_guess` (T physical controls, clipped into the boxes).
/// Throws g2p::Error when the problem is malformed (sizes, missing model or cost).
IpoptResult SolveWithIpopt(const Problem& problem, std::span<const Control> initial_guess,
                           const IpoptOptions& options = {});

}  // namespace g2p::mpc::reference
