#include "g2p/grid/benchmark.h"

#include <gtest/gtest.h>

#include "g2p_test_support.h"

namespace g2p::grid {
namespace {

TEST(BenchmarkGrid, NoiseIsSeededAndAboutFivePercentOccupied) {
  const OccupancyGrid a = MakeBenchmarkGrid(BenchMap::kNoise, 200, 100, 3);
  EXPECT_EQ(a.width(), 200);
  EXPECT_EQ(a.height(), 100);
  EXPECT_DOUBLE_EQ(a.resolution(), 0.05);
  const auto counts = a.Count();
  EXPECT_EQ(counts.unknown, 0);
  EXPECT_NEAR(double(counts.occupied) / (200 * 100), 0.05, 0.01);
  EXPECT_TRUE(a == MakeBenchmarkGrid(BenchMap::kNoise, 200, 100, 3)) << "same seed, same map";
  EXPECT_FALSE(a == MakeBenchmarkGrid(BenchMap::kNoise, 200, 100, 4));
}

TEST(BenchmarkGrid, RoomHasWallsAPartitionWithADoorAndFreeSpace) {
  const OccupancyGrid g = MakeBenchmarkGrid(BenchMap::kRoom, 100, 100);
  for (int i = 0; i < 100; ++i) {
    // walls four cells thick on every side
    EXPECT_EQ(g.at(i, 0), OccupancyGrid::kOccupied);
    EXPECT_EQ(g.at(3, i), OccupancyGrid::kOccupied);
    EXPECT_EQ(g.at(i, 96), OccupancyGrid::kOccupied);
    EXPECT_EQ(g.at(99, i), OccupancyGrid::kOccupied);
  }
  EXPECT_EQ(g.at(48, 20), OccupancyGrid::kOccupied) << "the partition";
  EXPECT_EQ(g.at(48, 47), OccupancyGrid::kFree) << "its door";
  EXPECT_EQ(g.at(40, 50), OccupancyGrid::kFree);
  const auto counts = g.Count();
  EXPECT_GT(counts.free, counts.occupied);
  EXPECT_TRUE(g == MakeBenchmarkGrid(BenchMap::kRoom, 100, 100, 9)) << "the seed is for noise";
}

TEST(BenchDistanceField, OneRowPerMapAndBadOptionsAreErrors) {
  DistanceFieldBenchOptions o;
  o.size = 16;
  o.repeats = 2;
  const auto rows = BenchDistanceField(o);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].map, "room");
  EXPECT_EQ(rows[1].map, "noise");
  for (const auto& r : rows) {
    EXPECT_EQ(r.width, 16);
    EXPECT_EQ(r.height, 16);
    EXPECT_LE(r.min_ms, r.median_ms);
    EXPECT_LE(r.median_ms, r.p99_ms);
    EXPECT_GE(r.min_ms, 0.0);
  }
  using test_support::ErrorOf;
  o.size = 4;
  EXPECT_NE(ErrorOf([&] { BenchDistanceField(o); }).find("size must be >= 8, got 4"),
            std::string::npos);
  o.size = 16;
  o.repeats = 0;
  EXPECT_NE(ErrorOf([&] { BenchDistanceField(o); }).find("repeats must be >= 1"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p::grid
