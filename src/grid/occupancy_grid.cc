#include "g2p/grid/occupancy_grid.h"

#include <algorithm>
#include <cmath>

#include "g2p/core/error.h"

namespace g2p::grid {

OccupancyGrid::OccupancyGrid(int width, int height, double resolution, const Pose2& origin,
                             int8_t fill)
    : width_(width), height_(height), resolution_(resolution), origin_(origin) {
  Require(width > 0 && height > 0, "OccupancyGrid: size must be positive, got {} x {}", width,
          height);
  Require(std::isfinite(resolution) && resolution > 0.0,
          "OccupancyGrid: resolution must be a finite value > 0, got {}", resolution);
  Require(origin.IsFinite(), "OccupancyGrid: origin must be finite, got ({}, {}, {})", origin.x,
          origin.y, origin.theta);
  data_.assign(size_t(width) * size_t(height), fill);
}

void OccupancyGrid::Fill(int8_t value) { std::fill(data_.begin(), data_.end(), value); }

Eigen::Vector2d OccupancyGrid::CellCenter(int cx, int cy) const {
  return GridToWorld({cx + 0.5, cy + 0.5});
}

Eigen::Vector2d OccupancyGrid::WorldToGrid(const Eigen::Vector2d& p) const {
  return origin_.InverseTransformPoint(p) / resolution_;
}

Eigen::Vector2d OccupancyGrid::GridToWorld(const Eigen::Vector2d& g) const {
  return origin_.TransformPoint(g * resolution_);
}

bool OccupancyGrid::WorldToCell(const Eigen::Vector2d& p, int* cx, int* cy) const {
  const Eigen::Vector2d g = WorldToGrid(p);
  // floor, not truncation, so that points just left of / below the grid are outside
  const double fx = std::floor(g.x()), fy = std::floor(g.y());
  if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)) return false;
  *cx = int(fx);
  *cy = int(fy);
  return true;
}

bool OccupancyGrid::operator==(const OccupancyGrid& o) const {
  return width_ == o.width_ && height_ == o.height_ && resolution_ == o.resolution_ &&
         origin_.x == o.origin_.x && origin_.y == o.origin_.y && origin_.theta == o.origin_.theta &&
         data_ == o.data_;
}

OccupancyGrid::Counts OccupancyGrid::Count(int8_t occupied_threshold) const {
  Counts c;
  for (const int8_t v : data_) {
    if (v == kUnknown) {
      ++c.unknown;
    } else if (v == kFree) {
      ++c.free;
    } else if (v >= occupied_threshold) {
      ++c.occupied;
    } else {
      ++c.other;
    }
  }
  return c;
}

}  // namespace g2p::grid
