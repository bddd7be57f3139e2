#include "g2p/grid/map_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p::grid {
namespace {

namespace fs = std::filesystem;

const std::string kData = std::string(G2P_SOURCE_DIR) + "/tests/grid/data/";

// a fresh folder per test under the build tree
std::string TempDir(const std::string& name) {
  const fs::path dir = fs::path(G2P_BINARY_DIR) / "tmp" / "grid_map_io" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// the grid's rows listed top (highest y) first, as the image shows them
std::vector<std::vector<int>> ImageRows(const OccupancyGrid& g) {
  std::vector<std::vector<int>> rows;
  for (int cy = g.height() - 1; cy >= 0; --cy) {
    rows.emplace_back();
    for (int cx = 0; cx < g.width(); ++cx) rows.back().push_back(g.at(cx, cy));
  }
  return rows;
}

// tiny.pgm, 4 x 3, top row first:   0  50 100 128 / 205 254 255  10 / 230 180  90 160
TEST(MapIo, TrinaryFollowsMapServer) {
  MapMetadata meta;
  const OccupancyGrid g = LoadMap(kData + "tiny_trinary.yaml", &meta);
  ASSERT_EQ(g.width(), 4);
  ASSERT_EQ(g.height(), 3);
  // p = (255 - pixel) / 255; > 0.65 occupied, < 0.196 free (205 gives 0.19608: unknown)
  const std::vector<std::vector<int>> expected = {
      {100, 100, -1, -1}, {-1, 0, 0, 100}, {0, -1, -1, -1}};
  EXPECT_EQ(ImageRows(g), expected);
  // the image's top row is the grid's highest-y row
  EXPECT_EQ(g.at(0, 2), 100);
  EXPECT_EQ(g.at(0, 0), 0);
  EXPECT_EQ(meta.image, "tiny.pgm");
  EXPECT_EQ(meta.resolution, 0.1);
  EXPECT_EQ(meta.origin.x, -1.0);
  EXPECT_EQ(meta.origin.y, 2.0);
  EXPECT_EQ(meta.mode, MapMode::kTrinary);
  EXPECT_EQ(g.resolution(), 0.1);
  EXPECT_EQ(g.origin().x, -1.0);
}

TEST(MapIo, ScaleRoundsInBetweenValues) {
  MapMetadata meta;
  const OccupancyGrid g = LoadMap(kData + "tiny_scale.yaml", &meta);
  EXPECT_EQ(meta.mode, MapMode::kScale);
  // 99 (p - 0.196) / (0.65 - 0.196): pixel 100 -> 89.8, 128 -> 65.9, 205 -> 0.017, 180 -> 21.4,
  // 90 -> 98.4, 160 -> 38.499
  const std::vector<std::vector<int>> expected = {
      {100, 100, 90, 66}, {0, 0, 0, 100}, {0, 21, 98, 38}};
  EXPECT_EQ(ImageRows(g), expected);
}

TEST(MapIo, RawIsThePixelValue) {
  MapMetadata meta;
  const OccupancyGrid g = LoadMap(kData + "tiny_raw.yaml", &meta);
  EXPECT_EQ(meta.mode, MapMode::kRaw);
  const std::vector<std::vector<int>> expected = {
      {0, 50, 100, -1}, {-1, -1, -1, 10}, {-1, -1, 90, -1}};
  EXPECT_EQ(ImageRows(g), expected);
}

TEST(MapIo, NegateInvertsThePixels) {
  MapMetadata meta;
  const OccupancyGrid g = LoadMap(kData + "tiny_negate.yaml", &meta);
  EXPECT_TRUE(meta.negate);
  EXPECT_EQ(meta.mode, MapMode::kTrinary);  // the default when `mode` is absent
  // p = pixel / 255
  const std::vector<std::vector<int>> expected = {
      {0, -1, -1, -1}, {100, 100, 100, 0}, {100, 100, -1, -1}};
  EXPECT_EQ(ImageRows(g), expected);
}

TEST(MapIo, AsciiPgmReadsLikeBinary) {
  EXPECT_EQ(LoadMap(kData + "tiny_ascii.yaml"), LoadMap(kData + "tiny_trinary.yaml"));
}

// a map with thresholds occupied 0.6, free 0.2 and one row of pixels where p lands exactly on
// them (102: p = 153/255 = 0.6, 204: p = 0.2, both exact in doubles) and just beside
std::string WriteThresholdMap(const std::string& name, const std::string& extra) {
  const fs::path dir = fs::path(G2P_BINARY_DIR) / "tmp" / "grid_map_io" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  WriteFileAtomic((dir / "t.pgm").string(), "P2\n8 1\n255\n0 101 102 103 153 203 204 205\n");
  WriteFileAtomic((dir / "t.yaml").string(),
                  "image: t.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 0.6\n"
                  "free_thresh: 0.2\n" + extra);
  return (dir / "t.yaml").string();
}

std::vector<int> Row0(const OccupancyGrid& g) {
  std::vector<int> row;
  for (int cx = 0; cx < g.width(); ++cx) row.push_back(g.at(cx, 0));
  return row;
}

// map_server compares strictly (p > occupied, p < free): p on a threshold is neither
TEST(MapIo, ThresholdsAreStrictAndReadFromTheYaml) {
  ASSERT_EQ((255 - 102) / 255.0, 0.6);
  ASSERT_EQ((255 - 204) / 255.0, 0.2);
  MapMetadata meta;
  const OccupancyGrid t = LoadMap(WriteThresholdMap("thresh_trinary", ""), &meta);
  EXPECT_EQ(meta.occupied_thresh, 0.6);
  EXPECT_EQ(meta.free_thresh, 0.2);
  // p:                    1  0.604 0.6  0.596 0.4 0.204 0.2 0.196
  EXPECT_EQ(Row0(t), (std::vector<int>{100, 100, -1, -1, -1, -1, -1, 0}));
  // scale: 99 (p - free) / (occupied - free), rounded, between the thresholds
  const OccupancyGrid s = LoadMap(WriteThresholdMap("thresh_scale", "mode: scale\n"));
  EXPECT_EQ(Row0(s), (std::vector<int>{100, 100, 99, 98, 50, 1, 0, 0}));
  // negate: p = pixel / 255 (0, 0.396, 0.4, 0.404, 0.6, 0.796, 0.8, 0.804)
  const OccupancyGrid n = LoadMap(WriteThresholdMap("thresh_negate", "negate: 1\n"));
  EXPECT_EQ(Row0(n), (std::vector<int>{0, -1, -1, -1, -1, 100, 100, 100}));
  const OccupancyGrid ns =
      LoadMap(WriteThresholdMap("thresh_negate_scale", "negate: 1\nmode: scale\n"));
  EXPECT_EQ(Row0(ns), (std::vector<int>{0, 49, 50, 50, 99, 100, 100, 100}));
  // raw: the pixel itself, values above 100 unknown; negate does not apply (as in Nav2)
  const OccupancyGrid r = LoadMap(WriteThresholdMap("thresh_raw", "negate: 1\nmode: raw\n"));
  EXPECT_EQ(Row0(r), (std::vector<int>{0, -1, -1, -1, -1, -1, -1, -1}));
}

// map files: unknown is an obstacle for the distance field unless allow_unknown
TEST(MapIo, MapFieldOptionsMakeUnknownLethal) {
  EXPECT_TRUE(MapFieldOptions().unknown_is_occupied);
  EXPECT_TRUE(MapFieldOptions(false).unknown_is_occupied);
  EXPECT_FALSE(MapFieldOptions(true).unknown_is_occupied);
  // the rest as DistanceFieldOptions' defaults (egocentric grids keep unknown free)
  EXPECT_FALSE(DistanceFieldOptions().unknown_is_occupied);
  EXPECT_EQ(MapFieldOptions().occupied_threshold, DistanceFieldOptions().occupied_threshold);
  EXPECT_EQ(MapFieldOptions().max_distance, DistanceFieldOptions().max_distance);
  const OccupancyGrid g = LoadMap(kData + "tiny_trinary.yaml");
  ASSERT_EQ(g.at(2, 2), -1);
  EXPECT_LT(DistanceField(g, MapFieldOptions()).AtCell(2, 2), 0.0);
  EXPECT_GT(DistanceField(g, MapFieldOptions(true)).AtCell(2, 2), 0.0);
}

TEST(MapIo, LoadSaveLoadRoundTripsExactly) {
  const std::string dir = TempDir("roundtrip");
  // the fixture
  MapMetadata m1, m2;
  const OccupancyGrid a = LoadMap(kData + "tiny_trinary.yaml", &m1);
  SaveMap(a, dir + "/tiny.yaml");
  const OccupancyGrid b = LoadMap(dir + "/tiny.yaml", &m2);
  EXPECT_EQ(a, b);
  EXPECT_EQ(m2.image, "tiny.pgm");
  EXPECT_EQ(m2.occupied_thresh, 0.65);
  EXPECT_EQ(m2.free_thresh, 0.196);
  // a random non-square trinary grid with an awkward rotated origin
  std::mt19937 rng(17);
  OccupancyGrid r(37, 23, 0.037, Pose2(-12.345678901234567, 0.1 + 0.2, -2.9));
  const int8_t values[] = {0, 100, -1};
  for (int8_t& c : r.mutable_data()) c = values[rng() % 3];
  SaveMap(r, dir + "/random.yaml");
  const OccupancyGrid r2 = LoadMap(dir + "/random.yaml");
  EXPECT_EQ(r, r2);
  // saving what was loaded writes the same bytes
  SaveMap(r2, dir + "/random2.yaml");
  EXPECT_EQ(ReadFile(dir + "/random.pgm"), ReadFile(dir + "/random2.pgm"));
  // nothing temporary is left behind
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 6);
}

TEST(MapIo, SaveWritesMapSaverPixels) {
  const std::string dir = TempDir("saver");
  OccupancyGrid g(3, 1, 0.05, {}, 0);
  g.at(1, 0) = 100;
  g.at(2, 0) = -1;
  SaveMap(g, dir + "/m.yaml");
  const std::string pgm = ReadFile(dir + "/m.pgm");
  ASSERT_GE(pgm.size(), 3u);
  EXPECT_EQ(pgm.substr(0, 3), "P5\n");
  EXPECT_EQ(uint8_t(pgm[pgm.size() - 3]), 254);
  EXPECT_EQ(uint8_t(pgm[pgm.size() - 2]), 0);
  EXPECT_EQ(uint8_t(pgm[pgm.size() - 1]), 205);
  EXPECT_THROW(SaveMap(g, dir + "/bad.yaml", 0.3, 0.5), Error);
}

// writes `yaml` (and optionally a PGM) into a fresh folder and returns the error message of
// LoadMap, or "" when it loaded
std::string LoadError(const std::string& name, const std::string& yaml, const std::string& pgm = "",
                      std::string* yaml_path = nullptr) {
  const std::string dir = TempDir(name);
  const std::string path = dir + "/map.yaml";
  WriteFileAtomic(path, yaml);
  if (!pgm.empty()) WriteFileAtomic(dir + "/map.pgm", pgm);
  if (yaml_path != nullptr) *yaml_path = path;
  try {
    LoadMap(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const std::string kGoodPgm =
    std::string("P5\n2 2\n255\n") + char(0) + char(254) + char(205) + char(254);
const std::string kGoodYaml =
    "image: map.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(MapIo, ErrorsNameTheFileAndTheKey) {
  std::string path;
  ASSERT_EQ(LoadError("good", kGoodYaml, kGoodPgm), "");

  std::string e = LoadError("malformed", "image: map.pgm\nresolution: [0.05\n", kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "malformed YAML")) << e;

  e = LoadError("missing", "image: map.pgm\norigin: [0, 0, 0]\n", kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "missing key 'resolution'")) << e;

  // an image name longer than the file system allows is an error, not a filesystem_error (fuzzed)
  e = LoadError("longname", "image: " + std::string(300, 'x') + ".pgm\nresolution: 0.05\n"
                "origin: [0, 0, 0]\n", kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "does not exist (File name too long)")) << e;

