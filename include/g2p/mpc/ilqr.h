#pragma once
/// Iterative LQR for the unicycle, following Trajax's `ilqr` (google/trajax, optimizers.py):
///
/// - quadratize the full cost (Hessians in x and u and the x-u cross term), linearize the dynamics;
/// - backward pass: the time-varying LQR (Riccati) recursion on that model; Q_uu is regularized
///   (mu I added, mu grown tenfold until its Cholesky factorization succeeds, Levenberg-Marquardt
///   style) where Trajax solves it directly;
/// - forward pass: line search on the closed-loop rollout u = U + alpha k + K (x_new - x), alpha
///   halved from alpha_0 down to alpha_min, a step kept only on a strict cost decrease (a NaN cost
///   counts as no decrease);
/// - stop on: max_iterations, gradient norm (costate gradient) below
///   max(grad_norm_threshold, relative_grad_norm_threshold * (1 + |g_0|)), objective step below
///   obj_step_threshold * (1 + |J|), control step below inputs_step_threshold * (1 + |U|), or a
///   line search that found no decrease (alpha < alpha_min).
///
/// Control limits: per-step boxes lo_t <= u_t <= hi_t handled inside the backward pass, as in
/// control-limited DDP (Tassa, Mansard, Todorov, ICRA 2014; Crocoddyl's BoxDDP): at each step the
/// feedforward k solves the 2-D box QP  min 0.5 du' Q_uu du + Q_u' du, lo - u <= du <= hi - u
/// (exactly, by enumerating its active sets), the feedback K is zero on the clamped components,
/// the forward pass clamps u into the box, and the gradient-norm test uses the projected
/// gradient. Why not the two alternatives named in the issue:
/// - tanh squashing (u = c + h tanh z): with bounds active at the optimum z saturates, its
///   Hessian turns indefinite (the tanh'' term) and iterates cannot leave it (it stopped short of
///   IPOPT's optimum: docs/BENCHMARKS.md, the iLQR section);
/// - Trajax's augmented-Lagrangian `constrained_ilqr` needs several inner iLQR solves per 10 Hz
///   cycle (1 ms budget) and meets the bounds only at convergence, so an early stop could command
///   outside the limits.
/// The box-QP keeps every iterate feasible (a stopped solve still gives a valid command) and is
/// one solve per cycle. Everything else (full Hessians, line search, stopping rules) is Trajax's.

#include <span>
#include <string_view>
#include <vector>

#include "g2p/mpc/costs.h"
#include "g2p/mpc/model.h"

namespace g2p::mpc {

/// Solver options (Trajax's names and defaults where Trajax has them).
struct IlqrOptions {
  int max_iterations = 100;                  // trajax default
  double grad_norm_threshold = 1e-4;         // trajax default: stop when |dJ/dz| is this small
  double relative_grad_norm_threshold = 0.0; // trajax default (off)
  double obj_step_threshold = 1e-8;          // trajax: 0; relative |dJ| this small is converged
  double inputs_step_threshold = 0.0;        // trajax default (off)
  double alpha_0 = 1.0;                      // trajax default: try the full Newton step first
  double alpha_min = 5e-5;                   // trajax default: smallest line-search step
  double regularization_min = 1e-9;          // always on Q_uu's diagonal (degenerate boxes)
  double regularization_max = 1e8;           // give up the backward pass above this
  // Levenberg-Marquardt schedule of the backward pass: when Q_uu is not positive definite, mu
  // goes to max(increase * mu, start); after a successful pass it shrinks by `decrease` (to 0
  // once it is at or below `start`). These four are set in code only, not in the YAML: adding
  // keys would change the config stored in every dataset and checkpoint.
  double regularization_start = 1e-6;
  double regularization_increase = 10.0;
  double regularization_decrease = 0.1;
  double line_search_decrease = 0.5;         // the forward pass's step alpha shrinks by this

