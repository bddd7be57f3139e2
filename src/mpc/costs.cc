#include "g2p/mpc/costs.h"

#include <cmath>
#include <limits>

#include "g2p/grid/distance_field.h"

namespace g2p::mpc {

void StageQuadratic::SetZero() {
  l = 0.0;
  lx.setZero();
  lu.setZero();
  lxx.setZero();
  luu.setZero();
  lux.setZero();
}

Footprint Footprint::Of(const RobotDescription& robot, int circles) {
  Require(circles >= 1 && circles <= kMaxCircles, "footprint circles must be in 1..{}, got {}",
          kMaxCircles, circles);
  Footprint f;
  f.count = circles;
  // equal slices along x; each circle circumscribes its slice
  const double slice = robot.length / circles;
  f.radius = std::hypot(0.5 * slice, 0.5 * robot.width);
  for (int i = 0; i < f.count; ++i)
    f.centers[i] = {robot.x_offset - 0.5 * robot.length + slice * (i + 0.5), 0.0};
  return f;
}

double GoalCost::StageWeight(int t, int horizon) const {
  if (t >= horizon) return config_.weight + config_.terminal_weight;
  return config_.weight * std::pow(double(t) / horizon, config_.time_power);
}

double GoalCost::Value(const State& x, const Control&, int t, const CostContext& ctx) const {
  const double w = StageWeight(t, ctx.horizon);
  const Eigen::Vector2d d = x.head<2>() - ctx.goal;
  return w * (std::sqrt(d.squaredNorm() + config_.delta * config_.delta) - config_.delta);
}

void GoalCost::Accumulate(const State& x, const Control&, int t, const CostContext& ctx,
                          StageQuadratic* q) const {
  const double w = StageWeight(t, ctx.horizon);
  if (w == 0.0) return;
  // pseudo-Huber: rho = s - delta, grad = d / s, hess = (I - d d^T / s^2) / s
  const Eigen::Vector2d d = x.head<2>() - ctx.goal;
  const double s = std::sqrt(d.squaredNorm() + config_.delta * config_.delta);
  q->l += w * (s - config_.delta);
  q->lx.head<2>() += w * d / s;
  q->lxx.topLeftCorner<2, 2>() +=
      (w / s) * (Eigen::Matrix2d::Identity() - d * d.transpose() / (s * s));
}

double CollisionCost::Clearance(const State& x, const CostContext& ctx) const {
  if (ctx.field == nullptr) return std::numeric_limits<double>::infinity();
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < footprint_.count; ++i) {
    const Eigen::Vector2d& b = footprint_.centers[i];
    const Eigen::Vector2d p(x[0] + c * b.x() - s * b.y(), x[1] + s * b.x() + c * b.y());
    best = std::min(best, ctx.field->Distance(p) - footprint_.radius);
  }
  return best;
}

double CollisionCost::Value(const State& x, const Control&, int, const CostContext& ctx) const {
  if (ctx.field == nullptr) return 0.0;
  const double activation = config_.margin + config_.buffer;
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  double total = 0.0;
  for (int i = 0; i < footprint_.count; ++i) {
    const Eigen::Vector2d& b = footprint_.centers[i];
    const Eigen::Vector2d p(x[0] + c * b.x() - s * b.y(), x[1] + s * b.x() + c * b.y());
    const double h = activation - (ctx.field->Distance(p) - footprint_.radius);
    if (h > 0.0) total += h * h;
  }
  return config_.weight * total;
}

void CollisionCost::Accumulate(const State& x, const Control&, int, const CostContext& ctx,
                               StageQuadratic* q) const {
  if (ctx.field == nullptr || config_.weight == 0.0) return;
  const double activation = config_.margin + config_.buffer;
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  const double w = config_.weight;
  for (int i = 0; i < footprint_.count; ++i) {
    // circle centre p = (x, y) + R(yaw) b, and its yaw derivatives
    const Eigen::Vector2d& b = footprint_.centers[i];
    const Eigen::Vector2d rb(c * b.x() - s * b.y(), s * b.x() + c * b.y());
    const Eigen::Vector2d p = x.head<2>() + rb;
    const Eigen::Vector2d dp_dyaw(-rb.y(), rb.x());  // d2p/dyaw2 = -rb
    Eigen::Vector2d g;
    Eigen::Matrix2d H;
    const double h = activation - (ctx.field->Evaluate(p, &g, &H) - footprint_.radius);
    if (h <= 0.0) continue;
    // clearance gradient and Hessian through J = dp/dx = [I, dp/dyaw]
    Eigen::Matrix<double, 2, 3> J;
    J << 1.0, 0.0, dp_dyaw.x(), 0.0, 1.0, dp_dyaw.y();
    const Eigen::Vector3d dc = J.transpose() * g;
    Eigen::Matrix3d d2c = J.transpose() * H * J;
    d2c(2, 2) -= g.dot(rb);
    // w h^2 with h = activation - clearance
    q->l += w * h * h;
    q->lx += -2.0 * w * h * dc;
    q->lxx += 2.0 * w * (dc * dc.transpose()) - 2.0 * w * h * d2c;
  }
}

