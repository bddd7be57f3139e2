// Mirror augmentation (g2p/model/augment.h).
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/model/augment.h"
#include "g2p/model/net.h"
#include "g2p/model/predictor.h"
#include "g2p/model/score.h"
#include "g2p/model/synthetic.h"
#include "g2p/model/train.h"
#include "model_test_support.h"

namespace g2p::model {
namespace {

// A window whose frames show one thing on the robot's left (a red pixel in the left image half,
// an occupied cell at robot point (1.1, +1.3)) mirrors to one showing it on the right, with the
// motion mirrored too; mirroring twice gives the window back.
TEST(MirrorTest, FlipsFramesGridsTargetsAndGesture) {
  const data::WindowShape shape{2, 3, 8, 16};
  const double res = 0.25;  // 16 cells x 0.25 m; cx = floor((S*res/2 - y)/res), cy along +x
  auto cell = [&](double x, double y) {
    const int cx = int(std::floor((16 * res / 2 - y) / res));
    const int cy = int(std::floor((16 * res / 2 + x) / res));
    return size_t(cy * 16 + cx);
  };
  data::Window w;
  w.rgb.assign(size_t(shape.k) * 8 * 8 * 3, 0);
  w.occupancy.assign(size_t(shape.k) * 16 * 16, 0);
  for (int f = 0; f < shape.k; ++f) {
    uint8_t* px = w.rgb.data() + size_t(f) * 8 * 8 * 3 + (3 * 8 + 1) * 3;  // row 3, column 1
    px[0] = 200;
    px[1] = 10;
    px[2] = 20 + uint8_t(f);
    w.occupancy[size_t(f) * 256 + cell(1.1, 1.3)] = 100;
  }
  w.tau = {4.0f, 0.7f};
  w.deltas = {0.1f, 0.02f, 0.1f, 0.03f, 0.09f, 0.05f};
  w.gesture = "left";
  w.since_onset_s = 1.2;
  data::Window m = w;
  MirrorWindow(shape, &m);
  for (int f = 0; f < shape.k; ++f) {
    const uint8_t* px = m.rgb.data() + size_t(f) * 8 * 8 * 3 + (3 * 8 + 6) * 3;  // column 8-1-1
    EXPECT_EQ(px[0], 200);
    EXPECT_EQ(px[1], 10);
    EXPECT_EQ(px[2], 20 + f) << "frame " << f << " keeps its own pixel";
    EXPECT_EQ(m.rgb[size_t(f) * 8 * 8 * 3 + (3 * 8 + 1) * 3], 0);
    EXPECT_EQ(m.occupancy[size_t(f) * 256 + cell(1.1, -1.3)], 100) << "the obstacle moved right";
    EXPECT_EQ(m.occupancy[size_t(f) * 256 + cell(1.1, 1.3)], 0);
  }
  EXPECT_FLOAT_EQ(m.tau[0], 4.0f);
  EXPECT_FLOAT_EQ(m.tau[1], -0.7f);
  EXPECT_EQ(m.deltas, (std::vector<float>{0.1f, -0.02f, 0.1f, -0.03f, 0.09f, -0.05f}));
  EXPECT_EQ(m.gesture, "right");
  EXPECT_DOUBLE_EQ(m.since_onset_s, 1.2);
  MirrorWindow(shape, &m);
  EXPECT_EQ(m.rgb, w.rgb);
  EXPECT_EQ(m.occupancy, w.occupancy);
  EXPECT_EQ(m.deltas, w.deltas);
  EXPECT_EQ(m.gesture, "left");

  data::Window bad = w;
  bad.deltas.pop_back();
  EXPECT_NE(ErrorOf([&] { MirrorWindow(shape, &bad); }).find("mirror: window has sizes"),
            std::string::npos);
  EXPECT_EQ(MirroredGesture("circle"), "") << "no gesture asks for a clockwise circle";
  EXPECT_EQ(MirroredGesture("follow"), "follow");
}

// MirroredWindows appends a mirrored copy of each left/right window and nothing else.
TEST(MirrorTest, InputChannelsFlipByTheirMirrorSigns) {
  data::WindowShape shape{2, 1, 8, 8};
  shape.inputs = {"odometry"};
  shape.input_mirror = {1.f, -1.f};  // (v, w): a yaw rate turns the other way
  data::Window w;
  w.rgb.assign(2 * 8 * 8 * 3, 0);
  w.occupancy.assign(2 * 8 * 8, 0);
  w.deltas = {0.1f, 0.0f};
  w.inputs = {0.5f, 0.2f, 0.6f, -0.1f};
  MirrorWindow(shape, &w);
  EXPECT_EQ(w.inputs, (std::vector<float>{0.5f, -0.2f, 0.6f, 0.1f}));
  w.inputs.pop_back();
  EXPECT_NE(ErrorOf([&] { MirrorWindow(shape, &w); }).find("3 input values"), std::string::npos);
}

TEST(MirrorTest, MirroredWindowsAddTheLeftRightWindowsOnly) {
  const data::WindowShape shape{1, 1, 4, 4};
  data::InMemoryWindows base(shape);
  const char* gestures[] = {"left", "circle", "right", "follow"};
  for (int i = 0; i < 4; ++i) {
    data::Window w;
    w.rgb.assign(4 * 4 * 3, 0);
    w.rgb[0] = uint8_t(i + 1);  // top-left pixel, red channel
    w.occupancy.assign(16, 0);
    w.tau = {1.0f, float(i)};
    w.deltas = {0.1f, 0.5f};
    w.gesture = gestures[i];
    w.since_onset_s = double(i);
    base.Add(w);
  }
  MirroredWindows mirrored(base);
  ASSERT_EQ(mirrored.size(), 6);
  EXPECT_EQ(mirrored.BaseIndex(4), 0);
  EXPECT_EQ(mirrored.BaseIndex(5), 2);
  EXPECT_EQ(mirrored.GestureOf(1), "circle");
  EXPECT_EQ(mirrored.GestureOf(4), "right");
  EXPECT_EQ(mirrored.GestureOf(5), "left");
  EXPECT_DOUBLE_EQ(mirrored.SinceOnset(5), 2.0);
  data::Window w;
  mirrored.Get(5, &w);
  EXPECT_EQ(w.gesture, "left");
  EXPECT_EQ(w.rgb[(4 - 1) * 3], 3) << "top-left pixel now top-right";
  EXPECT_FLOAT_EQ(w.tau[1], -2.0f);
  EXPECT_FLOAT_EQ(w.deltas[1], -0.5f);
  mirrored.Get(2, &w);
  EXPECT_EQ(w.gesture, "right") << "the originals come first, unchanged";
  EXPECT_FLOAT_EQ(w.tau[1], 2.0f);
  EXPECT_NE(ErrorOf([&] { mirrored.Get(6, &w); }).find("outside [0, 6)"), std::string::npos);
}

}  // namespace
// train.color_jitter's pixel map: a pull toward the pixel's grey, then a gain, clamped
TEST(ColorJitter, PullsTowardGreyThenScalesAndClamps) {
  std::vector<uint8_t> px = {200, 100, 0, 10, 20, 30};
  std::vector<uint8_t> same = px;
  JitterColors(same.data(), 2, 1.0, 0.0);
  EXPECT_EQ(same, px) << "gain 1, no pull: unchanged";
  std::vector<uint8_t> grey = px;
  JitterColors(grey.data(), 2, 1.0, 1.0);
  EXPECT_EQ(grey, (std::vector<uint8_t>{100, 100, 100, 20, 20, 20}));
  std::vector<uint8_t> half = px;
  JitterColors(half.data(), 2, 1.0, 0.5);
  EXPECT_EQ(half[0], 150);  // 100 + (200 - 100) / 2
  EXPECT_EQ(half[2], 50);
  std::vector<uint8_t> bright = px;
  JitterColors(bright.data(), 2, 1.5, 0.0);
  EXPECT_EQ(bright[0], 255) << "clamped";
  EXPECT_EQ(bright[1], 150);
  EXPECT_EQ(bright[5], 45);
}

}  // namespace g2p::model
