#include "g2p/grid/render.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "g2p_test_support.h"

namespace g2p::grid {
namespace {

// 4 x 2 m at 0.1 m: an occupied block at cells [2, 8) x [2, 8), an unknown one at [30, 38) x
// [10, 18), free elsewhere
OccupancyGrid TestGrid() {
  OccupancyGrid g(40, 20, 0.1, {}, OccupancyGrid::kFree);
  for (int cy = 2; cy < 8; ++cy)
    for (int cx = 2; cx < 8; ++cx) g.at(cx, cy) = OccupancyGrid::kOccupied;
  for (int cy = 10; cy < 18; ++cy)
    for (int cx = 30; cx < 38; ++cx) g.at(cx, cy) = OccupancyGrid::kUnknown;
  return g;
}

// the RGB of the output pixel at the centre of cell (cx, cy); 10 px per cell, the map at
// (56, 30) without a title
std::array<int, 3> CellColour(const Image& img, int cx, int cy) {
  const int px = 56 + cx * 10 + 5, py = 30 + 200 - (cy * 10 + 5);
  const uint8_t* p = img.at(px, py);
  return {p[0], p[1], p[2]};
}

std::array<int, 3> Rgb(const Color& c) {
  return {int(std::lround(255 * c.r)), int(std::lround(255 * c.g)), int(std::lround(255 * c.b))};
}

TEST(RenderMap, ColoursCellsByClassAndClearance) {
  const OccupancyGrid grid = TestGrid();
  const DistanceField field(grid);
  MapRenderOptions o;
  o.map_size_px = 400;  // 10 px per cell along the longer side
  const Image img = RenderMap(grid, field, o);
  EXPECT_EQ(img.channels, 3);
  EXPECT_EQ(img.width, 56 + 400 + 110);  // ticks, map, colour bar
  EXPECT_EQ(img.height, 30 + 330);       // the colour bar's legend is taller than the map
  EXPECT_EQ(CellColour(img, 4, 4), (std::array<int, 3>{35, 35, 40})) << "occupied: dark";
  EXPECT_EQ(CellColour(img, 34, 14), (std::array<int, 3>{200, 200, 200})) << "unknown: grey";
  // free and over max_distance (2 m) from the block: the saturated end of the colour map
  EXPECT_EQ(CellColour(img, 30, 3), Rgb(Colormap(1.0)));
  // free and close to the block: a low clearance colour
  EXPECT_NE(CellColour(img, 9, 4), Rgb(Colormap(1.0)));
  EXPECT_NE(CellColour(img, 9, 4), (std::array<int, 3>{35, 35, 40}));
}

TEST(RenderMap, TitleAddsABandAndTheSizeFollowsTheLongerSide) {
  const OccupancyGrid grid = TestGrid();
  const DistanceField field(grid);
  MapRenderOptions o;
  o.map_size_px = 800;
  o.title = "test map";
  const Image img = RenderMap(grid, field, o);
  EXPECT_EQ(img.width, 56 + 800 + 110);
  EXPECT_EQ(img.height, 54 + 400 + 70);  // title band, map (800 x 400), ticks and scale bar
}

TEST(RenderMap, BadInputIsAnError) {
  using test_support::ErrorOf;
  const OccupancyGrid grid = TestGrid();
  EXPECT_NE(ErrorOf([&] { RenderMap(OccupancyGrid{}, DistanceField{}); }).find("grid is empty"),
            std::string::npos);
  const OccupancyGrid small(10, 10, 0.1, {}, OccupancyGrid::kFree);
  EXPECT_NE(ErrorOf([&] { RenderMap(grid, DistanceField(small)); })
                .find("distance field is 10 x 10 but the grid is 40 x 20"),
            std::string::npos);
  MapRenderOptions o;
  o.max_distance = 0;
  EXPECT_NE(ErrorOf([&] { RenderMap(grid, DistanceField(grid), o); })
                .find("max_distance must be > 0"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p::grid
