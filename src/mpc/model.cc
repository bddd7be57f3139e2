#include "g2p/mpc/model.h"

#include <cmath>

namespace g2p::mpc {
namespace {

// S(h) = sin(h) / h and S'(h), with Taylor series near 0 where the quotients lose precision.
inline void Sinc(double h, double* s, double* ds) {
  if (std::abs(h) < 1e-3) {
    const double h2 = h * h;
    *s = 1.0 - h2 / 6.0 + h2 * h2 / 120.0;
    *ds = h * (-1.0 / 3.0 + h2 / 30.0 - h2 * h2 / 840.0);
    return;
  }
  const double sn = std::sin(h), cs = std::cos(h);
  *s = sn / h;
  *ds = (h * cs - sn) / (h * h);
}

}  // namespace

UnicycleModel::UnicycleModel(double dt) : dt_(dt) {
  Require(std::isfinite(dt) && dt > 0.0, "UnicycleModel: dt must be > 0 and finite, got {}", dt);
}

State UnicycleModel::Step(const State& x, const Control& u) const {
  // exact arc for constant (v, w) over dt, through the half-angle form
  const double h = 0.5 * u[1] * dt_;
  double s, ds;
  Sinc(h, &s, &ds);
  const double heading = x[2] + h;
  const double len = u[0] * dt_ * s;
  return {x[0] + len * std::cos(heading), x[1] + len * std::sin(heading), x[2] + u[1] * dt_};
}

State UnicycleModel::Linearize(const State& x, const Control& u, StateMatrix* A,
                               InputMatrix* B) const {
  const double h = 0.5 * u[1] * dt_;
  double s, ds;
  Sinc(h, &s, &ds);
  const double heading = x[2] + h;
  const double c = std::cos(heading), sn = std::sin(heading);
  const double len = u[0] * dt_ * s;
  // A: identity plus the yaw column
  A->setIdentity();
  (*A)(0, 2) = -len * sn;
  (*A)(1, 2) = len * c;
  // B: d/dv scales the chord; d/dw moves both the chord length (S') and its heading (dh/dw = dt/2)
  const double dlen_dw = u[0] * dt_ * ds * 0.5 * dt_;
  (*B)(0, 0) = dt_ * s * c;
  (*B)(1, 0) = dt_ * s * sn;
  (*B)(2, 0) = 0.0;
  (*B)(0, 1) = dlen_dw * c - len * sn * 0.5 * dt_;
  (*B)(1, 1) = dlen_dw * sn + len * c * 0.5 * dt_;
  (*B)(2, 1) = dt_;
  return {x[0] + len * c, x[1] + len * sn, x[2] + u[1] * dt_};
}

}  // namespace g2p::mpc
