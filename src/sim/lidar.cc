#include "g2p/sim/lidar.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace g2p::sim {

grid::OccupancyGrid MakeEgocentricGrid(const OccupancyConfig& c) {
  const double half = 0.5 * c.size * c.resolution;
  return grid::OccupancyGrid(c.size, c.size, c.resolution,
                             Pose2(-half, half, -0.5 * std::numbers::pi),
                             grid::OccupancyGrid::kUnknown);
}

namespace {
// continuous cell coordinates of a robot-frame point (layout documented in world.h)
inline void ToCellF(const grid::OccupancyGrid& g, double x, double y, double* fx, double* fy) {
  const double half_w = 0.5 * g.width() * g.resolution();
  const double half_h = 0.5 * g.height() * g.resolution();
  *fx = (half_w - y) / g.resolution();
  *fy = (half_h + x) / g.resolution();
}
}  // namespace

bool RobotPointToCell(const grid::OccupancyGrid& g, const Eigen::Vector2d& p, int* cx, int* cy) {
  double fx, fy;
  ToCellF(g, p.x(), p.y(), &fx, &fy);
  const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
  if (!g.InBounds(ix, iy)) return false;
  *cx = ix;
  *cy = iy;
  return true;
}

void ScanToOccupancy(std::span<const double> ranges, int planes, int beams, double range_max,
                     double sensor_forward, grid::OccupancyGrid* grid) {
  grid::OccupancyGrid& g = *grid;
  g.Fill(grid::OccupancyGrid::kUnknown);
  int8_t* data = g.mutable_data().data();
  const int W = g.width(), H = g.height();
  int sx, sy;
  if (!RobotPointToCell(g, {sensor_forward, 0.0}, &sx, &sy)) return;
  const double step = 2.0 * std::numbers::pi / beams;
  // free space: one trace per beam direction, out to the farthest return over the planes
  for (int b = 0; b < beams; ++b) {
    double r = -1.0;
    bool any_miss = false, any_valid = false;
    for (int p = 0; p < planes; ++p) {
      const double v = ranges[size_t(p) * beams + b];
      if (std::isnan(v)) continue;  // a missing beam says nothing
      any_valid = true;
      if (v < 0) any_miss = true;
      else r = std::max(r, v);
    }
    if (!any_valid) continue;
    if (any_miss) r = range_max;
    const double a = b * step;
    double fx, fy;
    ToCellF(g, sensor_forward + r * std::cos(a), r * std::sin(a), &fx, &fy);
    const int ex = static_cast<int>(std::floor(fx)), ey = static_cast<int>(std::floor(fy));
    // Bresenham from the sensor cell; the line leaves the (convex) grid at most once
    int x = sx, y = sy;
    const int dx = std::abs(ex - sx), dy = -std::abs(ey - sy);
    const int ix = sx < ex ? 1 : -1, iy = sy < ey ? 1 : -1;
    int err = dx + dy;
    while (true) {
      if (x < 0 || y < 0 || x >= W || y >= H) break;
      data[size_t(y) * W + x] = grid::OccupancyGrid::kFree;
      if (x == ex && y == ey) break;
      const int e2 = 2 * err;
      if (e2 >= dy) err += dy, x += ix;
      if (e2 <= dx) err += dx, y += iy;
    }
  }
  // returns: occupied, after all free marking so a hit is never cleared by another beam
  for (int p = 0; p < planes; ++p) {
    for (int b = 0; b < beams; ++b) {
      const double r = ranges[size_t(p) * beams + b];
      if (!(r >= 0)) continue;  // no return, or a missing beam (NaN)
      const double a = b * step;
      double fx, fy;
      ToCellF(g, sensor_forward + r * std::cos(a), r * std::sin(a), &fx, &fy);
      const int cx = static_cast<int>(std::floor(fx)), cy = static_cast<int>(std::floor(fy));
      if (cx >= 0 && cy >= 0 && cx < W && cy < H)
        data[size_t(cy) * W + cx] = grid::OccupancyGrid::kOccupied;
    }
  }
}

Image OccupancyImage(const grid::OccupancyGrid& g) {
  Image img(g.width(), g.height(), 3);
  for (int cy = 0; cy < g.height(); ++cy) {
    for (int cx = 0; cx < g.width(); ++cx) {
      const int8_t v = g.at(cx, cy);
      const uint8_t c = v < 0 ? 150 : v >= 65 ? 0 : 255;
      uint8_t* px = img.at(cx, g.height() - 1 - cy);
      px[0] = px[1] = px[2] = c;
    }
  }
  int rx, ry;
  if (RobotPointToCell(g, {0.0, 0.0}, &rx, &ry)) {
    uint8_t* px = img.at(rx, g.height() - 1 - ry);
    px[0] = 220, px[1] = 30, px[2] = 30;
  }
  return img;
}

}  // namespace g2p::sim
