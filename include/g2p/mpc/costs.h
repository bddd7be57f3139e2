#pragma once
/// The MPC's cost terms. Each is a small type with its own `{enabled, weight, ...}` config and its
/// own value, gradient and Hessian; CostSum adds the enabled ones and reports each term's share.
///
/// Stage t of a horizon T is l_t(x_t, u_t) for t = 0..T-1 and the terminal l_T(x_T) (u is
/// ignored there: control terms return 0 at t = T). Every derivative is exact (checked against
/// central differences in tests/mpc/costs_test.cc), including the state-control cross term.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <memory>
#include <string_view>
#include <vector>
#include <span>
#include <string_view>

#include "g2p/core/error.h"
#include "g2p/mpc/model.h"

namespace g2p::grid {
class DistanceField;
}

namespace g2p::mpc {

/// A stage's second-order expansion: l, dl/dx (3), dl/du (2), d2l/dx2 (3x3), d2l/du2 (2x2) and the
/// cross term d2l/du dx (2x3), all in physical (x, u).
struct StageQuadratic {
  double l = 0.0;
  Eigen::Vector3d lx = Eigen::Vector3d::Zero();
  Eigen::Vector2d lu = Eigen::Vector2d::Zero();
  Eigen::Matrix3d lxx = Eigen::Matrix3d::Zero();
  Eigen::Matrix2d luu = Eigen::Matrix2d::Zero();
  Eigen::Matrix<double, 2, 3> lux = Eigen::Matrix<double, 2, 3>::Zero();
  void SetZero();
};

/// A person near the robot as the planner sees them: position and velocity in the planning
/// frame (m, m/s), predicted at constant velocity over the horizon.
struct PersonState {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
};

/// What the terms read besides (x, u, t): changes every control cycle, owned by the caller.
/// A new kind of per-cycle data is a new member here plus a setter on MpcController (as
/// SetPeople): callers that do not use it are untouched, and a term reads only what it needs.
struct CostContext {
  int horizon = 30;                             // T
  double dt = 0.1;                              // s per step (time along the horizon)
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  // planning frame, m
  const grid::DistanceField* field = nullptr;   // collision term is skipped while null
  std::span<const Control> u_ref;               // T reference controls (smoothness term)
  std::span<const PersonState> people;          // MpcController::SetPeople (empty: nobody)
};

/// A cost term added at run time (CostSum::Add, MpcController::AddTerm), beside the four
/// built-in ones: a stage cost l_t(x, u) with its gradient and (Gauss-Newton) Hessian.
class StageCost {
 public:
  virtual ~StageCost() = default;
  virtual std::string_view name() const = 0;
  virtual double Value(const State& x, const Control& u, int t, const CostContext& ctx) const = 0;
  /// Adds this term's value, gradient and Hessian (positive semi-definite) into `q`.
  virtual void Accumulate(const State& x, const Control& u, int t, const CostContext& ctx,
                          StageQuadratic* q) const = 0;
};

/// The social term: keeps the robot out of each person's personal zone along the horizon,
/// weight * max(0, zone_m - |p_t - q_t|)^2 with q_t = position + velocity * t * dt (the person
/// predicted at constant velocity). Off unless added; it reads CostContext::people only.
struct SocialCostConfig {
  double weight = 20.0;  // per m^2 inside the zone
  double zone_m = 1.2;   // m, centre distance (Hall's personal zone)
  void Validate() const {
    Require(std::isfinite(weight) && weight >= 0, "social weight must be finite and >= 0");
    Require(std::isfinite(zone_m) && zone_m > 0, "social zone_m must be finite and > 0");
  }
};

class SocialCost : public StageCost {
 public:
  explicit SocialCost(const SocialCostConfig& config) : config_(config) { config_.Validate(); }
  std::string_view name() const override { return "social"; }
  double Value(const State& x, const Control& u, int t, const CostContext& ctx) const override;
  void Accumulate(const State& x, const Control& u, int t, const CostContext& ctx,
                  StageQuadratic* q) const override;

