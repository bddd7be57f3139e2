#pragma once
/// SE(2) poses and planar twists (REP-103: x forward, y left, yaw counter-clockwise, SI units).

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace g2p {

/// Wraps an angle to [-pi, pi).
inline double WrapAngle(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

/// A rigid transform of the plane: rotation by `theta` then translation by (x, y).
/// Named by monogram where used: X_WR is frame R (robot) expressed in frame W (world), and
/// X_WR * p_R = p_W.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;  // rad, counter-clockwise

  Pose2() = default;
  Pose2(double x_in, double y_in, double theta_in) : x(x_in), y(y_in), theta(theta_in) {}
  Pose2(const Eigen::Vector2d& t, double theta_in) : x(t.x()), y(t.y()), theta(theta_in) {}

  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Matrix2d rotation() const {
    const double c = std::cos(theta), s = std::sin(theta);
    Eigen::Matrix2d r;
    r << c, -s, s, c;
    return r;
  }

  /// X_AC = X_AB * X_BC.
  Pose2 operator*(const Pose2& other) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * other.x - s * other.y, y + s * other.x + c * other.y,
            WrapAngle(theta + other.theta)};
  }
  /// p_A = X_AB * p_B.
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const { return TransformPoint(p); }
  Eigen::Vector2d TransformPoint(const Eigen::Vector2d& p) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }
  /// Rotates a free vector (no translation).
  Eigen::Vector2d RotateVector(const Eigen::Vector2d& v) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
  }
  /// X_BA from X_AB.
  Pose2 Inverse() const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {-c * x - s * y, s * x - c * y, WrapAngle(-theta)};
  }
  /// p_B = X_AB^-1 * p_A.
  Eigen::Vector2d InverseTransformPoint(const Eigen::Vector2d& p) const {
    const double c = std::cos(theta), s = std::sin(theta);
    const double dx = p.x() - x, dy = p.y() - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  /// Geodesic-free interpolation: linear in translation, shortest arc in heading; t in [0, 1].
  static Pose2 Interpolate(const Pose2& a, const Pose2& b, double t) {
    return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y),
            WrapAngle(a.theta + t * WrapAngle(b.theta - a.theta))};
  }
  bool IsFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta); }
};

/// A planar velocity command in the robot frame: v (m/s, forward), w (rad/s, counter-clockwise).
struct Twist {
  double v = 0.0;
  double w = 0.0;
  bool IsFinite() const { return std::isfinite(v) && std::isfinite(w); }
};

}  // namespace g2p
