#pragma once
/// ROS map_server maps: a YAML file plus a PGM (or PNG) image.
///
/// YAML keys: image (relative to the YAML's folder), resolution (m/cell), origin [x, y, yaw]
/// (pose of the lower-left pixel), negate (0/1), occupied_thresh, free_thresh, mode
/// (trinary | scale | raw, default trinary). The image's top row is the grid's highest-y row.
/// Semantics as map_server: p = (255 - pixel) / 255 (or pixel / 255 when negate);
/// trinary: p > occupied_thresh -> 100, p < free_thresh -> 0, else -1;
/// scale: as trinary but in-between values become 99 * (p - free) / (occupied - free) (rounded);
/// raw: the pixel value itself (0..100, others -1; negate does not apply, as in Nav2's
/// map_server; ROS 1's map_server negated raw pixels too).
/// The comparisons are strict, as in map_server: p == occupied_thresh is not occupied and
/// p == free_thresh is not free.
/// Keys image, resolution and origin are required; negate (0), occupied_thresh (0.65),
/// free_thresh (0.196) and mode (trinary) default as shown; other keys are ignored.
/// Images: 8-bit PGM, binary P5 or ascii P2 (maxval < 255 is rescaled to 0..255), or PNG (the
/// mean of the colour channels).

#include <string>

#include "g2p/grid/distance_field.h"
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

/// Loads a map_server YAML and its image. Throws g2p::Error naming the file (and the key and
/// line) on a malformed YAML, a missing key or one of the wrong type, a non-positive resolution,
/// an origin that is not [x, y, yaw], thresholds outside [0, 1] or free >= occupied, a missing
/// image, a bad PGM header, or a wrong pixel count.
OccupancyGrid LoadMap(const std::string& yaml_path, MapMetadata* metadata = nullptr);

/// The distance field options for a map loaded from a file: unknown cells are obstacles (lethal,
/// and kept clear of like any obstacle) unless `allow_unknown` (Nav2's name for planning through
/// them), which counts them free. Egocentric LiDAR grids, mostly unknown, keep
/// DistanceFieldOptions' own default (unknown free) and do not use this.
DistanceFieldOptions MapFieldOptions(bool allow_unknown = false);

/// Writes `<yaml_path>` and a PGM beside it (same stem), as map_saver does (trinary, 254 free,
/// 0 occupied, 205 unknown): cells in [0, 100 free_thresh] are free, cells >= 100
/// occupied_thresh occupied, anything else unknown. Resolution and origin are written so that
/// they read back bit-exactly. Both files are written atomically. Throws g2p::Error on bad
/// thresholds or when a file cannot be written.
void SaveMap(const OccupancyGrid& grid, const std::string& yaml_path, double occupied_thresh = 0.65,
             double free_thresh = 0.196);

}  // namespace g2p::grid
