#include "g2p/mpc/ilqr.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

namespace g2p::mpc {

std::string_view ToString(Termination termination) {
  switch (termination) {
    case Termination::kGradientNorm: return "gradient_norm";
    case Termination::kObjectiveStep: return "objective_step";
    case Termination::kInputsStep: return "inputs_step";
    case Termination::kLineSearch: return "line_search";
    case Termination::kMaxIterations: return "max_iterations";
    case Termination::kBackwardPassFailed: return "backward_pass_failed";
    case Termination::kNonFinite: return "non_finite";
    case Termination::kInvalidProblem: return "invalid_problem";
  }
  return "unknown";
}

bool Usable(Termination termination) {
  return termination == Termination::kGradientNorm || termination == Termination::kObjectiveStep ||
         termination == Termination::kInputsStep || termination == Termination::kLineSearch ||
         termination == Termination::kMaxIterations;
}

Control SolveBoxQp(const Eigen::Matrix2d& H, const Control& g, const Control& lo, const Control& hi,
                   bool free[2]) {
  // unconstrained minimizer, if it lies in the box
  const double det = H(0, 0) * H(1, 1) - H(0, 1) * H(1, 0);
  const Control d_free(-(H(1, 1) * g[0] - H(0, 1) * g[1]) / det,
                       -(H(0, 0) * g[1] - H(1, 0) * g[0]) / det);
  if ((d_free.array() > lo.array()).all() && (d_free.array() < hi.array()).all()) {
    free[0] = free[1] = true;
    return d_free;
  }
  // otherwise the (convex) optimum is on an edge: fix one component at a bound, minimize the other
  const auto value = [&](const Control& d) { return 0.5 * d.dot(H * d) + g.dot(d); };
  Control best = lo.cwiseMax(Control::Zero()).cwiseMin(hi);
  double best_value = value(best);
  free[0] = free[1] = false;
  for (int i = 0; i < 2; ++i) {
    const int j = 1 - i;
    for (const double b : {lo[i], hi[i]}) {
      Control d;
      d[i] = b;
      d[j] = std::clamp(-(g[j] + H(j, i) * b) / H(j, j), lo[j], hi[j]);
      const double v = value(d);
      if (v < best_value) {
        best_value = v;
        best = d;
        free[i] = false;
        free[j] = d[j] > lo[j] && d[j] < hi[j];
      }
    }
  }
  return best;
}

double Rollout(const Problem& problem, Trajectory* traj, TermCosts* per_term) {
  const int T = traj->horizon();
  traj->x[0] = problem.x0;
  double total = 0.0;
  for (int t = 0; t < T; ++t) {
    total += problem.cost->Value(traj->x[t], traj->u[t], t, per_term);
    traj->x[t + 1] = problem.model->Step(traj->x[t], traj->u[t]);
  }
  return total + problem.cost->Value(traj->x[T], Control::Zero(), T, per_term);
}

IlqrSolver::IlqrSolver(int horizon) : horizon_(horizon) {
  Require(horizon >= 1, "IlqrSolver: horizon must be >= 1, got {}", horizon);
  x_.resize(horizon + 1);
  x_new_.resize(horizon + 1);
  u_.resize(horizon);
  u_new_.resize(horizon);
  lqr_.resize(horizon + 1);
  K_.resize(horizon);
  k_.resize(horizon);
}

double IlqrSolver::Linearize(const Problem& problem) {
  const int T = horizon_;
  // quadratize the cost and linearize the dynamics along the trajectory
  for (int t = 0; t < T; ++t) {
    StageLqr& s = lqr_[t];
    problem.model->Linearize(x_[t], u_[t], &s.A, &s.B);
    problem.cost->Quadratize(x_[t], u_[t], t, &s.q);
  }
  problem.cost->Quadratize(x_[T], Control::Zero(), T, &lqr_[T].q);
  // gradient dJ/du by the adjoint (costate) recursion, projected on the active bounds
  Eigen::Vector3d lambda = lqr_[T].q.lx;
  double norm2 = 0.0;
  for (int t = T - 1; t >= 0; --t) {
    const StageLqr& s = lqr_[t];
    Control g = s.q.lu + s.B.transpose() * lambda;
    for (int i = 0; i < kNu; ++i) {
      const double tol = 1e-9 * (1.0 + problem.upper[t][i] - problem.lower[t][i]);
      if ((u_[t][i] <= problem.lower[t][i] + tol && g[i] > 0.0) ||
          (u_[t][i] >= problem.upper[t][i] - tol && g[i] < 0.0))
        g[i] = 0.0;
    }
    norm2 += g.squaredNorm();
    lambda = s.q.lx + s.A.transpose() * lambda;
  }
  return std::sqrt(norm2);
}

bool IlqrSolver::BackwardPass(const Problem& problem, double mu) {
  const int T = horizon_;
  // Riccati recursion from the terminal cost
  Eigen::Matrix3d P = lqr_[T].q.lxx;
  Eigen::Vector3d p = lqr_[T].q.lx;
  for (int t = T - 1; t >= 0; --t) {
    const StageLqr& s = lqr_[t];
    const Eigen::Matrix3d PA = P * s.A;
    const Eigen::Vector3d Qx = s.q.lx + s.A.transpose() * p;
    const Eigen::Vector2d Qu = s.q.lu + s.B.transpose() * p;
    const Eigen::Matrix3d Qxx = s.q.lxx + s.A.transpose() * PA;
    const Eigen::Matrix2d Quu = s.q.luu + s.B.transpose() * P * s.B;
    const Eigen::Matrix<double, 2, 3> Qux = s.q.lux + s.B.transpose() * PA;
    // regularized Q_uu must be positive definite (2x2: leading entry and determinant)
    Eigen::Matrix2d G = 0.5 * (Quu + Quu.transpose());
    G.diagonal().array() += mu;
    const double det = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
    if (!(G(0, 0) > 0.0) || !(det > 0.0)) return false;
    // feedforward from the box QP on the step; feedback only on the free components
    bool free[2];
    k_[t] = SolveBoxQp(G, Qu, problem.lower[t] - u_[t], problem.upper[t] - u_[t], free);
    if (free[0] && free[1]) {
      Eigen::Matrix2d Ginv;
      Ginv << G(1, 1), -G(0, 1), -G(1, 0), G(0, 0);
      K_[t] = -(Ginv / det) * Qux;
    } else {
      K_[t].setZero();
      for (int i = 0; i < kNu; ++i)
        if (free[i]) K_[t].row(i) = -Qux.row(i) / G(i, i);
    }
    // value function update
    const Eigen::Matrix<double, 3, 2> KtQuu = K_[t].transpose() * Quu;
    P = Qxx + KtQuu * K_[t] + K_[t].transpose() * Qux + Qux.transpose() * K_[t];
    P = 0.5 * (P + P.transpose()).eval();
    p = Qx + KtQuu * k_[t] + K_[t].transpose() * Qu + Qux.transpose() * k_[t];
  }
  return true;
}

double IlqrSolver::ForwardRollout(const Problem& problem, double alpha) {
  const int T = horizon_;
  // closed-loop rollout: u = clamp(U + alpha k + K (x_new - x)) into the box
  x_new_[0] = problem.x0;
  double total = 0.0;
  for (int t = 0; t < T; ++t) {
    u_new_[t] = (u_[t] + alpha * k_[t] + K_[t] * (x_new_[t] - x_[t]))
                    .cwiseMax(problem.lower[t])
                    .cwiseMin(problem.upper[t]);
    total += problem.cost->Value(x_new_[t], u_new_[t], t);
    x_new_[t + 1] = problem.model->Step(x_new_[t], u_new_[t]);
  }
  return total + problem.cost->Value(x_new_[T], Control::Zero(), T);
}

namespace {

// whether the problem's sizes match the horizon T and traj, with finite, ordered boxes
bool ValidProblem(const Problem& problem, const Trajectory* traj, int T) {
  bool valid = problem.model && problem.cost && traj && int(problem.lower.size()) == T &&
               int(problem.upper.size()) == T && traj->horizon() == T &&
               int(traj->x.size()) == T + 1 && problem.x0.allFinite();
  for (int t = 0; valid && t < T; ++t)
    valid = problem.lower[t].allFinite() && problem.upper[t].allFinite() &&
            (problem.lower[t].array() <= problem.upper[t].array()).all();
  return valid;
}

// the initial guess: traj->u clipped into the boxes (NaN becomes the box centre)
void ClipIntoBoxes(const Problem& problem, int T, Trajectory* traj) {
  for (int t = 0; t < T; ++t) {
    for (int i = 0; i < kNu; ++i)
      if (!std::isfinite(traj->u[t][i]))
        traj->u[t][i] = 0.5 * (problem.lower[t][i] + problem.upper[t][i]);
    traj->u[t] = traj->u[t].cwiseMax(problem.lower[t]).cwiseMin(problem.upper[t]);
  }
}

// the backward pass, raising the regularization *mu until Q_uu is positive definite, then
// lowering it for the next iteration; false when *mu passes regularization_max
template <class BackwardPassFn>
bool RegularizedBackwardPass(const IlqrOptions& options, BackwardPassFn backward_pass,
                             double* mu) {
  while (!backward_pass(*mu + options.regularization_min)) {
    *mu = std::max(options.regularization_increase * *mu, options.regularization_start);
    if (*mu > options.regularization_max) break;
  }
  if (*mu > options.regularization_max) return false;
  *mu = *mu > options.regularization_start ? options.regularization_decrease * *mu : 0.0;
  return true;
}

// the forward pass: halves alpha until rollout(alpha) is strictly below `cost` (NaN is no
// decrease); the new cost, or nullopt when alpha falls to alpha_min first
template <class RolloutFn>
std::optional<double> LineSearch(const IlqrOptions& options, double cost, RolloutFn rollout) {
  double alpha = options.alpha_0;
  while (true) {
    const double trial = rollout(alpha);
    alpha *= options.line_search_decrease;
    if (std::isfinite(trial) && trial < cost) return trial;
    if (!(alpha > options.alpha_min)) return std::nullopt;
  }
}

// the squared norms of the step u_new - u and of u_new
void InputSteps(const std::vector<Control>& u_new, const std::vector<Control>& u, int T,
                double* u_step2, double* u_norm2) {
  for (int t = 0; t < T; ++t) {
    *u_step2 += (u_new[t] - u[t]).squaredNorm();
    *u_norm2 += u_new[t].squaredNorm();
  }
}

// the convergence test after an accepted step: kObjectiveStep, kInputsStep or nullopt (go on)
std::optional<Termination> StepConverged(const IlqrOptions& options, double obj_step,
                                         double cost, double u_step2, double u_norm2) {
  if (obj_step <= options.obj_step_threshold * (1.0 + std::abs(cost)))
    return Termination::kObjectiveStep;
  if (std::sqrt(u_step2) <= options.inputs_step_threshold * (1.0 + std::sqrt(u_norm2)))
    return Termination::kInputsStep;
  return std::nullopt;
}

}  // namespace

IlqrResult IlqrSolver::Solve(const IlqrOptions& options, const Problem& problem,
                             Trajectory* traj) {
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed_ms = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
  };
  const int T = horizon_;
  IlqrResult result;
  if (!ValidProblem(problem, traj, T)) {
    result.termination = Termination::kInvalidProblem;
    result.solve_ms = elapsed_ms();
    return result;
  }

