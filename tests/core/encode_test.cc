// EncodePng and Base64.
#include "g2p/core/encode.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p {
namespace {

TEST(Encode, Base64OfTheRfcVectors) {
  // RFC 4648 section 10
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\xfe", 3)), "/wD+");
}

TEST(Encode, PngInMemoryIsTheFileWritePngWrites) {
  Image img(5, 3, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = uint8_t(i * 7);
  const std::string png = EncodePng(img);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string path = (std::filesystem::temp_directory_path() / "g2p_encode_test.png").string();
  WritePng(path, img);
  EXPECT_EQ(ReadFile(path), png);
  std::filesystem::remove(path);
  Image bad(4, 4, 3);
  bad.pixels.resize(5);
  EXPECT_THROW(EncodePng(bad), Error);
}

}  // namespace
}  // namespace g2p
