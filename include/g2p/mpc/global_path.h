#pragma once
/// The MPC on a global path: the `mpc.global_path` config block, and the carrot that the MPC
/// targets each cycle when it follows a path of grid::GlobalPlanner (the closed loop on a map,
/// RunClosedLoopOnMap in mpc_controller.h, and the policies that opt in).
///
/// PathFollower: each cycle the MPC's target is the point `lookahead` metres along the path ahead
/// of the path point closest to the robot, and the final goal once that reaches the path's end
/// (distance *along the path*: a goal behind a thin wall is not taken early). The MPC keeps its
/// own collision avoidance; the path only tells it which way round.
///
/// Progress along the path never goes back: the closest point is searched from the last one
/// forward, up to lookahead + 1 m of path beyond the carrot, so a path that doubles back past
/// itself (a serpentine) is followed in order. Target() allocates nothing.
///
/// Usage:
///   mpc::PathFollower follower(global_path.points, config.global_path.lookahead);
///   const Eigen::Vector2d target = follower.Target(pose.translation());  // each cycle

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/grid/global_planner.h"

namespace g2p::mpc {

/// `mpc.global_path`: off by default, so that every policy drives as before unless its config
/// turns it on; `mpc plan` turns it on for its maps (its own default; --no-global-path).
struct GlobalPathConfig {
  bool enabled = false;        // plan a global path and follow it (policies: opt in)
  bool allow_unknown = false;  // unknown cells are lethal unless true (Nav2's name)
  double inflation = 0.4;      // m, clearance of the path's cells (the 0.6 x 0.5 m base's disc
                               // radius is 0.39 m: it can turn anywhere on the path)
  double cost_weight = 3.0;    // extra cost factor at the inflation radius (0: shortest path)
  double cost_decay = 3.0;     // 1/m, how fast that falls with clearance (Nav2's cost_scaling)
  double lookahead = 1.5;      // m along the path from the closest point to the MPC's target

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "plan a global path (A*, inflated grid) and follow it");
    v("allow_unknown", allow_unknown,
      "plan through unknown cells (else lethal; egocentric LiDAR grids need true)");
    v("inflation", inflation, "m, clearance the path keeps (>= the robot's disc radius)");
    v("cost_weight", cost_weight, "extra cost factor at the inflation radius (0: shortest)");
    v("cost_decay", cost_decay, "1/m, decay of that cost with clearance");
    v("lookahead", lookahead, "m, carrot distance along the path");
  }
  void Validate() const {
    planner().Validate();
    Require(std::isfinite(lookahead) && lookahead > 0, "lookahead must be > 0, got {}",
            lookahead);
  }
  grid::GlobalPlannerOptions planner() const {
    return {.inflation_radius = inflation,
            .cost_weight = cost_weight,
            .cost_decay = cost_decay,
            .allow_unknown = allow_unknown};
  }
};

class PathFollower {
 public:
  PathFollower() = default;
  /// Throws g2p::Error for an empty path, a non-finite point, or a lookahead that is not finite
  /// and > 0.
  PathFollower(std::vector<Eigen::Vector2d> path, double lookahead);

  /// Back to the start of the path.
  void Reset();
  /// The carrot for a robot at `p` (the path's frame); advances the progress. An empty
  /// (default-constructed) follower returns p.
  Eigen::Vector2d Target(const Eigen::Vector2d& p);

  bool empty() const { return points_.empty(); }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  double lookahead() const { return lookahead_; }
  double length() const { return s_.empty() ? 0.0 : s_.back(); }
  /// Arc length (m) of the path point closest to the robot at the last Target.
  double progress() const { return progress_; }
  /// The point at arc length s (clamped to [0, length()]).
  Eigen::Vector2d PointAt(double s) const;

 private:
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> s_;  // arc length at each point
  double lookahead_ = 1.0;
  size_t segment_ = 0;  // the segment of the closest point
  double progress_ = 0.0;
};

}  // namespace g2p::mpc
