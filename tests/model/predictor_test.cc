// Checkpoints and the Predictor (g2p/model/predictor.h, the save/load of net.h): round trip, clear
// errors, random checkpoints, window checks.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <limits>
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

// save -> load gives the same outputs, via the net and via the Predictor
TEST(ModelCheckpoint, SaveLoadGivesIdenticalOutputs) {
  const std::string dir = TempDir("saveload");
  const NetConfig c = TinyNet(3, 4, 16, 16);
  torch::manual_seed(11);
  Gesture2PathNet net(c);
  const auto windows = MakeSyntheticWindows(ShapeOf(c), 4, 5);
  net->SetStats(ComputeNormStats(windows, 10));
  net->eval();
  CheckpointMeta meta;
  meta.epoch = 17;
  meta.best_val_l2 = 0.125;
  meta.run_config_json = R"({"hello":"world"})";
  const std::string path = dir + "/net.pt";
  SaveCheckpoint(path, *net, meta);

  const Batch batch = AssembleBatch(windows, {0, 1, 2, 3});
  torch::NoGradGuard no_grad;
  const auto before = net->forward(batch.rgb, batch.grid, batch.tau);
  LoadedCheckpoint loaded = LoadCheckpoint(path, &c);
  const auto after = loaded.net->forward(batch.rgb, batch.grid, batch.tau);
  EXPECT_TRUE(torch::equal(before, after));
  EXPECT_EQ(loaded.info.epoch, 17);
  EXPECT_DOUBLE_EQ(loaded.info.best_val_l2, 0.125);
  EXPECT_EQ(loaded.info.run_config_json, meta.run_config_json);
  EXPECT_EQ(loaded.info.net, c);
  EXPECT_NEAR(loaded.info.stats.delta_std[1], net->GetStats().delta_std[1], 1e-7);

  // the Predictor's lookup-table normalization matches the net's tensor normalization
  Predictor predictor(path);
  EXPECT_EQ(predictor.shape(), ShapeOf(c));
  for (int i = 0; i < 4; ++i) {
    data::Window w;
    windows.Get(i, &w);
    const std::vector<float> p = predictor.Predict(w);
    ASSERT_EQ(p.size(), size_t(c.l) * 2);
    for (int j = 0; j < c.l * 2; ++j)
      EXPECT_NEAR(p[size_t(j)], before[i].view(-1)[j].item<float>(), 1e-6) << i << " " << j;
  }
  // repeated calls reuse the buffers and give the same answer
  data::Window w;
  windows.Get(2, &w);
  EXPECT_EQ(predictor.Predict(w), predictor.Predict(w));
  ReadCheckpointInfo(path, &c);
}

// fuzzed: LibTorch's load accepts a stored tensor of another shape for a weight or buffer, and
// the net then failed in its first forward pass; the loader checks every shape
TEST(ModelCheckpoint, AWeightOfAnotherShapeIsCorrupt) {
  const std::string dir = TempDir("shapes");
  Gesture2PathNet net(TinyNet());
  {
    torch::NoGradGuard no_grad;
    net->tau_mean.set_data(torch::zeros({5}));
  }
  const std::string path = dir + "/bad_shape.pt";
  SaveCheckpoint(path, *net, CheckpointMeta{});
  std::string m;
  try {
    LoadCheckpoint(path);
  } catch (const Error& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("is corrupt: tensor 'tau_mean' has shape [5] (Float), the network needs [1, 2]"),
            std::string::npos)
      << m;
}

