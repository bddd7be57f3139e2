#include "g2p/core/canvas.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p {
namespace {

TEST(Canvas, WorldViewMapsCornersAndYUp) {
  Canvas c(200, 100);
  c.SetView(0, 0, 20, 10, 0, 0, 200, 100);
  EXPECT_TRUE(c.ToPixel({0, 0}).isApprox(Eigen::Vector2d(0, 100)));
  EXPECT_TRUE(c.ToPixel({20, 10}).isApprox(Eigen::Vector2d(200, 0)));
  EXPECT_DOUBLE_EQ(c.ToPixelLength(1.0), 10.0);
}

TEST(Canvas, DrawsAndWritesPng) {
  Canvas c(50, 50);
  c.SetView(-1, -1, 1, 1, 0, 0, 50, 50);
  c.WorldCircle({0, 0}, 0.2, Color::Rgb(255, 0, 0));
  const Image img = c.ToImage();
  const uint8_t* centre = img.at(25, 25);
  EXPECT_EQ(centre[0], 255);
  EXPECT_EQ(centre[1], 0);
  const uint8_t* corner = img.at(1, 1);
  EXPECT_EQ(corner[1], 255);  // still white
  const std::string path = (std::filesystem::temp_directory_path() / "g2p_canvas.png").string();
  c.SavePng(path);
  const std::string bytes = ReadFile(path);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
}

TEST(Image, ContactSheetAndUpscale) {
  Image a(2, 2, 3, 10), b(2, 2, 3, 200);
  const Image sheet = ContactSheet({a, b}, 2, 1, 255);
  EXPECT_EQ(sheet.width, 2 * 2 + 3);
  EXPECT_EQ(sheet.height, 2 + 2);
  EXPECT_EQ(sheet.at(1, 1)[0], 10);
  EXPECT_EQ(sheet.at(4, 1)[0], 200);
  EXPECT_EQ(sheet.at(0, 0)[0], 255);
  const Image up = Upscale(a, 3);
  EXPECT_EQ(up.width, 6);
  EXPECT_EQ(up.at(5, 5)[2], 10);
  EXPECT_THROW(ContactSheet({a, Image(3, 2, 3)}, 2), Error);
}

}  // namespace
}  // namespace g2p
