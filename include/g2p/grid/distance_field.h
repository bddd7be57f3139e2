#pragma once
/// Exact signed Euclidean distance field of an OccupancyGrid, with bilinear interpolation.
///
/// At a cell centre the value is exact (Felzenszwalb-Huttenlocher two-pass squared EDT):
/// - a free cell holds +(distance from its centre to the nearest occupied cell centre);
/// - an occupied cell holds -(distance from its centre to the nearest free cell centre);
/// in metres. Unknown cells count as free unless `unknown_is_occupied`. A grid with no occupied
/// cell gives `max_distance` everywhere (the field is also clamped to +/- max_distance).
/// Between centres the field is bilinear; outside the grid the nearest edge value is used (the
/// gradient there points along the edge only). Evaluation allocates nothing.

#include <Eigen/Core>
#include <vector>

#include "g2p/grid/occupancy_grid.h"

namespace g2p::grid {

struct DistanceFieldOptions {
  int8_t occupied_threshold = 65;   // cells >= this are obstacles (map_server's default 0.65)
  bool unknown_is_occupied = false; // LiDAR grids are mostly unknown: treat unknown as free
  double max_distance = 10.0;       // m; clamp so an empty grid has a finite field
};

class DistanceField {
 public:
  DistanceField() = default;
  explicit DistanceField(const OccupancyGrid& grid, const DistanceFieldOptions& options = {});

  /// Recomputes in place for a new grid (reuses buffers when sizes match: no allocation then).
  void Update(const OccupancyGrid& grid);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Pose2& origin() const { return origin_; }
  const DistanceFieldOptions& options() const { return options_; }

  /// Exact signed distance at the centre of cell (cx, cy), metres.
  double AtCell(int cx, int cy) const { return values_[size_t(cy) * width_ + cx]; }
  const std::vector<double>& values() const { return values_; }

  /// Bilinearly interpolated signed distance at a world (parent-frame) point, metres.
  double Distance(const Eigen::Vector2d& p) const;
  /// Distance plus its gradient (d/dx, d/dy in the parent frame) and, when `hessian` is not null,
  /// the Hessian of the bilinear interpolant (only the xy cross term is non-zero inside a cell).
  double Evaluate(const Eigen::Vector2d& p, Eigen::Vector2d* gradient,
                  Eigen::Matrix2d* hessian = nullptr) const;

 private:
  DistanceFieldOptions options_;
  int width_ = 0, height_ = 0;
  double resolution_ = 1.0;
  Pose2 origin_;
  std::vector<double> values_;
  // scratch for the transform, kept to avoid allocation on Update
  std::vector<double> f_, d_, z_, outside_, inside_;
  std::vector<int> v_;
};

}  // namespace g2p::grid
