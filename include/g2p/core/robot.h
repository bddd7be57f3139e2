#pragma once
/// The robot, described once: its base (a length x width box, x forward, centred x_offset ahead
/// of base_link), its velocity and acceleration limits and its control period. The simulator
/// builds and drives this body, every MPC plans for it (limits, footprint, step) and the judge and
/// the metrics measure clearances from its disc. It is the `sim.robot` block of a config, which
/// adds what only the simulator needs (actuation noise, colour); configs/sim.yaml lists it.

#include <cmath>

#include "g2p/core/error.h"
#include "g2p/core/pose2.h"

namespace g2p {

struct RobotDescription {
  double length = 0.6;       // m along robot x
  double width = 0.5;        // m along robot y
  double base_height = 0.35; // m, the box the LiDAR must not see
  double x_offset = 0.0;     // m, base centre ahead of base_link (the point that is driven)
  double v_max = 1.0;        // m/s forward limit
  double v_min = -0.2;       // m/s (negative: reversing allowed, to back out of a corner)
  double w_max = 1.2;        // rad/s, |w| <= w_max
  double a_max = 1.0;        // m/s^2 linear acceleration limit
  double alpha_max = 3.0;    // rad/s^2 angular acceleration limit
  double dt = 0.1;           // s, the control period (10 Hz): one simulator step, one MPC step

  /// The radius of the disc around base_link that covers the base (the judge's and the metrics'
  /// robot).
  double disc_radius() const { return 0.5 * std::hypot(length, width) + std::abs(x_offset); }
  /// The base centre in the world when base_link is at X_WR.
  Eigen::Vector2d base_centre(const Pose2& X_WR) const { return X_WR * Eigen::Vector2d(x_offset, 0); }

  template <class V>
  void Visit(V& v) {
    v("length", length, "base length along robot x, m (> 0)");
    v("width", width, "base width along robot y, m (> 0)");
    v("base_height", base_height, "base height, m (> 0)");
    v("x_offset", x_offset, "base centre ahead of base_link, m");
    v("v_max", v_max, "max forward speed, m/s (> 0)");
    v("v_min", v_min, "min (reverse) speed, m/s, <= 0");
    v("w_max", w_max, "max yaw rate, rad/s (> 0)");
    v("a_max", a_max, "linear acceleration limit, m/s^2 (> 0)");
    v("alpha_max", alpha_max, "angular acceleration limit, rad/s^2 (> 0)");
    v("dt", dt, "control period, s (0 < dt <= 1)");
  }
  void Validate() const {
    auto finite = [](double x) { return std::isfinite(x); };
    Require(finite(length) && finite(width) && finite(base_height) && length > 0 && width > 0 &&
                base_height > 0,
            "length, width and base_height must be finite and > 0, got {}, {}, {}", length,
            width, base_height);
    Require(finite(x_offset) && std::abs(x_offset) <= length,
            "x_offset must be finite with |x_offset| <= length, got {}", x_offset);
    Require(finite(v_min) && finite(v_max) && v_min <= 0.0 && v_max > 0.0,
            "need finite v_min <= 0 < v_max, got [{}, {}]", v_min, v_max);
    Require(finite(w_max) && w_max > 0.0, "w_max must be finite and > 0, got {}", w_max);
    Require(finite(a_max) && finite(alpha_max) && a_max > 0.0 && alpha_max > 0.0,
            "a_max and alpha_max must be finite and > 0, got {}, {}", a_max, alpha_max);
    Require(finite(dt) && dt > 0.0 && dt <= 1.0, "dt must be in (0, 1] s, got {}", dt);
  }
};

}  // namespace g2p
