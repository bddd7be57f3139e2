#include "g2p/eval/figures.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "g2p/core/error.h"

namespace g2p::eval {
namespace {

TEST(BarChart, BarsHaveTheSeriesColourAndHeightOrder) {
  BarChartSpec spec;
  spec.title = "duration";
  spec.y_label = "seconds";
  spec.series = {"mpc", "g2p"};
  spec.colors = {PolicyColor("mpc"), PolicyColor("g2p")};
  const std::vector<BarGroup> groups = {{"circle", {35, 56}, {2, 3}}, {"left", {38, 45}, {1, 1}}};
  const auto canvas = DrawBarChart(spec, groups);
  const Image img = canvas->ToImage();
  // count pixels of each series colour: the g2p bars are taller, so they cover more pixels
  auto count = [&](Color c) {
    int n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const uint8_t* p = img.at(x, y);
        if (std::abs(p[0] - c.r * 255) < 2 && std::abs(p[1] - c.g * 255) < 2 &&
            std::abs(p[2] - c.b * 255) < 2)
          ++n;
      }
    return n;
  };
  const int grey = count(spec.colors[0]), blue = count(spec.colors[1]);
  EXPECT_GT(grey, 1000);
  EXPECT_GT(blue, grey);
  const std::string path = (std::filesystem::temp_directory_path() / "g2p_bars.png").string();
  WriteBarChart(path, spec, groups);
  EXPECT_TRUE(std::filesystem::exists(path));
}

TEST(BarChart, SizeMismatchNamesTheGroup) {
  BarChartSpec spec;
  spec.title = "t";
  spec.series = {"a", "b"};
  try {
    DrawBarChart(spec, {{"follow", {1}, {0.1}}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("group 'follow'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace g2p::eval
