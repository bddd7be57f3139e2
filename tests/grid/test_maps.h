#pragma once
// Maps the tests build (5 cm cells, the map frame's origin at the lower-left corner), as a
// map_server map would hold them: a serpentine maze, a field of pillars, and a room whose
// shortcut is an unknown (never seen) doorway. Shared by tests/grid and tests/mpc.

#include <cmath>
#include <string>

#include "g2p/grid/map_io.h"
#include "g2p/grid/occupancy_grid.h"

namespace g2p::grid::test_maps {

// cells whose centres lie in [x0, x1] x [y0, y1] (metres) take `value`
inline void FillRect(OccupancyGrid* g, double x0, double y0, double x1, double y1, int8_t value) {
  for (int cy = 0; cy < g->height(); ++cy)
    for (int cx = 0; cx < g->width(); ++cx) {
      const Eigen::Vector2d c = g->CellCenter(cx, cy);
      if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) g->at(cx, cy) = value;
    }
}

// a free room of w x h metres with walls `wall` thick
inline OccupancyGrid Room(double w, double h, double wall = 0.2) {
  OccupancyGrid g(int(std::lround(w / 0.05)), int(std::lround(h / 0.05)), 0.05, Pose2(),
                  OccupancyGrid::kFree);
  FillRect(&g, 0, 0, w, wall, OccupancyGrid::kOccupied);
  FillRect(&g, 0, h - wall, w, h, OccupancyGrid::kOccupied);
  FillRect(&g, 0, 0, wall, h, OccupancyGrid::kOccupied);
  FillRect(&g, w - wall, 0, w, h, OccupancyGrid::kOccupied);
  return g;
}

// 10 x 8 m, three corridors joined as an S: wall A (y 2.5-2.7) from the left wall to x = 7.6,
// wall B (y 5.1-5.3) from x = 2.4 to the right wall. From kMazeStart (bottom left) to kMazeGoal
// (top right) the way is right, up through A's gap, left, up through B's gap, right (about 20 m);
// the straight line runs into wall B from below, where a local planner stalls.
inline OccupancyGrid MakeMaze() {
  OccupancyGrid g = Room(10.0, 8.0);
  FillRect(&g, 0.0, 2.5, 7.6, 2.7, OccupancyGrid::kOccupied);
  FillRect(&g, 2.4, 5.1, 10.0, 5.3, OccupancyGrid::kOccupied);
  return g;
}
inline const Pose2 kMazeStart(1.2, 1.3, 0.0);
inline const Eigen::Vector2d kMazeGoal(8.8, 6.6);

// 10 x 6 m with round pillars of radius 0.25 m on a 1.5 m lattice (x = 2, 3.5 .. 8, y = 1.5, 3,
// 4.5), every other row shifted by 0.75 m: the gaps between pillars are 1.0-1.2 m
inline OccupancyGrid MakePillars() {
  OccupancyGrid g = Room(10.0, 6.0);
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 5; ++col) {
      const Eigen::Vector2d c(2.0 + 1.5 * col + (row % 2) * 0.75, 1.5 + 1.5 * row);
      for (int cy = 0; cy < g.height(); ++cy)
        for (int cx = 0; cx < g.width(); ++cx)
          if ((g.CellCenter(cx, cy) - c).norm() <= 0.25) g.at(cx, cy) = OccupancyGrid::kOccupied;
    }
  return g;
}

// 10 x 6 m split by a wall at x = 4.9-5.1 with two openings: a known one at the bottom
// (y 0.2-1.6) and, straight between kUnknownStart and kUnknownGoal, a doorway (y 3.0-4.4) whose
// cells are unknown. `bottom_open` false closes the known opening.
inline OccupancyGrid MakeUnknownDoor(bool bottom_open = true) {
  OccupancyGrid g = Room(10.0, 6.0);
  FillRect(&g, 4.9, 0.0, 5.1, 6.0, OccupancyGrid::kOccupied);
  if (bottom_open) FillRect(&g, 4.9, 0.2, 5.1, 1.6, OccupancyGrid::kFree);
  FillRect(&g, 4.5, 3.0, 5.5, 4.4, OccupancyGrid::kUnknown);
  return g;
}
inline const Eigen::Vector2d kUnknownStart(1.0, 3.7);
inline const Eigen::Vector2d kUnknownGoal(9.0, 3.7);

// `grid` through the map writer and reader, as a map file would give it (dir/name.yaml)
inline OccupancyGrid ThroughMapFile(const OccupancyGrid& grid, const std::string& dir,
                                    const std::string& name) {
  const std::string path = dir + "/" + name + ".yaml";
  SaveMap(grid, path);
  return LoadMap(path);
}

}  // namespace g2p::grid::test_maps