  e = LoadError("noimage", kGoodYaml, "", &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "'image'") && Contains(e, "map.pgm")) << e;

  e = LoadError("header", kGoodYaml, "P6\n2 2\n255\nabcdefghijkl");
  EXPECT_TRUE(Contains(e, "map.pgm") && Contains(e, "bad PGM header")) << e;

  e = LoadError("maxval", kGoodYaml, "P5\n2 2\n65535\nabcdefgh");
  EXPECT_TRUE(Contains(e, "map.pgm") && Contains(e, "8-bit")) << e;

  e = LoadError("truncated", kGoodYaml, "P5\n2 2\n255\nabc");
  EXPECT_TRUE(Contains(e, "map.pgm") && Contains(e, "truncated") && Contains(e, "needs 4")) << e;

  e = LoadError("ascii_truncated", kGoodYaml, "P2\n2 2\n255\n1 2 3\n");
  EXPECT_TRUE(Contains(e, "map.pgm") && Contains(e, "truncated")) << e;

  e = LoadError("occupied_range",
                "image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 1.5\n",
                kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "'occupied_thresh'") && Contains(e, "[0, 1]")) << e;

  e = LoadError("free_range",
                "image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nfree_thresh: -0.1\n",
                kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "'free_thresh'") && Contains(e, "[0, 1]")) << e;

  e = LoadError("order",
                "image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.3\n"
                "free_thresh: 0.3\n",
                kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "'free_thresh'") && Contains(e, "below")) << e;

  e = LoadError("resolution", "image: map.pgm\nresolution: 0\norigin: [0, 0, 0]\n", kGoodPgm,
                &path);
  EXPECT_TRUE(Contains(e, path + ":2") && Contains(e, "'resolution'") && Contains(e, "> 0")) << e;

  e = LoadError("resolution_type", "image: map.pgm\nresolution: fine\norigin: [0, 0, 0]\n",
                kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "'resolution'") && Contains(e, "number")) << e;

  e = LoadError("origin", "image: map.pgm\nresolution: 0.05\norigin: [0, 0]\n", kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path + ":3") && Contains(e, "'origin'")) << e;

  e = LoadError("mode", kGoodYaml + "mode: fancy\n", kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "'mode'") && Contains(e, "fancy")) << e;

  e = LoadError("negate", "image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 2\n",
                kGoodPgm, &path);
  EXPECT_TRUE(Contains(e, path) && Contains(e, "'negate'")) << e;

  try {
    LoadMap(kData + "does_not_exist.yaml");
    ADD_FAILURE() << "no error for a missing YAML";
  } catch (const Error& err) {
    EXPECT_TRUE(Contains(err.what(), "does_not_exist.yaml")) << err.what();
  }
}

}  // namespace
}  // namespace g2p::grid