 private:
  SocialCostConfig config_;
};

/// The robot's base (a length x width rectangle, x forward, its centre x_offset ahead of
/// base_link) covered by `count` equal circles along its length: each circle circumscribes its
/// slice, so together they cover the rectangle (3 circles of radius 0.27 m cover 0.6 x 0.5 m).
struct Footprint {
  static constexpr int kMaxCircles = 8;
  std::array<Eigen::Vector2d, kMaxCircles> centers{};  // in base_link
  int count = 0;
  double radius = 0.0;  // m
  /// Throws g2p::Error unless 1 <= circles <= kMaxCircles.
  static Footprint Of(const RobotDescription& robot, int circles);
};

/// Time-weighted goal term on the position: w_t * rho(|p_t - g|) with
/// rho(r) = sqrt(r^2 + delta^2) - delta (quadratic r^2 / (2 delta) near the goal, linear = metres
/// far away, so a distant goal does not drown the collision term), and
/// w_t = weight * (t / T)^time_power for t < T, w_T = weight + terminal_weight.
struct GoalCostConfig {
  bool enabled = true;
  double weight = 1.0;           // per metre of distance
  double time_power = 1.0;       // 1: weight grows linearly along the horizon
  double terminal_weight = 10.0; // extra weight on the last state
  double delta = 0.3;            // m, the pseudo-Huber knee

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "turn the term on or off");
    v("weight", weight, "scale of the running goal term (per metre)");
    v("time_power", time_power, "w_t = weight * (t/T)^time_power");
    v("terminal_weight", terminal_weight, "extra weight at t = T");
    v("delta", delta, "m, pseudo-Huber knee (quadratic inside, linear outside)");
  }
  void Validate() const {
    Require(weight >= 0 && terminal_weight >= 0, "weights must be >= 0");
    Require(delta > 0 && time_power >= 0, "delta must be > 0 and time_power >= 0");
  }
};

class GoalCost {
 public:
  explicit GoalCost(const GoalCostConfig& config) : config_(config) {}
  double Value(const State& x, const Control& u, int t, const CostContext& ctx) const;
  /// Adds this term's value, gradient and Hessian into `q`.
  void Accumulate(const State& x, const Control& u, int t, const CostContext& ctx,
                  StageQuadratic* q) const;
  const GoalCostConfig& config() const { return config_; }

 private:
  double StageWeight(int t, int horizon) const;
  GoalCostConfig config_;
};

/// Margin-offset collision term over the footprint circles:
/// sum_i weight * max(0, margin + buffer - c_i)^2, c_i = D(p_i) - radius the clearance of circle
/// i (D the signed distance field at its centre p_i = (x, y) + R(yaw) centre_i). `margin` is the
/// clearance the robot must keep; the penalty starts `buffer` earlier so that, against the goal
/// pull, the robot settles outside the margin. Applied at every t = 0..T.
struct CollisionCostConfig {
  bool enabled = true;
  double weight = 300.0;  // per m^2 of penetration into margin + buffer
  double margin = 0.1;    // m, clearance to keep between footprint and obstacles
  double buffer = 0.15;   // m, the penalty starts at margin + buffer

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "turn the term on or off");
    v("weight", weight, "scale (per m^2 of penetration)");
    v("margin", margin, "m, clearance the robot keeps from obstacles");
    v("buffer", buffer, "m, penalty starts at margin + buffer");
  }
  void Validate() const {
    Require(weight >= 0 && margin >= 0 && buffer >= 0, "weight, margin, buffer must be >= 0");
  }
};

class CollisionCost {
 public:
  CollisionCost(const CollisionCostConfig& config, const Footprint& footprint)
      : config_(config), footprint_(footprint) {}
  double Value(const State& x, const Control& u, int t, const CostContext& ctx) const;
  void Accumulate(const State& x, const Control& u, int t, const CostContext& ctx,
                  StageQuadratic* q) const;
  /// Smallest footprint clearance min_i (D(p_i) - radius) at x (m); +inf without a field.
  double Clearance(const State& x, const CostContext& ctx) const;
  const CollisionCostConfig& config() const { return config_; }
  const Footprint& footprint() const { return footprint_; }

 private:
  CollisionCostConfig config_;
  Footprint footprint_;
};

/// Control effort: weight * (v_weight v^2 + w_weight w^2), t < T.
struct ControlCostConfig {
  bool enabled = true;
  double weight = 0.2;
  double v_weight = 1.0;  // relative weight on v (m/s)^2
  double w_weight = 0.5;  // relative weight on w (rad/s)^2

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "turn the term on or off");
    v("weight", weight, "scale of the term");
    v("v_weight", v_weight, "relative weight on v^2");
    v("w_weight", w_weight, "relative weight on w^2");
  }
  void Validate() const { Require(weight >= 0 && v_weight >= 0 && w_weight >= 0, "weights >= 0"); }
};

