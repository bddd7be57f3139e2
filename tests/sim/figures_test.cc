// Pictures of the simulated room (g2p/sim/figures.h).
#include "g2p/sim/figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "g2p/core/fileio.h"
#include "g2p/sim/scene.h"
#include "g2p_test_support.h"

namespace g2p::sim {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("g2p_sim_figures_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool IsPng(const fs::path& path) {
  return fs::exists(path) && ReadFile(path.string()).substr(1, 3) == "PNG";
}

TEST(CameraImage, WrapsTheObservationsPixelsOrIsEmpty) {
  Observation obs;
  EXPECT_EQ(CameraImage(obs).width, 0) << "camera off";
  EXPECT_TRUE(CameraImage(obs).pixels.empty());
  obs.image_size = 2;
  obs.rgb = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const Image img = CameraImage(obs);
  EXPECT_EQ(img.width, 2);
  EXPECT_EQ(img.height, 2);
  EXPECT_EQ(img.channels, 3);
  EXPECT_EQ(img.at(1, 1)[2], 12);
  EXPECT_EQ(img.at(1, 0)[0], 4) << "row 0 at the top, interleaved RGB";
}

TEST(DrawRoom, PaintsTheFloorAndObstacles) {
  RoomConfig room;
  room.pillars.push_back({0.0, 0.0, 1.0, 3.0});
  const SceneLayout L = MakeLayout(room);
  Canvas c(130, 100);
  c.Clear(Color::Rgb(255, 255, 255));
  c.SetView(L.x_min - 0.5, L.y_min - 0.5, L.x_max + 0.5, L.y_max + 0.5, 0, 0, 130, 100);
  DrawRoom(&c, L);
  const Image img = c.ToImage();
  const uint8_t* corner = img.at(1, 1);  // outside the room
  EXPECT_EQ(corner[0], 255);
  const uint8_t* pillar = img.at(65, 50);  // the pillar at the centre
  const uint8_t* floor = img.at(33, 33);  // (-3.2, 1.7) m, off the 1 m grid lines
  EXPECT_NE(pillar[0], 255);
  EXPECT_NE(floor[0], 255);
  EXPECT_NE(pillar[0], floor[0]) << "obstacles differ from the floor";
}

TEST(DrawTopDown, WritesAPng) {
  const SceneLayout L = MakeLayout(RoomConfig{});
  Scenario sc;
  sc.start = Pose2(-4.5, 0, 0);
  sc.goal = {4.5, 0};
  sc.person = Pose2(0, 0, 3.14);
  std::vector<Pose2> robot, person;
  for (int i = 0; i < 20; ++i) robot.emplace_back(-4.5 + 0.4 * i, 0.5 * std::sin(0.3 * i), 0.0);
  person.assign(20, sc.person);
  const fs::path path = TempDir("top_down") / "top.png";
  DrawTopDown(L, sc, RobotConfig{}, robot, person, nullptr, path.string());
  EXPECT_TRUE(IsPng(path));
}

TEST(RunSimDemo, WritesFramesSheetTopDownAndConfigAndChecksItsOptions) {
  SimConfig sim;
  sim.camera.resolution = 16;
  sim.occupancy.size = 32;
  sim.occupancy.resolution = 0.2;
  DemoOptions o;
  o.out_dir = TempDir("demo").string();
  o.steps = 3;
  o.upscale = 1;
  const DemoResult r = RunSimDemo(sim, ScenarioConfig{}, o);
  EXPECT_EQ(r.steps, 3);
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(IsPng(r.contact_sheet));
  EXPECT_TRUE(IsPng(r.top_down));
  EXPECT_TRUE(IsPng(fs::path(r.frames_dir) / "cam_0000.png"));
  EXPECT_TRUE(IsPng(fs::path(r.frames_dir) / "occ_0000.png"));
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "sim.yaml"));
  using test_support::ErrorOf;
  DemoOptions bad = o;
  bad.out_dir.clear();
  EXPECT_NE(ErrorOf([&] { RunSimDemo(sim, ScenarioConfig{}, bad); }).find("--out DIR is required"),
            std::string::npos);
  bad = o;
  bad.speed = 0;
  EXPECT_NE(ErrorOf([&] { RunSimDemo(sim, ScenarioConfig{}, bad); }).find("--speed must be > 0"),
            std::string::npos);
}

// a pool's people in the held pose, tiled: other pools are other people, and every count and
// the camera are checked
TEST(PoolSheet, TilesTheParticipantsOfAPoolInTheHeldPose) {
  SimConfig sim;
  sim.camera.resolution = 32;
  const ScenarioConfig sc;
  const Image train = PoolSheet(sim, sc, Gesture::kRight, Pool::kTrain, 3, 1, 1);
  const Image hard = PoolSheet(sim, sc, Gesture::kRight, Pool::kHard, 3, 1, 1);
  EXPECT_GE(train.width, 3 * 32);
  EXPECT_LT(train.width, 3 * 32 + 20);
  EXPECT_GE(train.height, 32);
  EXPECT_EQ(train.width, hard.width);
  EXPECT_NE(train.pixels, hard.pixels) << "the hard pool's people are not the demonstrators";
  EXPECT_EQ(PoolSheet(sim, sc, Gesture::kRight, Pool::kTrain, 3, 1, 1).pixels, train.pixels);
  EXPECT_NE(test_support::ErrorOf([&] { PoolSheet(sim, sc, Gesture::kLeft, Pool::kEval, 0, 1); })
                .find("count must be in [1, 256]"),
            std::string::npos);
  sim.camera.enabled = false;
  EXPECT_NE(test_support::ErrorOf([&] { PoolSheet(sim, sc, Gesture::kLeft, Pool::kEval, 1, 1); })
                .find("camera is off"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p::sim
