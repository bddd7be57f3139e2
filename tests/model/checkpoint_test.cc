// Checkpoints (g2p/model/net.h, predictor.h): save/load round trip and clear errors.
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
}

}  // namespace
}  // namespace g2p::model