  // initial guess: clip into the boxes (NaN becomes the box centre), roll out
  ClipIntoBoxes(problem, T, traj);
  double cost = Rollout(problem, traj);
  std::copy(traj->x.begin(), traj->x.end(), x_.begin());
  std::copy(traj->u.begin(), traj->u.end(), u_.begin());
  result.initial_cost = cost;
  result.cost = cost;
  if (!std::isfinite(cost)) {
    result.termination = Termination::kNonFinite;
    result.solve_ms = elapsed_ms();
    return result;
  }

  double grad_norm = Linearize(problem);
  const double g0 = std::isfinite(grad_norm) ? grad_norm : 0.0;
  const double grad_threshold =
      std::max(options.grad_norm_threshold, options.relative_grad_norm_threshold * (1.0 + g0));
  double mu = 0.0;
  result.termination = Termination::kMaxIterations;
  int iteration = 0;
  while (true) {
    if (grad_norm <= grad_threshold) {
      result.termination = Termination::kGradientNorm;
      break;
    }
    if (iteration >= options.max_iterations) break;
    ++iteration;
    if (!RegularizedBackwardPass(
            options, [&](double m) { return BackwardPass(problem, m); }, &mu)) {
      result.termination = Termination::kBackwardPassFailed;
      break;
    }
    const std::optional<double> new_cost =
        LineSearch(options, cost, [&](double alpha) { return ForwardRollout(problem, alpha); });
    if (!new_cost) {
      result.termination = Termination::kLineSearch;
      break;
    }
    // accept: measure the steps, then swap the new trajectory in
    double u_step2 = 0.0, u_norm2 = 0.0;
    InputSteps(u_new_, u_, T, &u_step2, &u_norm2);
    x_.swap(x_new_);
    u_.swap(u_new_);
    const double obj_step = std::abs(*new_cost - cost);
    cost = *new_cost;
    grad_norm = Linearize(problem);
    if (const std::optional<Termination> converged =
            StepConverged(options, obj_step, cost, u_step2, u_norm2)) {
      result.termination = *converged;
      break;
    }
  }

  std::copy(x_.begin(), x_.end(), traj->x.begin());
  std::copy(u_.begin(), u_.end(), traj->u.begin());
  result.iterations = iteration;
  result.cost = cost;
  result.grad_norm = grad_norm;
  result.solve_ms = elapsed_ms();
  return result;
}

}  // namespace g2p::mpc
