#pragma once
/// Test and benchmark scenes for the MPC (library g2p_mpc_reference, not part of g2p_mpc): a
/// rectangular room with walls and a few round or box obstacles, rasterized into an OccupancyGrid,
/// with the exact geometry kept for clearance checks.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "g2p/core/pose2.h"
#include "g2p/grid/occupancy_grid.h"
#include "g2p/mpc/costs.h"

namespace g2p::mpc::reference {

/// A round obstacle (radius > 0) or an axis-aligned box (half_extents > 0), in the map frame.
struct Obstacle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;                                    // m, round when > 0
  Eigen::Vector2d half_extents = Eigen::Vector2d::Zero();  // m, box when radius == 0
  /// Signed distance from p to the obstacle's boundary (negative inside), m.
  double Distance(const Eigen::Vector2d& p) const;
};

struct Scene {
  double width = 10.0, height = 8.0;  // m, room interior is [0, width] x [0, height]
  double wall = 0.1;                  // m, wall thickness (outside the interior)
  std::vector<Obstacle> obstacles;
  grid::OccupancyGrid grid;           // frame: map, origin at (-wall, -wall)
  Pose2 start;
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();

  /// Exact distance from p to the nearest wall or obstacle, m (negative inside one).
  double Clearance(const Eigen::Vector2d& p) const;
  /// Exact smallest clearance of the footprint circles at state x (circle distance - radius).
  double FootprintClearance(const Footprint& footprint, const State& x) const;
};

/// A room with the given obstacles rasterized at `resolution` (a cell is occupied when its centre
/// lies inside a wall or an obstacle; everything else is free).
Scene MakeRoom(double width, double height, std::vector<Obstacle> obstacles,
               double resolution = 0.05);

/// Scene `index` of the seeded random set: an 8-12 x 6-9 m room, 1-5 round or box obstacles near
/// the start-goal line, a goal 3-8 m from the start, both at least 0.9 m from every obstacle and
/// 0.8 m from the walls.
Scene MakeRandomScene(uint64_t seed, int index, double resolution = 0.05);

/// The closed-loop scene of the issue: a 10 x 8 m room, start (1, 4, 0), goal (9, 4), and a
/// person-sized (0.3 m radius) round obstacle on the straight line at (5, 4).
Scene MakePersonScene(double resolution = 0.05);

}  // namespace g2p::mpc::reference