  template <class V>
  void Visit(V& v) {
    v("max_iterations", max_iterations, "iteration limit");
    v("grad_norm_threshold", grad_norm_threshold, "stop when the gradient norm is below");
    v("relative_grad_norm_threshold", relative_grad_norm_threshold,
      "... or below this times (1 + initial gradient norm)");
    v("obj_step_threshold", obj_step_threshold, "stop when |dJ| < this * (1 + |J|)");
    v("inputs_step_threshold", inputs_step_threshold, "stop when |dU| < this * (1 + |U|)");
    v("alpha_0", alpha_0, "first line-search step");
    v("alpha_min", alpha_min, "smallest line-search step");
    v("regularization_min", regularization_min, "always added to Q_uu's diagonal");
    v("regularization_max", regularization_max, "backward pass fails above this");
  }
  void Validate() const {
    Require(max_iterations >= 1, "max_iterations must be >= 1");
    Require(alpha_0 > 0 && alpha_min > 0 && alpha_min < alpha_0, "need 0 < alpha_min < alpha_0");
    Require(regularization_min >= 0 && regularization_max > regularization_min,
            "need 0 <= regularization_min < regularization_max");
    Require(regularization_start > 0 && regularization_start < regularization_max,
            "need 0 < regularization_start < regularization_max, got {}", regularization_start);
    Require(regularization_increase > 1, "regularization_increase must be > 1, got {}",
            regularization_increase);
    Require(regularization_decrease > 0 && regularization_decrease < 1,
            "regularization_decrease must be in (0, 1), got {}", regularization_decrease);
    Require(line_search_decrease > 0 && line_search_decrease < 1,
            "line_search_decrease must be in (0, 1), got {}", line_search_decrease);
  }
};

/// Why the solver stopped. The first five leave a valid (finite, improved or unchanged) plan.
enum class Termination {
  kGradientNorm,        // |projected gradient| below threshold: converged
  kObjectiveStep,       // relative objective change below threshold: converged
  kInputsStep,          // relative control change below threshold: converged
  kLineSearch,          // no strict decrease down to alpha_min: at a (local) minimum
  kMaxIterations,       // iteration limit reached
  kBackwardPassFailed,  // Q_uu not positive definite even at regularization_max
  kNonFinite,           // the initial rollout or cost is not finite
  kInvalidProblem,      // sizes or bounds do not match (lower > upper, wrong horizon)
};
std::string_view ToString(Termination termination);
/// True for the terminations that leave a usable plan (the first five).
bool Usable(Termination termination);

struct IlqrResult {
  Termination termination = Termination::kInvalidProblem;
  int iterations = 0;
  double cost = 0.0;          // final objective (physical u)
  double initial_cost = 0.0;  // objective of the (clipped) initial guess
  double grad_norm = 0.0;     // projected |dJ/du| at the last linearization
  double solve_ms = 0.0;      // wall time of Solve
};

/// The problem: dynamics, cost (with its context set), initial state and per-step control boxes.
/// `lower`/`upper` have T entries (T = the solver's horizon), lower <= upper componentwise.
struct Problem {
  const UnicycleModel* model = nullptr;
  const CostSum* cost = nullptr;
  State x0 = State::Zero();
  std::span<const Control> lower;
  std::span<const Control> upper;
};

/// States x_0..x_T (T+1) and controls u_0..u_{T-1} (T).
struct Trajectory {
  std::vector<State> x;
  std::vector<Control> u;
  Trajectory() = default;
  explicit Trajectory(int horizon) : x(horizon + 1, State::Zero()), u(horizon, Control::Zero()) {}
  int horizon() const { return static_cast<int>(u.size()); }
};

/// The box QP of the backward pass: argmin 0.5 d' H d + g' d over lo <= d <= hi (2-D, H symmetric
/// positive definite, lo <= hi), exact by enumerating the active sets. `free[i]` tells whether
/// component i is strictly inside its interval at the solution.
Control SolveBoxQp(const Eigen::Matrix2d& H, const Control& g, const Control& lo, const Control& hi,
                   bool free[2]);

/// x_{t+1} = f(x_t, u_t) from problem.x0; writes traj->x. Returns the total cost
/// sum_{t<T} l_t(x_t, u_t) + l_T(x_T), adding each term's part into `per_term` when not null.
double Rollout(const Problem& problem, Trajectory* traj, TermCosts* per_term = nullptr);

/// The iLQR solver: its workspace is sized for one horizon at construction, so Solve allocates
/// nothing (tests/mpc/allocation_test.cc checks it).
class IlqrSolver {
 public:
  /// Throws g2p::Error unless horizon >= 1.
  explicit IlqrSolver(int horizon);

  /// Minimizes the problem's cost from the controls in `traj->u` (the warm start, clipped into the
  /// boxes) and writes the best plan found into `traj` (x and u). Never throws for
  /// numerical trouble: the termination says what happened; on kNonFinite/kInvalidProblem/
  /// kBackwardPassFailed before any step, traj holds the clipped initial guess.
  IlqrResult Solve(const IlqrOptions& options, const Problem& problem, Trajectory* traj);

  int horizon() const { return horizon_; }

 private:
  struct StageLqr {
    StateMatrix A;
    InputMatrix B;
    StageQuadratic q;
  };
  double Linearize(const Problem& problem);
  bool BackwardPass(const Problem& problem, double mu);
  double ForwardRollout(const Problem& problem, double alpha);

  int horizon_;
  std::vector<State> x_, x_new_;
  std::vector<Control> u_, u_new_;
  std::vector<StageLqr> lqr_;  // T + 1 (the last one holds only the terminal quadratic)
  std::vector<Eigen::Matrix<double, 2, 3>> K_;
  std::vector<Control> k_;
};

}  // namespace g2p::mpc
