#include "g2p/mpc/global_path.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "g2p/core/error.h"
#include "g2p/grid/distance_field.h"
#include "g2p/grid/occupancy_grid.h"
#include "g2p/mpc/mpc_controller.h"

namespace g2p::mpc {

PathFollower::PathFollower(std::vector<Eigen::Vector2d> path, double lookahead)
    : points_(std::move(path)), lookahead_(lookahead) {
  Require(!points_.empty(), "PathFollower: the path is empty");
  Require(std::isfinite(lookahead) && lookahead > 0.0,
          "PathFollower: lookahead must be finite and > 0, got {}", lookahead);
  s_.resize(points_.size());
  s_[0] = 0.0;
  for (size_t i = 0; i < points_.size(); ++i) {
    Require(points_[i].allFinite(), "PathFollower: path point {} is not finite", i);
    if (i > 0) s_[i] = s_[i - 1] + (points_[i] - points_[i - 1]).norm();
  }
}

void PathFollower::Reset() {
  segment_ = 0;
  progress_ = 0.0;
}

Eigen::Vector2d PathFollower::PointAt(double s) const {
  if (points_.empty()) return Eigen::Vector2d::Zero();
  if (!(s > 0.0)) return points_.front();
  if (s >= s_.back()) return points_.back();
  // the segment [i, i + 1] with s_[i] <= s < s_[i + 1]
  const size_t i = size_t(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()) - 1;
  const double len = s_[i + 1] - s_[i];
  const double t = len > 0.0 ? (s - s_[i]) / len : 0.0;
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

Eigen::Vector2d PathFollower::Target(const Eigen::Vector2d& p) {
  if (points_.empty()) return p;
  if (points_.size() == 1) return points_.front();
  // the closest point on the segments from the current one up to lookahead + 1 m beyond the
  // carrot; progress only moves forward
  const double window_end = progress_ + 2.0 * lookahead_ + 1.0;
  double best = std::numeric_limits<double>::infinity();
  size_t best_segment = segment_;
  double best_s = progress_;
  for (size_t i = segment_; i + 1 < points_.size() && s_[i] <= window_end; ++i) {
    const Eigen::Vector2d ab = points_[i + 1] - points_[i];
    const double len = s_[i + 1] - s_[i];
    double t = len > 0.0 ? std::clamp((p - points_[i]).dot(ab) / (len * len), 0.0, 1.0) : 0.0;
    double s = s_[i] + t * len;
    if (s < progress_) {  // only on the current segment: not behind the progress made
      s = progress_;
      t = len > 0.0 ? (s - s_[i]) / len : 0.0;
    }
    const double d = (p - (points_[i] + t * ab)).squaredNorm();
    if (d < best) {
      best = d;
      best_segment = i;
      best_s = s;
    }
  }
  segment_ = best_segment;
  progress_ = best_s;
  return PointAt(progress_ + lookahead_);
}

MapRunResult RunClosedLoopOnMap(MpcController& controller, const grid::OccupancyGrid& map,
                                const grid::DistanceField& field, const Pose2& start,
                                const Eigen::Vector2d& goal, const ClosedLoopOptions& options,
                                const ClosedLoopObserver& observer) {
  MapRunResult out;
  const GlobalPathConfig& config = controller.config().global_path;
  if (!config.enabled) {
    out.loop = RunClosedLoop(controller, start, goal, field, options, observer);
    return out;
  }
  grid::GlobalPlanner planner(config.planner());
  const auto t0 = std::chrono::steady_clock::now();
  out.path = planner.Plan(map, field, start.translation(), goal);
  out.plan_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!out.path.ok()) {
    out.loop.poses.push_back(start);
    out.loop.final_distance = (start.translation() - goal).norm();
    return out;
  }
  PathFollower follower(out.path.points, config.lookahead);
  ClosedLoopOptions guided = options;
  guided.follower = &follower;
  out.followed_path = true;
  out.loop = RunClosedLoop(controller, start, goal, field, guided, observer);
  return out;
}

}  // namespace g2p::mpc
