#pragma once
/// From LiDAR ranges to the egocentric occupancy grid (see Observation for the layout).

#include <Eigen/Core>
#include <span>

#include "g2p/core/canvas.h"
#include "g2p/grid/occupancy_grid.h"
#include "g2p/sim/config.h"

namespace g2p::sim {

/// An all-unknown egocentric grid: robot at the centre, cy along robot +x, cx along robot -y;
/// origin = Pose2(-size*res/2, +size*res/2, -pi/2) in the robot frame.
grid::OccupancyGrid MakeEgocentricGrid(const OccupancyConfig& config);

/// The cell of a robot-frame point in an egocentric grid; false when outside.
bool RobotPointToCell(const grid::OccupancyGrid& grid, const Eigen::Vector2d& p_R, int* cx,
                      int* cy);

/// Rebuilds `grid` in place from one scan: unknown everywhere, free along each beam (Bresenham
/// from the sensor cell to the beam end), occupied at each return. `ranges` is plane-major
/// (planes x beams), beam b at angle 2*pi*b/beams (robot frame, CCW from +x); a value < 0 means no
/// return, and such a beam is free out to `range_max`; NaN is a missing beam (an invalid reading)
/// that marks nothing, so its cells stay unknown unless another beam or plane sees them. The sensor sits at (sensor_forward, 0) in
/// the robot frame. Beams from all planes are projected into the one grid. Allocation-free.
void ScanToOccupancy(std::span<const double> ranges, int planes, int beams, double range_max,
                     double sensor_forward, grid::OccupancyGrid* grid);

/// The grid as a picture with the robot heading up (top row = farthest ahead): free white,
/// occupied black, unknown grey, the robot's cell red. RGB, size x size.
Image OccupancyImage(const grid::OccupancyGrid& egocentric);

}  // namespace g2p::sim
