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
///
/// Algorithm: pass 1 runs down the columns (for a 0/far input the 1D squared transform is the
/// squared distance to the nearest feature in the column: one sweep down, one up); pass 2 is
/// the Felzenszwalb-Huttenlocher lower envelope along each row, done per run of cells of one
/// class (a free run together with the occupied cells that end it, and vice versa), so every
/// cell is transformed once. All arithmetic is on exact integers, so values at cell centres are
/// exactly res * sqrt(integer). The tests compare with a brute-force search cell by cell.

#include <Eigen/Core>
#include <vector>

#include "g2p/grid/occupancy_grid.h"

namespace g2p::grid {

struct DistanceFieldOptions {
  int8_t occupied_threshold = 65;    // cells >= this are obstacles (map_server's default 0.65)
  bool unknown_is_occupied = false;  // LiDAR grids are mostly unknown: treat unknown as free
  double max_distance = 10.0;        // m; clamp so an empty grid has a finite field
};

class DistanceField {
 public:
  DistanceField() = default;
  explicit DistanceField(const OccupancyGrid& grid, const DistanceFieldOptions& options = {});

  /// Recomputes in place for a new grid (reuses buffers when sizes match: no allocation then).
  /// Throws g2p::Error for an empty grid or max_distance <= 0.
  void Update(const OccupancyGrid& grid);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Pose2& origin() const { return origin_; }
  const DistanceFieldOptions& options() const { return options_; }

  /// Exact signed distance at the centre of cell (cx, cy), metres.
  double AtCell(int cx, int cy) const { return values_[size_t(cy) * width_ + cx]; }
  const std::vector<double>& values() const { return values_; }

  /// Bilinearly interpolated signed distance at a world (parent-frame) point, metres. A
  /// default-constructed field gives max_distance everywhere (zero gradient and Hessian).
  double Distance(const Eigen::Vector2d& p) const;
  /// Distance plus its gradient (d/dx, d/dy in the parent frame) and, when `hessian` is not null,
  /// the Hessian of the bilinear interpolant (only the xy cross term is non-zero inside a cell,
  /// in grid axes; it is rotated into the parent frame). Both are the exact derivatives of the
  /// interpolant inside a cell; on the lines through cell centres the one-sided derivative of
  /// the cell above / to the right is used. `gradient` may be null.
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
