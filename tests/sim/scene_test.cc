// The room's static layout and the generated MJCF (g2p/sim/scene.h).
#include "g2p/sim/scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "g2p/core/error.h"
#include "g2p_test_support.h"

namespace g2p::sim {
namespace {

using ::testing::HasSubstr;
using test_support::ErrorOf;

const StaticObstacle& Named(const SceneLayout& layout, const std::string& name) {
  for (const auto& o : layout.obstacles)
    if (o.name == name) return o;
  throw std::runtime_error("no obstacle " + name);
}

TEST(MakeLayout, FourWallsAroundTheFloorThenPillarsAndTables) {
  RoomConfig room;
  room.width = 10;
  room.depth = 6;
  room.wall_thickness = 0.2;
  room.pillars.push_back({2.0, 1.0, 0.3, 2.5});
  room.tables.push_back({-2.0, -1.0, 90.0, 1.2, 0.6, 0.75});
  const SceneLayout L = MakeLayout(room);
  EXPECT_EQ(L.x_min, -5);
  EXPECT_EQ(L.x_max, 5);
  EXPECT_EQ(L.y_min, -3);
  EXPECT_EQ(L.y_max, 3);
  ASSERT_EQ(L.obstacles.size(), 6u);
  const StaticObstacle& east = Named(L, "wall_east");
  EXPECT_EQ(east.kind, StaticObstacle::Kind::kBox);
  EXPECT_NEAR(east.centre.x(), 5.1, 1e-12) << "outside the floor rectangle";
  EXPECT_NEAR(east.half_x, 0.1, 1e-12);
  EXPECT_NEAR(Named(L, "wall_north").centre.y(), 3.1, 1e-12);
  const StaticObstacle& pillar = Named(L, "pillar_0");
  EXPECT_EQ(pillar.kind, StaticObstacle::Kind::kCircle);
  EXPECT_EQ(pillar.radius, 0.3);
  EXPECT_EQ(pillar.height, 2.5);
  const StaticObstacle& table = Named(L, "table_0");
  EXPECT_NEAR(table.half_x, 0.6, 1e-12);
  EXPECT_NEAR(table.half_y, 0.3, 1e-12);
  EXPECT_NEAR(table.yaw, M_PI / 2, 1e-12);
}

TEST(MakeLayout, MapYamlGivesBlocksOfOccupiedCellsAndTheMapsExtent) {
  RoomConfig room;
  room.map_yaml = std::string(G2P_SOURCE_DIR) + "/tests/mpc/data/room.yaml";
  const SceneLayout L = MakeLayout(room);
  // 204 x 164 cells of 0.05 m from (-0.1, -0.1)
  EXPECT_NEAR(L.x_min, -0.1, 1e-9);
  EXPECT_NEAR(L.x_max, 10.1, 1e-9);
  EXPECT_NEAR(L.y_min, -0.1, 1e-9);
  EXPECT_NEAR(L.y_max, 8.1, 1e-9);
  ASSERT_FALSE(L.obstacles.empty());
  EXPECT_EQ(L.obstacles[0].name, "map_0");
  for (const auto& o : L.obstacles) EXPECT_EQ(o.kind, StaticObstacle::Kind::kBox);
  room.map_yaml = "/nonexistent/map.yaml";
  EXPECT_THAT(ErrorOf([&] { MakeLayout(room); }), HasSubstr("/nonexistent/map.yaml"));
}

TEST(PointClearance, DistanceToTheNearestSurfaceAndItsIndex) {
  RoomConfig room;  // 12 x 9 m
  room.pillars.push_back({2.0, 0.0, 0.5, 3.0});
  const SceneLayout L = MakeLayout(room);
  int nearest = -2;
  EXPECT_NEAR(PointClearance(L, {0.0, 0.0}, &nearest), 1.5, 1e-9);
  EXPECT_EQ(L.obstacles[nearest].name, "pillar_0");
  EXPECT_NEAR(PointClearance(L, {-5.0, 0.0}, &nearest), 1.0, 1e-9);
  EXPECT_EQ(L.obstacles[nearest].name, "wall_west");
  EXPECT_EQ(PointClearance(L, {2.1, 0.0}), 0.0) << "inside the pillar";
  SceneLayout empty;
  PointClearance(empty, {0.0, 0.0}, &nearest);
  EXPECT_EQ(nearest, -1);
}

TEST(BuildSceneXml, HasTheRoomTheRobotAndTheCameraInTheirGroups) {
  SimConfig cfg;
  cfg.camera.fovy_deg = 47.5;
  RoomConfig room;
  room.pillars.push_back({2.0, 1.0, 0.3, 2.5});
  room.tables.push_back({-2.0, -1.0, 0.0, 1.2, 0.6, 0.75});
  const std::string xml = BuildSceneXml(cfg, room, MakeLayout(room));
  EXPECT_THAT(xml, HasSubstr("<mujoco model=\"g2p_study_room\">"));
  EXPECT_THAT(xml, HasSubstr("name=\"wall_east\" type=\"box\" group=\"0\""));
  EXPECT_THAT(xml, HasSubstr("name=\"pillar_0\" type=\"cylinder\" group=\"0\""));
  EXPECT_THAT(xml, HasSubstr("<body name=\"table_0\""));
  EXPECT_THAT(xml, HasSubstr("name=\"floor\" type=\"plane\" group=\"3\""));
  EXPECT_THAT(xml, HasSubstr("name=\"robot_base\" type=\"box\" group=\"2\""));
  EXPECT_THAT(xml, HasSubstr("<camera name=\"head_camera\""));
  EXPECT_THAT(xml, HasSubstr("fovy=\"47.5000\""));
  EXPECT_THAT(xml, HasSubstr("</mujoco>"));
}

}  // namespace
}  // namespace g2p::sim
