#include "g2p/mpc/reference/scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace g2p::mpc::reference {
namespace {

TEST(ObstacleTest, SignedDistanceOfDiscsAndBoxes) {
  Obstacle disc;
  disc.center = {1.0, 1.0};
  disc.radius = 0.5;
  EXPECT_NEAR(disc.Distance({3.0, 1.0}), 1.5, 1e-12);
  EXPECT_NEAR(disc.Distance({1.0, 1.2}), -0.3, 1e-12);
  Obstacle box;
  box.center = {0.0, 0.0};
  box.half_extents = {1.0, 0.5};
  EXPECT_NEAR(box.Distance({3.0, 0.0}), 2.0, 1e-12);          // beside a face
  EXPECT_NEAR(box.Distance({4.0, 4.5}), 5.0, 1e-12);          // off a corner: (3, 4)
  EXPECT_NEAR(box.Distance({0.5, 0.1}), -0.4, 1e-12);         // inside: depth to the nearest face
  EXPECT_NEAR(box.Distance({1.0, 0.0}), 0.0, 1e-12);
}

TEST(SceneTest, ClearanceIsTheNearestWallOrObstacle) {
  Obstacle disc;
  disc.center = {5.0, 4.0};
  disc.radius = 0.3;
  const Scene s = MakeRoom(10.0, 8.0, {disc}, 0.1);
  EXPECT_NEAR(s.Clearance({1.0, 4.0}), 1.0, 1e-12);  // the west wall
  EXPECT_NEAR(s.Clearance({5.0, 7.5}), 0.5, 1e-12);  // the north wall
  EXPECT_NEAR(s.Clearance({4.0, 4.0}), 0.7, 1e-12);  // the disc
  EXPECT_LT(s.Clearance({5.0, 4.1}), 0.0);
  EXPECT_LT(s.Clearance({-0.05, 4.0}), 0.0) << "inside the wall";
  // a footprint circle of radius 0.2 at (0.6, 0) ahead of the robot at (3.9, 4) facing +x
  Footprint fp;
  fp.count = 1;
  fp.radius = 0.2;
  fp.centers[0] = {0.6, 0.0};
  EXPECT_NEAR(s.FootprintClearance(fp, State(3.9, 4.0, 0.0)), 0.5 - 0.3 - 0.2, 1e-12);
  EXPECT_NEAR(s.FootprintClearance(fp, State(3.9, 4.0, std::numbers::pi)), 1.7 - 0.3 - 0.2,
              1e-12);
}

TEST(SceneTest, MakeRoomRasterizesWallsAndObstaclesByCellCentre) {
  Obstacle box;
  box.center = {2.0, 1.0};
  box.half_extents = {0.5, 0.25};
  const Scene s = MakeRoom(4.0, 3.0, {box}, 0.05);
  for (int cy = 0; cy < s.grid.height(); ++cy)
    for (int cx = 0; cx < s.grid.width(); ++cx) {
      const bool inside = s.Clearance(s.grid.CellCenter(cx, cy)) < 0.0;
      ASSERT_EQ(s.grid.at(cx, cy),
                inside ? grid::OccupancyGrid::kOccupied : grid::OccupancyGrid::kFree)
          << cx << "," << cy;
    }
  // inside the room only the box's 20 x 10 cell centres are occupied, outside it all are walls
  int room = 0, walls = 0, wall_cells = 0;
  for (int cy = 0; cy < s.grid.height(); ++cy)
    for (int cx = 0; cx < s.grid.width(); ++cx) {
      const Eigen::Vector2d c = s.grid.CellCenter(cx, cy);
      const bool in_room = c.x() > 0 && c.x() < 4 && c.y() > 0 && c.y() < 3;
      const bool occupied = s.grid.at(cx, cy) == grid::OccupancyGrid::kOccupied;
      if (in_room) room += occupied;
      else walls += occupied, ++wall_cells;
    }
  EXPECT_EQ(room, 20 * 10);
  EXPECT_EQ(walls, wall_cells);
  EXPECT_GT(wall_cells, 2 * (80 + 60) * 2);
}

TEST(SceneTest, PersonSceneIsTheIssuesScene) {
  const Scene s = MakePersonScene();
  EXPECT_EQ(s.width, 10.0);
  EXPECT_EQ(s.height, 8.0);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].center, Eigen::Vector2d(5.0, 4.0));
  EXPECT_EQ(s.obstacles[0].radius, 0.3);
  EXPECT_EQ(s.start.x, 1.0);
  EXPECT_EQ(s.start.y, 4.0);
  EXPECT_EQ(s.goal, Eigen::Vector2d(9.0, 4.0));
}

TEST(SceneTest, RandomScenesKeepTheirPromisesAndAreSeeded) {
  for (int i = 0; i < 30; ++i) {
    const Scene s = MakeRandomScene(7, i, 0.1);
    EXPECT_GE(s.width, 8.0);
    EXPECT_LE(s.width, 12.0);
    EXPECT_GE(s.height, 6.0);
    EXPECT_LE(s.height, 9.0);
    const double d = (s.goal - s.start.translation()).norm();
    EXPECT_GE(d, 3.0 - 1e-9) << i;
    EXPECT_LE(d, 8.0 + 1e-9) << i;
    EXPECT_GE(s.obstacles.size(), 1u) << i;
    EXPECT_LE(s.obstacles.size(), 5u) << i;
    for (const Eigen::Vector2d& p : {s.start.translation(), s.goal}) {
      EXPECT_GE(std::min({p.x(), s.width - p.x(), p.y(), s.height - p.y()}), 0.8 - 1e-9) << i;
      for (const Obstacle& o : s.obstacles) EXPECT_GE(o.Distance(p), 0.9) << i;
    }
  }
  const Scene a = MakeRandomScene(7, 3, 0.1), b = MakeRandomScene(7, 3, 0.1),
              c = MakeRandomScene(8, 3, 0.1);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.obstacles.size(), b.obstacles.size());
  EXPECT_NE(a.goal, c.goal);
}

}  // namespace
}  // namespace g2p::mpc::reference
