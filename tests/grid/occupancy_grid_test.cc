#include "g2p/grid/occupancy_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "g2p/core/error.h"

namespace g2p::grid {
namespace {

TEST(OccupancyGrid, ConstructorRejectsBadSizeAndResolution) {
  EXPECT_THROW(OccupancyGrid(0, 3, 0.1), Error);
  EXPECT_THROW(OccupancyGrid(3, -1, 0.1), Error);
  EXPECT_THROW(OccupancyGrid(3, 3, 0.0), Error);
  EXPECT_THROW(OccupancyGrid(3, 3, -0.05), Error);
  EXPECT_THROW(OccupancyGrid(3, 3, std::nan("")), Error);
  try {
    OccupancyGrid(3, 3, -0.05);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos) << e.what();
  }
}

TEST(OccupancyGrid, RowMajorStorageAndFill) {
  OccupancyGrid g(3, 2, 0.5, {}, OccupancyGrid::kFree);
  EXPECT_EQ(g.size(), 6u);
  g.at(2, 1) = 100;
  EXPECT_EQ(g.data()[1 * 3 + 2], 100);
  EXPECT_EQ(g.at(0, 0), 0);
  g.Fill(-1);
  for (int8_t v : g.data()) EXPECT_EQ(v, -1);
}

TEST(OccupancyGrid, CellCenterWithRotatedOrigin) {
  // origin at (1, 2) turned by +90 degrees: the grid's x axis points along world +y
  OccupancyGrid g(4, 3, 0.5, Pose2(1.0, 2.0, std::numbers::pi / 2));
  const Eigen::Vector2d c00 = g.CellCenter(0, 0);
  EXPECT_NEAR(c00.x(), 1.0 - 0.25, 1e-12);
  EXPECT_NEAR(c00.y(), 2.0 + 0.25, 1e-12);
  const Eigen::Vector2d c31 = g.CellCenter(3, 1);  // 1.75 along grid x, 0.75 along grid y
  EXPECT_NEAR(c31.x(), 1.0 - 0.75, 1e-12);
  EXPECT_NEAR(c31.y(), 2.0 + 1.75, 1e-12);
  const Eigen::Vector2d g31 = g.WorldToGrid(c31);
  EXPECT_NEAR(g31.x(), 3.5, 1e-12);
  EXPECT_NEAR(g31.y(), 1.5, 1e-12);
}

TEST(OccupancyGrid, WorldGridRoundTripAndCellLookup) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  OccupancyGrid g(20, 10, 0.2, Pose2(0.3, -1.2, 2.3));
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d p(u(rng), u(rng));
    EXPECT_LT((g.GridToWorld(g.WorldToGrid(p)) - p).norm(), 1e-12);
  }
  for (int cy = 0; cy < g.height(); ++cy) {
    for (int cx = 0; cx < g.width(); ++cx) {
      int x = -1, y = -1;
      ASSERT_TRUE(g.WorldToCell(g.CellCenter(cx, cy), &x, &y));
      EXPECT_EQ(x, cx);
      EXPECT_EQ(y, cy);
    }
  }
  // just outside each side: false and outputs untouched
  int x = 42, y = 43;
  EXPECT_FALSE(g.WorldToCell(g.GridToWorld({-0.01, 5.0}), &x, &y));
  EXPECT_FALSE(g.WorldToCell(g.GridToWorld({20.01, 5.0}), &x, &y));
  EXPECT_FALSE(g.WorldToCell(g.GridToWorld({3.0, -0.01}), &x, &y));
  EXPECT_FALSE(g.WorldToCell(g.GridToWorld({3.0, 10.01}), &x, &y));
  EXPECT_EQ(x, 42);
  EXPECT_EQ(y, 43);
  ASSERT_TRUE(g.WorldToCell(g.GridToWorld({0.01, 9.99}), &x, &y));
  EXPECT_EQ(x, 0);
  EXPECT_EQ(y, 9);
}

TEST(OccupancyGrid, CountsClasses) {
  OccupancyGrid g(5, 1, 0.1, {}, 0);
  g.at(1, 0) = 100;
  g.at(2, 0) = 70;
  g.at(3, 0) = -1;
  g.at(4, 0) = 30;
  const auto c = g.Count();
  EXPECT_EQ(c.free, 1);
  EXPECT_EQ(c.occupied, 2);
  EXPECT_EQ(c.unknown, 1);
  EXPECT_EQ(c.other, 1);
  EXPECT_EQ(g.Count(20).occupied, 3);
}

}  // namespace
}  // namespace g2p::grid
