#pragma once
/// A 2D occupancy grid with nav_msgs/OccupancyGrid conventions.
///
/// - `resolution` metres per cell; `origin` is the pose of the corner of cell (0, 0) in the grid's
///   parent frame (for map_server maps: the `map` frame; for LiDAR grids: the robot frame).
/// - data is row-major: index = cy * width + cx; cx grows along the origin's x axis, cy along its
/// y.
/// - values: 0 free, 100 occupied, -1 unknown (values in between are occupancy probabilities in
///   percent, as in ROS; IsOccupied() uses >= occupied_threshold).

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "g2p/core/pose2.h"

namespace g2p::grid {

class OccupancyGrid {
 public:
  static constexpr int8_t kFree = 0;
  static constexpr int8_t kOccupied = 100;
  static constexpr int8_t kUnknown = -1;

  OccupancyGrid() = default;
  /// Throws g2p::Error when width/height are not positive or resolution is not > 0 and finite.
  OccupancyGrid(int width, int height, double resolution, const Pose2& origin = {},
                int8_t fill = kUnknown);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Pose2& origin() const { return origin_; }
  void set_origin(const Pose2& origin) { origin_ = origin; }
  size_t size() const { return data_.size(); }
  bool empty() const { return data_.empty(); }

  bool InBounds(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width_ && cy < height_; }
  int8_t at(int cx, int cy) const { return data_[size_t(cy) * width_ + cx]; }
  int8_t& at(int cx, int cy) { return data_[size_t(cy) * width_ + cx]; }
  std::span<const int8_t> data() const { return data_; }
  std::vector<int8_t>& mutable_data() { return data_; }
  void Fill(int8_t value);

  /// World (parent-frame) position of the centre of cell (cx, cy).
  Eigen::Vector2d CellCenter(int cx, int cy) const;
  /// Continuous cell coordinates of a world point: (0.5, 0.5) is the centre of cell (0, 0).
  Eigen::Vector2d WorldToGrid(const Eigen::Vector2d& p) const;
  /// World point of continuous cell coordinates (inverse of WorldToGrid).
  Eigen::Vector2d GridToWorld(const Eigen::Vector2d& g) const;
  /// The cell containing a world point; false (and outputs untouched) when it is outside.
  bool WorldToCell(const Eigen::Vector2d& p, int* cx, int* cy) const;

  /// Counts of free (0), occupied (>= occupied_threshold) and unknown (-1) cells.
  struct Counts {
    int64_t free = 0, occupied = 0, unknown = 0, other = 0;
  };
  Counts Count(int8_t occupied_threshold = 65) const;

  /// Same size, resolution, origin (x, y, theta compared exactly) and cells.
  bool operator==(const OccupancyGrid& o) const;

 private:
  int width_ = 0, height_ = 0;
  double resolution_ = 0.05;
  Pose2 origin_;
  std::vector<int8_t> data_;
};

}  // namespace g2p::grid
