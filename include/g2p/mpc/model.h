#pragma once
/// The unicycle (differential-drive) model the MPC plans with, and its control limits.
///
/// State x = (x, y, yaw) in the planning frame (the parent frame of the distance field), metres
/// and radians; control u = (v, w): forward speed (m/s) and yaw rate (rad/s, counter-clockwise).
/// Discretization is exact for a control held constant over dt (the robot drives a circular arc):
///
///   h = w dt / 2,  S(h) = sin(h) / h  (S(0) = 1)
///   x+ = x + v dt S(h) cos(yaw + h)
///   y+ = y + v dt S(h) sin(yaw + h)
///   yaw+ = yaw + w dt
///
/// which is the closed form of v/w (sin(yaw + w dt) - sin yaw) etc., written so that it stays
/// smooth through w = 0 (a Taylor series replaces S and S' for |h| < 1e-3).

#include <Eigen/Core>

#include "g2p/core/error.h"
#include "g2p/core/robot.h"

namespace g2p::mpc {

inline constexpr int kNx = 3;  // state size (x, y, yaw)
inline constexpr int kNu = 2;  // control size (v, w)
using State = Eigen::Vector3d;
using Control = Eigen::Vector2d;
using StateMatrix = Eigen::Matrix3d;                 // A = d x+ / d x, 3 x 3
using InputMatrix = Eigen::Matrix<double, 3, 2>;     // B = d x+ / d u, 3 x 2

/// Velocity and (optional) acceleration limits, the robot's (g2p/core/robot.h). The controller's
/// commands always lie inside them.
struct Limits {
  double v_min = 0, v_max = 0, w_max = 0;  // m/s, m/s, rad/s
  bool accel_enabled = false;              // also bound the change from the current velocity
  double a_max = 0, alpha_max = 0;         // m/s^2, rad/s^2 when accel_enabled
  static Limits Of(const RobotDescription& robot, bool accel_enabled) {
    return {robot.v_min, robot.v_max, robot.w_max, accel_enabled, robot.a_max, robot.alpha_max};
  }
};
/// The discrete unicycle. Cheap, constant: the "structure" half of the solver (no scratch).
class UnicycleModel {
 public:
  /// `dt` seconds per step; throws g2p::Error unless 0 < dt and finite.
  explicit UnicycleModel(double dt = 0.1);

  double dt() const { return dt_; }

  /// x_{t+1} = f(x_t, u_t).
  State Step(const State& x, const Control& u) const;
  /// f and its Jacobians A = df/dx (3x3), B = df/du (3x2) at (x, u).
  State Linearize(const State& x, const Control& u, StateMatrix* A, InputMatrix* B) const;

 private:
  double dt_;
};

}  // namespace g2p::mpc
