#include "g2p/mpc/reference/ipopt_reference.h"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>

namespace g2p::mpc::reference {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Single-shooting NLP over the 2T controls: minimize the rolled-out cost within the boxes.
class ShootingNlp : public Ipopt::TNLP {
 public:
  ShootingNlp(const Problem& problem, std::span<const Control> initial_guess, IpoptResult* out)
      : problem_(problem),
        guess_(initial_guess),
        out_(out),
        T_(int(problem.lower.size())),
        traj_(T_),
        A_(T_),
        B_(T_),
        q_(T_ + 1) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = 2 * T_;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    for (int t = 0; t < T_; ++t)
      for (int i = 0; i < kNu; ++i) {
        x_l[kNu * t + i] = problem_.lower[t][i];
        x_u[kNu * t + i] = problem_.upper[t][i];
      }
    return n == 2 * T_;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (!init_x) return false;
    for (int t = 0; t < T_; ++t) {
      const Control u = guess_[t].cwiseMax(problem_.lower[t]).cwiseMin(problem_.upper[t]);
      x[kNu * t] = u[0];
      x[kNu * t + 1] = u[1];
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    Load(x);
    obj_value = Rollout(problem_, &traj_);
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad_f) override {
    Load(x);
    Rollout(problem_, &traj_);
    // linearize along the rollout, then the adjoint recursion gives dJ/du
    for (int t = 0; t < T_; ++t) {
      problem_.model->Linearize(traj_.x[t], traj_.u[t], &A_[t], &B_[t]);
      problem_.cost->Quadratize(traj_.x[t], traj_.u[t], t, &q_[t]);
    }
    problem_.cost->Quadratize(traj_.x[T_], Control::Zero(), T_, &q_[T_]);
    Eigen::Vector3d lambda = q_[T_].lx;
    for (int t = T_ - 1; t >= 0; --t) {
      const Control g = q_[t].lu + B_[t].transpose() * lambda;
      grad_f[kNu * t] = g[0];
      grad_f[kNu * t + 1] = g[1];
      lambda = q_[t].lx + A_[t].transpose() * lambda;
    }
    return true;
  }

  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override {
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities*) override {
    Load(x);
    out_->trajectory = traj_;
    out_->cost = Rollout(problem_, &out_->trajectory);
    out_->iterations = ip_data ? int(ip_data->iter_count()) : 0;
  }

 private:
  void Load(const Number* x) {
    for (int t = 0; t < T_; ++t) traj_.u[t] = Control(x[kNu * t], x[kNu * t + 1]);
  }

  const Problem& problem_;
  std::span<const Control> guess_;
  IpoptResult* out_;
  int T_;
  Trajectory traj_;
  std::vector<StateMatrix> A_;
  std::vector<InputMatrix> B_;
  std::vector<StageQuadratic> q_;
};

std::string StatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    default: return "status_" + std::to_string(int(s));
  }
}

}  // namespace

IpoptResult SolveWithIpopt(const Problem& problem, std::span<const Control> initial_guess,
                           const IpoptOptions& options) {
  Require(problem.model && problem.cost, "SolveWithIpopt: problem needs a model and a cost");
  Require(!problem.lower.empty() && problem.lower.size() == problem.upper.size() &&
              initial_guess.size() == problem.lower.size(),
          "SolveWithIpopt: {} lower, {} upper bounds and {} initial controls must match",
          problem.lower.size(), problem.upper.size(), initial_guess.size());
  IpoptResult result;
  const auto start = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new ShootingNlp(problem, initial_guess, &result);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetIntegerValue("limited_memory_max_history", options.lbfgs_memory);
  app->Options()->SetNumericValue("tol", options.tol);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("acceptable_tol", options.acceptable_tol);
  app->Options()->SetIntegerValue("acceptable_iter", options.acceptable_iter);
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(nlp);
  result.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  result.status = StatusName(status);
  result.success = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  return result;
}

}  // namespace g2p::mpc::reference
