#pragma once
/// A figure of a closed-loop run: the occupancy map and the signed distance field side by side,
/// each with the path, footprints along it, the start and the goal.

#include <string>
#include <vector>

#include "g2p/core/pose2.h"
#include "g2p/grid/distance_field.h"
#include "g2p/grid/occupancy_grid.h"
#include "g2p/mpc/costs.h"

namespace g2p::mpc {

struct PlanFigure {
  std::string title;
  std::vector<Pose2> path;               // frame of the grid's parent
  std::vector<Eigen::Vector2d> global_path;  // the path the MPC followed; empty: none
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  double max_distance = 2.0;             // m, the colour map saturates here
  int footprint_every = 10;              // draw the footprint circles every n poses
  int panel_px = 700;                    // width of each of the two panels, pixels
};

/// Writes the figure as PNG (atomic). Throws g2p::Error when the grid is empty or the file cannot
/// be written.
void WritePlanFigure(const std::string& path, const grid::OccupancyGrid& grid,
                     const grid::DistanceField& field, const Footprint& footprint,
                     const PlanFigure& figure);

}  // namespace g2p::mpc