double ControlCost::Value(const State&, const Control& u, int t, const CostContext& ctx) const {
  if (t >= ctx.horizon) return 0.0;
  return config_.weight * (config_.v_weight * u[0] * u[0] + config_.w_weight * u[1] * u[1]);
}

void ControlCost::Accumulate(const State&, const Control& u, int t, const CostContext& ctx,
                             StageQuadratic* q) const {
  if (t >= ctx.horizon) return;
  const double a = config_.weight * config_.v_weight, b = config_.weight * config_.w_weight;
  q->l += a * u[0] * u[0] + b * u[1] * u[1];
  q->lu += Eigen::Vector2d(2.0 * a * u[0], 2.0 * b * u[1]);
  q->luu(0, 0) += 2.0 * a;
  q->luu(1, 1) += 2.0 * b;
}

double SmoothnessCost::Value(const State&, const Control& u, int t, const CostContext& ctx) const {
  if (t >= ctx.horizon || t >= int(ctx.u_ref.size())) return 0.0;
  const Control e = u - ctx.u_ref[t];
  return config_.weight * (e[0] * e[0] + config_.w_scale * e[1] * e[1]);
}

void SmoothnessCost::Accumulate(const State&, const Control& u, int t, const CostContext& ctx,
                                StageQuadratic* q) const {
  if (t >= ctx.horizon || t >= int(ctx.u_ref.size())) return;
  const Control e = u - ctx.u_ref[t];
  const double a = config_.weight, b = config_.weight * config_.w_scale;
  q->l += a * e[0] * e[0] + b * e[1] * e[1];
  q->lu += Eigen::Vector2d(2.0 * a * e[0], 2.0 * b * e[1]);
  q->luu(0, 0) += 2.0 * a;
  q->luu(1, 1) += 2.0 * b;
}

CostSum::CostSum(const CostsConfig& config, const Footprint& footprint)
    : goal_(config.goal),
      collision_(config.collision, footprint),
      control_(config.control),
      smoothness_(config.smoothness) {
  config.goal.Validate();
  config.collision.Validate();
  config.control.Validate();
  config.smoothness.Validate();
}

double CostSum::Value(const State& x, const Control& u, int t, TermCosts* per_term) const {
  TermCosts parts{};
  if (goal_.config().enabled) parts[int(CostTerm::kGoal)] = goal_.Value(x, u, t, context_);
  if (collision_.config().enabled)
    parts[int(CostTerm::kCollision)] = collision_.Value(x, u, t, context_);
  if (control_.config().enabled) parts[int(CostTerm::kControl)] = control_.Value(x, u, t, context_);
  if (smoothness_.config().enabled)
    parts[int(CostTerm::kSmoothness)] = smoothness_.Value(x, u, t, context_);
  double total = 0.0;
  for (int i = 0; i < kNumCostTerms; ++i) {
    total += parts[i];
    if (per_term) (*per_term)[i] += parts[i];
  }
  for (const auto& term : added_) total += term->Value(x, u, t, context_);
  return total;
}

void CostSum::Add(std::unique_ptr<StageCost> term) {
  Require(term != nullptr, "CostSum::Add: no term");
  added_.push_back(std::move(term));
}

double SocialCost::Value(const State& x, const Control&, int t, const CostContext& ctx) const {
  double l = 0.0;
  const Eigen::Vector2d p(x[0], x[1]);
  for (const PersonState& person : ctx.people) {
    const Eigen::Vector2d q = person.position + person.velocity * (t * ctx.dt);
    const double inside = config_.zone_m - (p - q).norm();
    if (inside > 0) l += config_.weight * inside * inside;
  }
  return l;
}

void SocialCost::Accumulate(const State& x, const Control&, int t, const CostContext& ctx,
                            StageQuadratic* qd) const {
  const Eigen::Vector2d p(x[0], x[1]);
  for (const PersonState& person : ctx.people) {
    const Eigen::Vector2d q = person.position + person.velocity * (t * ctx.dt);
    const Eigen::Vector2d r = p - q;
    const double d = r.norm();
    const double inside = config_.zone_m - d;
    if (inside <= 0 || d < 1e-9) continue;
    const Eigen::Vector2d n = r / d;  // away from the person
    qd->l += config_.weight * inside * inside;
    qd->lx.head<2>() += -2.0 * config_.weight * inside * n;
    // Gauss-Newton: the residual's gradient outer product (PSD, as iLQR needs)
    qd->lxx.topLeftCorner<2, 2>() += 2.0 * config_.weight * n * n.transpose();
  }
}

void CostSum::Quadratize(const State& x, const Control& u, int t, StageQuadratic* q) const {
  q->SetZero();
  if (goal_.config().enabled) goal_.Accumulate(x, u, t, context_, q);
  if (collision_.config().enabled) collision_.Accumulate(x, u, t, context_, q);
  if (control_.config().enabled) control_.Accumulate(x, u, t, context_, q);
  if (smoothness_.config().enabled) smoothness_.Accumulate(x, u, t, context_, q);
  for (const auto& term : added_) term->Accumulate(x, u, t, context_, q);
}

}  // namespace g2p::mpc
