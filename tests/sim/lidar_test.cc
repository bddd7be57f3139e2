#include "g2p/sim/lidar.h"

#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <vector>

namespace g2p::sim {
namespace {

TEST(EgocentricGrid, LayoutPutsRobotForwardUpAndLeftLeft) {
  const grid::OccupancyGrid g = MakeEgocentricGrid(OccupancyConfig{});
  ASSERT_EQ(g.width(), 256);
  ASSERT_EQ(g.height(), 256);
  int cx, cy;
  // robot x grows with cy, robot y (left) shrinks cx
  ASSERT_TRUE(RobotPointToCell(g, {2.0, 0.01}, &cx, &cy));
  EXPECT_EQ(cx, 127);
  EXPECT_EQ(cy, 128 + 40);
  ASSERT_TRUE(RobotPointToCell(g, {0.01, 1.01}, &cx, &cy));
  EXPECT_EQ(cx, 128 - 20 - 1);
  EXPECT_EQ(cy, 128);
  // the grid's own geometry agrees (origin in the robot frame)
  const Eigen::Vector2d c = g.CellCenter(cx, cy);
  EXPECT_NEAR(c.x(), 0.025, 1e-9);
  EXPECT_NEAR(c.y(), 1.025, 1e-9);
  int gx, gy;
  ASSERT_TRUE(g.WorldToCell({0.01, 1.01}, &gx, &gy));
  EXPECT_EQ(gx, cx);
  EXPECT_EQ(gy, cy);
  EXPECT_FALSE(RobotPointToCell(g, {7.0, 0.0}, &cx, &cy));
}

TEST(ScanToOccupancy, FreeAlongBeamsOccupiedAtReturnsUnknownElsewhere) {
  grid::OccupancyGrid g = MakeEgocentricGrid(OccupancyConfig{});
  const int beams = 8;
  // plane 0: a return 2 m ahead, one 1 m to the left, the rest no return
  std::vector<double> r(2 * beams, -1.0);
  r[0] = 2.0;
  r[2] = 1.0;
  // plane 1 sees something closer ahead (legs in front of a body, say)
  r[beams + 0] = 1.5;
  r[beams + 2] = 1.0;
  r[beams + 4] = 3.0;  // behind; plane 0 has no return there, so free runs to range_max
  ScanToOccupancy(r, 2, beams, 5.0, 0.0, &g);
  int cx, cy;
  ASSERT_TRUE(RobotPointToCell(g, {2.0, 0.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kOccupied);
  ASSERT_TRUE(RobotPointToCell(g, {1.5, 0.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kOccupied);
  ASSERT_TRUE(RobotPointToCell(g, {1.0, 0.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kFree);
  ASSERT_TRUE(RobotPointToCell(g, {2.5, 0.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kUnknown);  // beyond the farthest return
  ASSERT_TRUE(RobotPointToCell(g, {0.0, 1.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kOccupied);
  ASSERT_TRUE(RobotPointToCell(g, {0.0, 0.5}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kFree);
  // behind: plane 1 returns at 3 m; plane 0 sees nothing, so beyond it is free to range_max
  ASSERT_TRUE(RobotPointToCell(g, {-3.0, 0.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kOccupied);
  // (the robot sits on a cell corner: the beam behind runs just left of y = 0)
  ASSERT_TRUE(RobotPointToCell(g, {-4.5, 0.03}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kFree);
  ASSERT_TRUE(RobotPointToCell(g, {-5.5, 0.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kUnknown);  // past range_max
  ASSERT_TRUE(RobotPointToCell(g, {1.0, 0.4}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kUnknown);  // between beams
  const auto counts = g.Count();
  EXPECT_EQ(counts.occupied, 4);  // 2 m and 1.5 m ahead, 1 m left (both planes), 3 m behind
  EXPECT_GT(counts.unknown, counts.free);
}

// a missing beam (NaN: an invalid reading) marks nothing, where "no return" (-1) is free space
TEST(ScanToOccupancy, MissingBeamsLeaveTheirCellsUnknown) {
  grid::OccupancyGrid g = MakeEgocentricGrid(OccupancyConfig{});
  const int beams = 4;  // ahead, left, behind, right
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // ahead missing in both planes; left missing in plane 0 only (plane 1 sees a return at 2 m);
  // behind: no return; right: a return at 1 m
  std::vector<double> r = {nan, nan, -1.0, 1.0, nan, 2.0, -1.0, 1.0};
  ScanToOccupancy(r, 2, beams, 5.0, 0.0, &g);
  int cx, cy;
  ASSERT_TRUE(RobotPointToCell(g, {1.0, 0.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kUnknown) << "a missing beam is not free space";
  ASSERT_TRUE(RobotPointToCell(g, {0.03, 2.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kOccupied) << "the valid plane still counts";
  ASSERT_TRUE(RobotPointToCell(g, {0.03, 1.0}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kFree);
  ASSERT_TRUE(RobotPointToCell(g, {-4.0, 0.03}, &cx, &cy));
  EXPECT_EQ(g.at(cx, cy), grid::OccupancyGrid::kFree);
  EXPECT_EQ(g.Count().occupied, 2);  // left at 2 m, right at 1 m
}

TEST(OccupancyImage, HeadingIsUp) {
  grid::OccupancyGrid g = MakeEgocentricGrid(OccupancyConfig{});
  std::vector<double> r(4, -1.0);
  r[0] = 2.0;  // ahead
  ScanToOccupancy(r, 1, 4, 3.0, 0.0, &g);
  const Image img = OccupancyImage(g);
  // the return ahead shows as a black pixel above the centre, in the centre column
  bool found = false;
  for (int y = 0; y < 128; ++y)
    for (int x = 125; x < 131; ++x)
      if (img.at(x, y)[0] == 0) found = y > 80 && y < 100;
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace g2p::sim
