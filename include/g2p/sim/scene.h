#pragma once
/// The generated MJCF scene: room, static clutter, the robot and the person's mocap segments.
///
/// Geom groups (used by the LiDAR's mj_ray mask and by the renderer):
///   0 static scene (walls, pillars, tables), 1 person, 2 robot, 3 floor.
/// The LiDAR sees groups 0 and 1 only, so it never hits the robot itself or the floor.
/// Everything is kinematic: robot and person segments are mocap bodies; no physics step is taken.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "g2p/sim/config.h"

namespace g2p::sim {

inline constexpr int kGroupStatic = 0;
inline constexpr int kGroupPerson = 1;
inline constexpr int kGroupRobot = 2;
inline constexpr int kGroupFloor = 3;

/// A static obstacle's footprint on the floor (world frame): an oriented box or a circle.
struct StaticObstacle {
  enum class Kind { kBox, kCircle };
  Kind kind = Kind::kBox;
  std::string name;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double half_x = 0.0, half_y = 0.0, yaw = 0.0;  // kBox
  double radius = 0.0;                            // kCircle
  double height = 0.0;                            // m
};

/// The room's static footprint: what walls and clutter occupy, and the floor's extent.
struct SceneLayout {
  std::vector<StaticObstacle> obstacles;
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;  // floor extent (world), m
  double wall_height = 3.0;
};

/// The layout of a room config: four walls around the floor rectangle plus pillars and tables, or
/// (when room.map_yaml is set) one box per merged rectangle of occupied map cells. Throws
/// g2p::Error when the map cannot be read.
SceneLayout MakeLayout(const RoomConfig& room);

/// The MJCF text of the whole scene with the gesturing person and `bystanders` more people.
/// Person geoms are placeholders; World sets their sizes and colours from the participant style
/// at Reset. Throws g2p::Error unless 0 <= bystanders <= kMaxBystanders.
std::string BuildSceneXml(const SimConfig& config, const RoomConfig& room,
                          const SceneLayout& layout, int bystanders = 0);

/// The MJCF names of person `person` (0 the gesturing person, i >= 1 bystander i - 1): mocap
/// bodies <body_prefix><segment name>, geoms <geom_prefix><segment name>_<k>.
struct PersonNames {
  std::string body_prefix, geom_prefix;
};
PersonNames PersonNamesOf(int person);

/// Distance from a point to the nearest obstacle's surface (m; 0 when inside one), and the index
/// of that obstacle in `layout.obstacles` (-1 when there is none).
double PointClearance(const SceneLayout& layout, const Eigen::Vector2d& p, int* nearest = nullptr);

}  // namespace g2p::sim
