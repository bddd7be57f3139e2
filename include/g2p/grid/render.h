#pragma once
/// Pictures of occupancy grids: the map with its signed distance field drawn as a colour map.

#include <string>

#include "g2p/core/canvas.h"
#include "g2p/grid/distance_field.h"
#include "g2p/grid/occupancy_grid.h"

namespace g2p::grid {

struct MapRenderOptions {
  int map_size_px = 1000;      // pixels along the map's longer side
  double max_distance = 2.0;   // m; the colour map saturates at this clearance
  double contour_step = 0.25;  // m between iso-distance lines; 0 draws none
  std::string title;           // drawn above the map; "" for none
};

/// Draws `grid` in its own frame (x right, y up; the origin's yaw is not applied): free cells
/// coloured by the bilinear signed distance of `field` (viridis, 0 .. max_distance), occupied
/// cells dark, unknown cells light grey, iso-distance contours, axis ticks in metres of the
/// parent frame (when the origin is not rotated), a scale bar and a colour bar. Returns RGB.
/// Throws g2p::Error when the grid is empty or field and grid differ in size.
Image RenderMap(const OccupancyGrid& grid, const DistanceField& field,
                const MapRenderOptions& options = {});

}  // namespace g2p::grid
