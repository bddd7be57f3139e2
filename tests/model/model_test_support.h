#pragma once
// Helpers shared by the model tests (tests/model/*_test.cc): a temp folder, a tiny network and
// training config, a quiet training run.

#include <unistd.h>

#include <filesystem>
#include <string>

#include "g2p/model/config.h"
#include "g2p/model/train.h"
#include "g2p_test_support.h"

namespace g2p::model {

namespace fs = std::filesystem;

// a fresh empty folder per test
inline std::string TempDir(const std::string& name) {
  return test_support::FreshTempDir("model_test", name);
}

inline NetConfig TinyNet(int k = 2, int l = 3, int image = 16, int grid = 16) {
  NetConfig c;
  c.k = k;
  c.l = l;
  c.image_size = image;
  c.grid_size = grid;
  c.rgb_channels = {8, 16};
  c.grid_channels = {4, 8};
  c.hidden = 64;
  return c;
}

inline TrainConfig TinyTrain(int epochs) {
  TrainConfig c;
  c.net = TinyNet();
  c.epochs = epochs;
  c.batch_size = 8;
  c.lr = 3e-3;
  c.threads = 1;
  c.seed = 7;
  return c;
}

inline TrainRun QuietRun(const std::string& dir) {
  TrainRun run;
  run.out_dir = dir;
  run.show_progress = false;
  run.handle_sigint = false;
  return run;
}

inline data::WindowShape ShapeOf(const NetConfig& c) { return {c.k, c.l, c.image_size, c.grid_size}; }

using test_support::ErrorOf;

}  // namespace g2p::model