TEST(ModelCheckpoint, ClearErrorsForMissingTruncatedCorruptAndOtherConfig) {
  const std::string dir = TempDir("errors");
  const NetConfig c = TinyNet();
  Gesture2PathNet net(c);
  const std::string path = dir + "/good.pt";
  SaveCheckpoint(path, *net, CheckpointMeta{});
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no g2p::Error");
  };
  // missing
  const std::string missing = dir + "/nope.pt";
  std::string m = message([&] { LoadCheckpoint(missing); });
  EXPECT_NE(m.find(missing), std::string::npos) << m;
  EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
  EXPECT_NE(message([&] { Predictor p(missing); }).find("does not exist"), std::string::npos);
  // truncated
  const std::string bytes = ReadFile(path);
  const std::string truncated = dir + "/truncated.pt";
  WriteFileAtomic(truncated, bytes.substr(0, bytes.size() / 2));
  m = message([&] { LoadCheckpoint(truncated); });
  EXPECT_NE(m.find(truncated), std::string::npos) << m;
  EXPECT_NE(m.find("truncated or corrupt"), std::string::npos) << m;
  // not a checkpoint at all
  const std::string garbage = dir + "/garbage.pt";
  WriteFileAtomic(garbage, "this is not a zip archive");
  m = message([&] { ReadCheckpointInfo(garbage); });
  EXPECT_NE(m.find(garbage), std::string::npos) << m;
  // another network config: names the file and the differing keys
  NetConfig other = c;
  other.k = 5;
  other.hidden = 32;
  m = message([&] { LoadCheckpoint(path, &other); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("different network"), std::string::npos) << m;
  EXPECT_NE(m.find("k = 2 (expected 5)"), std::string::npos) << m;
  EXPECT_NE(m.find("hidden = 64 (expected 32)"), std::string::npos) << m;
  EXPECT_NE(message([&] { Predictor p(path, {}, &other); }).find("different network"),
            std::string::npos);
  // the good one still loads
  EXPECT_NO_THROW(LoadCheckpoint(path, &c));
  // NaN weights: the file is readable, the tensor is named (it once loaded, and the policy
  // silently fell back to the MPC at every step)
  {
    torch::NoGradGuard no_grad;
    net->fc1->weight[0][3] = std::numeric_limits<float>::quiet_NaN();
  }
  const std::string nan_path = dir + "/nan.pt";
  SaveCheckpoint(nan_path, *net, CheckpointMeta{});
  m = message([&] { LoadCheckpoint(nan_path); });
  EXPECT_NE(m.find("checkpoint '" + nan_path + "' is corrupt: tensor 'fc1.weight' has 1 "
                   "non-finite values"),
            std::string::npos) << m;
  EXPECT_NE(message([&] { Predictor p(nan_path); }).find("fc1.weight"), std::string::npos);
}


// WriteRandomCheckpoint: a loadable, seeded, untrained network with default statistics
TEST(ModelPredictor, RandomCheckpointIsSeededAndReadable) {
  const std::string dir = TempDir("random");
  const NetConfig c = TinyNet(2, 3, 16, 16);
  WriteRandomCheckpoint(dir + "/a.pt", c, 4);
  WriteRandomCheckpoint(dir + "/b.pt", c, 4);
  WriteRandomCheckpoint(dir + "/c.pt", c, 5);
  const CheckpointInfo info = ReadCheckpointInfo(dir + "/a.pt", &c);
  EXPECT_EQ(info.net, c);
  EXPECT_EQ(info.epoch, 0);
  EXPECT_EQ(info.stats.rgb_mean.size(), 3u);
  EXPECT_EQ(info.stats.rgb_mean, ReadCheckpointInfo(dir + "/c.pt").stats.rgb_mean)
      << "the untrained network's statistics do not depend on the seed";
  EXPECT_FALSE(IsTorchScriptModel(dir + "/a.pt")) << "a C++ checkpoint is no TorchScript archive";
  EXPECT_FALSE(IsTorchScriptModel(dir + "/missing.pt"));
  const auto windows = MakeSyntheticWindows(ShapeOf(c), 1, 3);
  data::Window w;
  windows.Get(0, &w);
  PredictorOptions po;
  po.warm_up = false;
  Predictor a(dir + "/a.pt", po), b(dir + "/b.pt", po), other(dir + "/c.pt", po);
  EXPECT_EQ(a.net_config(), c);
  EXPECT_EQ(a.info().net, c);
  EXPECT_EQ(a.shape(), (data::WindowShape{2, 3, 16, 16}));
  const std::vector<float> pa = a.Predict(w);
  ASSERT_EQ(pa.size(), 6u);
  for (float v : pa) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(pa, b.Predict(w)) << "same seed, same weights";
  EXPECT_NE(pa, other.Predict(w));
  // the pointer interface gives what the Window one gives
  std::vector<const uint8_t*> frames;
  std::vector<const int8_t*> grids;
  for (int t = 0; t < 2; ++t) {
    frames.push_back(w.rgb.data() + size_t(t) * 16 * 16 * 3);
    grids.push_back(w.occupancy.data() + size_t(t) * 16 * 16);
  }
  std::vector<float> out(6);
  a.Predict(frames.data(), grids.data(), w.tau, out.data());
  EXPECT_EQ(out, pa);
  // moved-from predictors hand over the loaded network
  Predictor moved = std::move(a);
  EXPECT_EQ(moved.Predict(w), pa);
}

