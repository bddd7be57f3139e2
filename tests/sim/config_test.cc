// The sim config sections (g2p/sim/config.h): every Validate() names the field and the value.
#include "g2p/sim/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/sim/scene.h"
#include "g2p_test_support.h"

namespace g2p::sim {
namespace {

using ::testing::HasSubstr;

using test_support::ErrorOf;

TEST(Validation, BadValuesGiveClearErrors) {
  EXPECT_THAT(ErrorOf([] { ParseConfigString<SimConfig>("room: {width: -3}\n", "sim.yaml"); }),
              AllOf(HasSubstr("sim.yaml"), HasSubstr("room"), HasSubstr("width")));
  EXPECT_THAT(ErrorOf([] { ParseConfigString<SimConfig>("camera: {fov: 30}\n", "sim.yaml"); }),
              HasSubstr("camera.fov"));
  EXPECT_THAT(ErrorOf([] { ParseConfigString<SimConfig>("robot: {length: 0}\n"); }),
              HasSubstr("robot"));
  EXPECT_THAT(ErrorOf([] { ParseConfigString<SimConfig>("lidar: {heights: []}\n"); }),
              HasSubstr("heights"));
  EXPECT_THAT(ErrorOf([] { ParseConfigString<ScenarioConfig>("start_distance: [5, 4]\n"); }),
              HasSubstr("start_distance"));
  EXPECT_THAT(ErrorOf([] {
                RoomConfig r;
                r.pillars.push_back({1, 1, -0.2, 2});
                MakeLayout(r);
              }),
              HasSubstr("pillar radius"));
}

template <class T, class Edit>
std::string ErrorAfter(Edit edit) {
  T c;
  edit(c);
  return ErrorOf([&] { c.Validate(); });
}

TEST(Validation, DefaultsAreValid) {
  EXPECT_EQ(ErrorOf([] { RoomConfig{}.Validate(); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { RobotConfig{}.Validate(); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { CameraConfig{}.Validate(); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { LidarConfig{}.Validate(); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { OccupancyConfig{}.Validate(); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { RenderConfig{}.Validate(); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { PersonConfig{}.Validate(); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { ScenarioConfig{}.Validate(); }), "<no error>");
}

TEST(Validation, EachSectionNamesItsFieldAndValue) {
  EXPECT_THAT(ErrorAfter<RobotConfig>([](RobotConfig& c) { c.dt = 0; }),
              HasSubstr("dt must be in (0, 1] s, got 0"));
  EXPECT_THAT(ErrorAfter<RoomConfig>([](RoomConfig& c) { c.floor_tile = -1; }),
              HasSubstr("room floor_tile must be > 0 m and give at most 1e6 tiles, got -1"));
  EXPECT_THAT(ErrorAfter<RoomConfig>(
                  [](RoomConfig& c) { c.width = std::numeric_limits<double>::infinity(); }),
              HasSubstr("room width and depth must be in (0, 1000] m (got inf, 9)"));
  EXPECT_THAT(ErrorAfter<RoomConfig>([](RoomConfig& c) { c.floor_tile = 0.001; }),
              HasSubstr("at most 1e6 tiles, got 0.001 m (1.08e+08 tiles)"));
  EXPECT_THAT(ErrorAfter<RoomConfig>([](RoomConfig& c) { c.wall_rgb[1] = 1.5; }),
              HasSubstr("room wall_rgb components must be in [0, 1]"));
  EXPECT_THAT(ErrorAfter<RoomConfig>([](RoomConfig& c) { c.map_occupied_threshold = 0; }),
              HasSubstr("map_occupied_threshold must be in [1, 100], got 0"));
  EXPECT_THAT(
      ErrorAfter<RoomConfig>([](RoomConfig& c) { c.tables.push_back({0, 0, 0, 1, 0, 1}); }),
      HasSubstr("table length, width and height must be > 0"));
  EXPECT_THAT(ErrorAfter<RobotConfig>([](RobotConfig& c) { c.v_min = 0.2; }),
              HasSubstr("need finite v_min <= 0 < v_max, got [0.2, 1]"));
  EXPECT_THAT(ErrorAfter<RobotConfig>([](RobotConfig& c) { c.noise_w_std = -0.1; }),
              HasSubstr("robot noise std must be >= 0"));
  EXPECT_THAT(ErrorAfter<RobotConfig>([](RobotConfig& c) { c.moving_threshold = 0; }),
              HasSubstr("moving_threshold"));
  EXPECT_THAT(ErrorAfter<CameraConfig>([](CameraConfig& c) { c.resolution = 4; }),
              HasSubstr("camera resolution must be in [8, 1024], got 4"));
  EXPECT_THAT(ErrorAfter<CameraConfig>([](CameraConfig& c) { c.tilt_deg = -85; }),
              HasSubstr("camera tilt_deg must be in (-80, 80), got -85"));
  EXPECT_THAT(ErrorAfter<LidarConfig>([](LidarConfig& c) { c.range_max = 0.01; }),
              HasSubstr("lidar needs 0 <= range_min < range_max"));
  EXPECT_THAT(ErrorAfter<LidarConfig>([](LidarConfig& c) { c.heights = {0.5, 3.5}; }),
              HasSubstr("lidar heights must be in (0, 3) m, got 3.5"));
  EXPECT_THAT(ErrorAfter<LidarConfig>([](LidarConfig& c) { c.dropout = 1.1; }),
              HasSubstr("lidar dropout must be in [0, 1], got 1.1"));
  EXPECT_THAT(ErrorAfter<OccupancyConfig>([](OccupancyConfig& c) { c.size = 63; }),
              HasSubstr("occupancy size must be even and in [2, 4096], got 63"));
  EXPECT_THAT(ErrorAfter<OccupancyConfig>([](OccupancyConfig& c) {
                c.resolution = std::numeric_limits<double>::quiet_NaN();
              }),
              HasSubstr("occupancy resolution must be > 0"));
  EXPECT_THAT(ErrorAfter<RenderConfig>([](RenderConfig& c) { c.numstacks = 1; }),
              HasSubstr("numslices must be in [4, 64] and numstacks in [2, 64] (got 12, 1)"));
  EXPECT_THAT(ErrorAfter<PersonConfig>([](PersonConfig& c) { c.turn_rate_deg = 0; }),
              HasSubstr("turn_rate_deg must be > 0, got 0"));
  EXPECT_THAT(ErrorAfter<ScenarioConfig>([](ScenarioConfig& c) { c.goal_lateral = {1, -1}; }),
              HasSubstr("goal_lateral must be [lo, hi] with lo <= hi, got [1, -1]"));
  EXPECT_THAT(ErrorAfter<ScenarioConfig>([](ScenarioConfig& c) { c.distractor_probability = 2; }),
              HasSubstr("distractor_probability must be in [0, 1], got 2"));
  EXPECT_THAT(ErrorAfter<ScenarioConfig>([](ScenarioConfig& c) { c.distractors = {"juggle"}; }),
              HasSubstr("distractors: unknown motion 'juggle'"));
  EXPECT_THAT(ErrorAfter<ScenarioConfig>([](ScenarioConfig& c) { c.distractors = {"none"}; }),
              HasSubstr("distractors: unknown motion 'none'"));
  EXPECT_THAT(ErrorAfter<ScenarioConfig>([](ScenarioConfig& c) { c.distractors.clear(); }),
              HasSubstr("distractors must list at least one motion"));
  EXPECT_THAT(ErrorAfter<ScenarioConfig>([](ScenarioConfig& c) { c.follow_end_fraction = 0; }),
              HasSubstr("follow_end_fraction must be in (0, 1.5]"));
}

TEST(Validation, ParsedSectionsAreValidatedWithTheirPath) {
  const SimConfig c =
      ParseConfigString<SimConfig>("robot: {dt: 0.05}\ncamera: {resolution: 32}\n");
  EXPECT_EQ(c.dt(), 0.05);
  EXPECT_EQ(c.camera.resolution, 32);
  EXPECT_EQ(c.lidar.beams, 360) << "defaults for what the file leaves out";
  EXPECT_THAT(ErrorOf([] { ParseConfigString<SimConfig>("occupancy: {size: 7}\n", "s.yaml"); }),
              AllOf(HasSubstr("s.yaml"), HasSubstr("occupancy"), HasSubstr("got 7")));
}

}  // namespace
}  // namespace g2p::sim
