#include "g2p/mpc/plot.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "g2p/core/fileio.h"
#include "g2p/mpc/reference/scenes.h"
#include "g2p_test_support.h"

namespace g2p::mpc {
namespace {

namespace fs = std::filesystem;

uint32_t BigEndian(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | uint8_t(bytes[at + i]);
  return v;
}

TEST(PlanFigureTest, WritesBothPanelsAsPng) {
  const reference::Scene scene = reference::MakePersonScene(0.1);
  const grid::DistanceField field(scene.grid);
  PlanFigure figure;
  figure.title = "straight";
  for (int i = 0; i <= 40; ++i) figure.path.emplace_back(1.0 + 0.2 * i, 4.0, 0.0);
  figure.goal = scene.goal;
  const fs::path path = fs::temp_directory_path() / "g2p_plot_test" / "plan.png";
  fs::remove_all(path.parent_path());
  WritePlanFigure(path.string(), scene.grid, field, Footprint::Of(RobotDescription{}, 3),
                  figure);
  const std::string bytes = ReadFile(path.string());
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(BigEndian(bytes, 16), 2u * 700u + 30u) << "two 700 px panels side by side";
  EXPECT_GT(BigEndian(bytes, 20), 500u);
}

TEST(PlanFigureTest, EmptyGridOrUnwritablePathIsAnError) {
  const grid::OccupancyGrid empty;
  const reference::Scene scene = reference::MakePersonScene(0.1);
  const grid::DistanceField field(scene.grid);
  const Footprint fp = Footprint::Of(RobotDescription{}, 3);
  EXPECT_NE(test_support::ErrorOf([&] {
              WritePlanFigure((fs::temp_directory_path() / "g2p_plot_empty.png").string(), empty,
                              field, fp, PlanFigure{});
            }).find("empty grid"),
            std::string::npos);
  // a folder that cannot be created: its parent is a regular file
  const fs::path file = fs::temp_directory_path() / "g2p_plot_test_not_a_folder";
  std::ofstream(file) << "x";
  EXPECT_THROW(WritePlanFigure((file / "plan.png").string(), scene.grid, field, fp, PlanFigure{}),
               Error);
}

}  // namespace
}  // namespace g2p::mpc