// a checkpoint with answer heads: PredictAnswers gives every head and the logits, Predict the
// head with the largest logit (the net's forward); a net without them says so
TEST(ModelPredictor, AnswerHeadsComeBackWithTheirLogits) {
  const std::string dir = TempDir("answers");
  NetConfig c = TinyNet(2, 3, 16, 16);
  c.gesture_classes = 5;
  c.answer_heads = true;
  WriteRandomCheckpoint(dir + "/a.pt", c, 4);
  WriteRandomCheckpoint(dir + "/plain.pt", TinyNet(2, 3, 16, 16), 4);
  PredictorOptions po;
  po.warm_up = false;
  Predictor p(dir + "/a.pt", po), plain(dir + "/plain.pt", po);
  EXPECT_EQ(p.answer_classes(), 5);
  EXPECT_EQ(plain.answer_classes(), 0);
  const auto windows = MakeSyntheticWindows(ShapeOf(c), 3, 5);
  std::vector<const uint8_t*> frames(2);
  std::vector<const int8_t*> grids(2);
  for (int64_t i = 0; i < windows.size(); ++i) {
    data::Window w;
    windows.Get(i, &w);
    for (int t = 0; t < 2; ++t) {
      frames[size_t(t)] = w.rgb.data() + size_t(t) * 16 * 16 * 3;
      grids[size_t(t)] = w.occupancy.data() + size_t(t) * 16 * 16;
    }
    std::vector<float> answers(5 * 6), logits(5);
    p.PredictAnswers(frames.data(), grids.data(), w.tau, answers.data(), logits.data());
    const long best = long(std::max_element(logits.begin(), logits.end()) - logits.begin());
    EXPECT_EQ(p.Predict(w), std::vector<float>(answers.begin() + best * 6,
                                               answers.begin() + best * 6 + 6));
    EXPECT_NE(std::vector<float>(answers.begin(), answers.begin() + 6),
              std::vector<float>(answers.begin() + 6, answers.begin() + 12));
    EXPECT_NE(ErrorOf([&] {
                plain.PredictAnswers(frames.data(), grids.data(), w.tau, answers.data(),
                                     logits.data());
              }).find("needs a checkpoint with answer heads"),
              std::string::npos);
  }
}

TEST(ModelPredictor, WindowOfTheWrongShapeIsAnError) {
  const std::string dir = TempDir("shape");
  const NetConfig c = TinyNet(2, 3, 16, 16);
  WriteRandomCheckpoint(dir + "/a.pt", c);
  PredictorOptions po;
  po.warm_up = false;
  Predictor p(dir + "/a.pt", po);
  const auto windows = MakeSyntheticWindows({2, 3, 16, 16}, 1, 3);
  data::Window w;
  windows.Get(0, &w);
  data::Window short_rgb = w;
  short_rgb.rgb.resize(w.rgb.size() / 2);
  EXPECT_THROW(p.Predict(short_rgb), Error);
  data::Window short_grid = w;
  short_grid.occupancy.pop_back();
  EXPECT_THROW(p.Predict(short_grid), Error);
  EXPECT_EQ(p.Predict(w).size(), 6u) << "the good window still works";
}

}  // namespace
}  // namespace g2p::model