class ControlCost {
 public:
  explicit ControlCost(const ControlCostConfig& config) : config_(config) {}
  double Value(const State& x, const Control& u, int t, const CostContext& ctx) const;
  void Accumulate(const State& x, const Control& u, int t, const CostContext& ctx,
                  StageQuadratic* q) const;
  const ControlCostConfig& config() const { return config_; }

 private:
  ControlCostConfig config_;
};

/// Smoothness across control cycles: weight * |diag(1, w_scale) (u_t - u_ref_t)|^2, t < T, with
/// u_ref the previous cycle's plan shifted by one step and u_ref_0 the velocity the robot has now.
/// iLQR needs stage-wise costs, so this penalizes change against the plan already being executed
/// (what removes jitter in receding horizon) instead of u_t - u_{t-1} inside one plan, which would
/// need the previous control in the state. Off by default.
struct SmoothnessCostConfig {
  bool enabled = false;
  double weight = 0.5;
  double w_scale = 0.5;  // relative weight of the yaw-rate change

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "turn the term on or off");
    v("weight", weight, "scale of the term");
    v("w_scale", w_scale, "relative weight of the yaw-rate change");
  }
  void Validate() const { Require(weight >= 0 && w_scale >= 0, "weights must be >= 0"); }
};

class SmoothnessCost {
 public:
  explicit SmoothnessCost(const SmoothnessCostConfig& config) : config_(config) {}
  double Value(const State& x, const Control& u, int t, const CostContext& ctx) const;
  void Accumulate(const State& x, const Control& u, int t, const CostContext& ctx,
                  StageQuadratic* q) const;
  const SmoothnessCostConfig& config() const { return config_; }

 private:
  SmoothnessCostConfig config_;
};

/// All cost terms' configs, one YAML block each.
struct CostsConfig {
  GoalCostConfig goal;
  CollisionCostConfig collision;
  ControlCostConfig control;
  SmoothnessCostConfig smoothness;

  template <class V>
  void Visit(V& v) {
    v("goal", goal, "time-weighted goal term");
    v("collision", collision, "margin-offset collision term over the footprint");
    v("control", control, "control effort");
    v("smoothness", smoothness, "change against the previous plan");
  }
};

enum class CostTerm { kGoal = 0, kCollision, kControl, kSmoothness };
inline constexpr int kNumCostTerms = 4;
inline constexpr std::array<std::string_view, kNumCostTerms> kCostTermNames = {
    "goal", "collision", "control", "smoothness"};
using TermCosts = std::array<double, kNumCostTerms>;

/// The sum of the enabled terms, with the per-cycle context. Evaluation allocates nothing.
class CostSum {
 public:
  CostSum(const CostsConfig& config, const Footprint& footprint);

  /// The per-cycle inputs (goal, field, reference controls); read by every evaluation.
  CostContext& context() { return context_; }
  const CostContext& context() const { return context_; }

  /// Adds a term after the built-in ones (Crocoddyl's addCost): it is evaluated at every stage
  /// from then on; its part is not in TermCosts (see added_value).
  void Add(std::unique_ptr<StageCost> term);
  const std::vector<std::unique_ptr<StageCost>>& added() const { return added_; }

  /// l_t(x, u); adds each built-in term's part into `per_term` when not null.
  double Value(const State& x, const Control& u, int t, TermCosts* per_term = nullptr) const;
  /// l_t and its exact gradient and Hessian, overwriting `q`.
  void Quadratize(const State& x, const Control& u, int t, StageQuadratic* q) const;

  const GoalCost& goal() const { return goal_; }
  const CollisionCost& collision() const { return collision_; }
  const ControlCost& control() const { return control_; }
  const SmoothnessCost& smoothness() const { return smoothness_; }

 private:
  GoalCost goal_;
  CollisionCost collision_;
  ControlCost control_;
  SmoothnessCost smoothness_;
  std::vector<std::unique_ptr<StageCost>> added_;
  CostContext context_;
};

}  // namespace g2p::mpc
