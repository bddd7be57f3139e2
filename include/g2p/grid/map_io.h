#pragma once
/// ROS map_server maps: a YAML file plus a PGM (or PNG) image.
///
/// YAML keys: image (relative to the YAML's folder), resolution (m/cell), origin [x, y, yaw]
/// (pose of the lower-left pixel), negate (0/1), occupied_thresh, free_thresh, mode
/// (trinary | scale | raw, default trinary). The image's top row is the grid's highest-y row.
/// Semantics as map_server: p = (255 - pixel) / 255 (or pixel / 255 when negate);
/// trinary: p > occupied_thresh -> 100, p < free_thresh -> 0, else -1;
/// scale: as trinary but in-between values become 99 * (p - free) / (occupied - free) (rounded);
/// raw: the pixel value itself (0..100, others -1).

#include <string>

#include "g2p/grid/occupancy_grid.h"

namespace g2p::grid {

enum class MapMode { kTrinary, kScale, kRaw };

struct MapMetadata {
  std::string image;  // as written in the YAML
  double resolution = 0.05;
  Pose2 origin;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::kTrinary;
};

/// Loads a map_server YAML and its image. Throws g2p::Error naming the file and the key on a
/// malformed YAML, a missing image, a bad image, or out-of-range thresholds.
OccupancyGrid LoadMap(const std::string& yaml_path, MapMetadata* metadata = nullptr);

/// Writes `<yaml_path>` and a PGM beside it (same stem), as map_saver does (trinary, 254 free,
/// 0 occupied, 205 unknown). Both files are written atomically.
void SaveMap(const OccupancyGrid& grid, const std::string& yaml_path,
             double occupied_thresh = 0.65, double free_thresh = 0.196);

}  // namespace g2p::grid
