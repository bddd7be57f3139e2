// Tests of the Gesture2Path network, its checkpoints, the Predictor and training.

#include <gtest/gtest.h>

#include <set>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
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
#include "g2p_test_support.h"

namespace g2p::model {
namespace {

namespace fs = std::filesystem;

// a fresh empty folder per test
std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("g2p_model_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

NetConfig TinyNet(int k = 2, int l = 3, int image = 16, int grid = 16) {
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

TrainConfig TinyTrain(int epochs) {
  TrainConfig c;
  c.net = TinyNet();
  c.epochs = epochs;
  c.batch_size = 8;
  c.lr = 3e-3;
  c.threads = 1;
  c.seed = 7;
  return c;
}

TrainRun QuietRun(const std::string& dir) {
  TrainRun run;
  run.out_dir = dir;
  run.show_progress = false;
  run.handle_sigint = false;
  return run;
}

data::WindowShape ShapeOf(const NetConfig& c) { return {c.k, c.l, c.image_size, c.grid_size}; }

using test_support::ErrorOf;

// (B, l, 2) outputs for several shapes, at batch 1 and 3, through forward and the Predictor
TEST(ModelNet, OutputShapesForSeveralConfigs) {
  torch::manual_seed(0);
  const std::vector<NetConfig> configs = {TinyNet(2, 3, 16, 16), TinyNet(4, 5, 32, 16),
                                          TinyNet(1, 1, 16, 32), NetConfig{}};
  for (const NetConfig& c : configs) {
    Gesture2PathNet net(c);
    net->eval();
    for (int64_t b : {1, 3}) {
      const auto rgb =
          torch::randint(0, 256, {b, c.k, c.image_size, c.image_size, 3}).to(torch::kUInt8);
      const auto grid = torch::zeros({b, c.k, c.grid_size, c.grid_size}, torch::kInt8);
      const auto tau = torch::randn({b, 2});
      torch::NoGradGuard no_grad;
      const auto out = net->forward(rgb, grid, tau);
      ASSERT_EQ(out.dim(), 3);
      EXPECT_EQ(out.size(0), b);
      EXPECT_EQ(out.size(1), c.l);
      EXPECT_EQ(out.size(2), 2);
      EXPECT_TRUE(torch::isfinite(out).all().item<bool>());
    }
  }
}

TEST(ModelNet, RejectsWrongInputShapes) {
  Gesture2PathNet net(TinyNet());
  const auto tau = torch::zeros({1, 2});
  const auto grid = torch::zeros({1, 2, 16, 16}, torch::kInt8);
  EXPECT_THROW(net->forward(torch::zeros({1, 3, 16, 16, 3}, torch::kUInt8), grid, tau), Error);
  EXPECT_THROW(net->forward(torch::zeros({1, 2, 16, 16, 3}, torch::kFloat), grid, tau), Error);
  EXPECT_THROW(net->forward(torch::zeros({1, 2, 16, 16, 3}, torch::kUInt8),
                            torch::zeros({1, 2, 8, 8}, torch::kInt8), tau),
               Error);
}

// statistics are applied inside the net: raw pixel 255 in channel c becomes (1 - mean) / std
TEST(ModelNet, NormalizesRawInputsWithStoredStatistics) {
  Gesture2PathNet net(TinyNet(1, 1, 16, 16));
  NormStats s;
  s.rgb_mean = {0.2f, 0.4f, 0.6f};
  s.rgb_std = {0.1f, 0.2f, 0.3f};
  s.grid_mean = 0.25f;
  s.grid_std = 0.5f;
  s.delta_mean = {0.05f, 0.0f};
  s.delta_std = {0.01f, 0.03f};
  net->SetStats(s);
  auto rgb = torch::full({1, 1, 16, 16, 3}, 255, torch::kUInt8);
  const auto n = net->NormalizeRgb(rgb);
  ASSERT_EQ(n.sizes(), (std::vector<int64_t>{1, 3, 1, 16, 16}));
  EXPECT_NEAR(n[0][0][0][0][0].item<float>(), (1 - 0.2f) / 0.1f, 1e-3);
  EXPECT_NEAR(n[0][2][0][5][7].item<float>(), (1 - 0.6f) / 0.3f, 1e-3);
  auto grid = torch::tensor({0, 100, -1, 0}, torch::kInt8).view({1, 1, 2, 2}).repeat({1, 1, 8, 8});
  const auto g = net->NormalizeGrid(grid);
  EXPECT_NEAR(g[0][0][0][0][0].item<float>(), (0 - 0.25f) / 0.5f, 1e-6);
  EXPECT_NEAR(g[0][0][0][0][1].item<float>(), (1 - 0.25f) / 0.5f, 1e-6);
  EXPECT_NEAR(g[0][0][0][1][0].item<float>(), (0.5f - 0.25f) / 0.5f, 1e-6);
  const NormStats back = net->GetStats();
  EXPECT_NEAR(back.rgb_mean[1], 0.4f, 1e-6);
  EXPECT_NEAR(back.rgb_std[2], 0.3f, 1e-6);
  EXPECT_NEAR(back.delta_std[1], 0.03f, 1e-7);
}

// the one-pass normalization gives the reference torch ops' values bit for bit (training
// results do not change with it)
TEST(ModelNet, FastNormalizationEqualsTheReferenceBitForBit) {
  Gesture2PathNet net(TinyNet(3, 2, 32, 16));
  NormStats s;
  s.rgb_mean = {0.31f, 0.47f, 0.52f};
  s.rgb_std = {0.17f, 0.23f, 0.29f};
  s.grid_mean = 0.13f;
  s.grid_std = 0.37f;
  net->SetStats(s);
  torch::manual_seed(3);
  const auto rgb = torch::randint(0, 256, {2, 3, 32, 32, 3}).to(torch::kUInt8);
  const auto grid = (torch::randint(-1, 101, {2, 3, 16, 16})).to(torch::kInt8);
  EXPECT_TRUE(torch::equal(net->NormalizeRgb(rgb), net->NormalizeRgbReference(rgb)));
  EXPECT_TRUE(torch::equal(net->NormalizeGrid(grid), net->NormalizeGridReference(grid)));
  net->UseReferenceNormalization(true);
  const auto tau = torch::randn({2, 2});
  const auto reference = net->forward(rgb, grid, tau);
  net->UseReferenceNormalization(false);
  EXPECT_TRUE(torch::equal(net->forward(rgb, grid, tau), reference));
}

// windows 0..59 of 6 demos (10 each): the demo-major order is a permutation of the pool whose
// consecutive 20 entries come from 2 demos, seeded; the default order mixes all demos
TEST(ModelTrain, DemoMajorOrderKeepsTheShuffleBufferToItsDemos) {
  struct TenPerDemo : data::InMemoryWindows {
    TenPerDemo() : data::InMemoryWindows({2, 3, 16, 16}) {}
    int64_t size() const override { return 60; }
    int64_t DemoOf(int64_t index) const override { return index / 10; }
  } source;
  std::vector<int64_t> pool(60);
  for (int64_t i = 0; i < 60; ++i) pool[size_t(i)] = i;
  TrainConfig c;
  c.shuffle_demos = 2;
  const auto order = EpochWindowOrder(c, source, pool, 1, 60);
  auto sorted = order;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, pool);
  for (size_t block = 0; block < 3; ++block) {
    std::set<int64_t> demos;
    for (size_t i = block * 20; i < block * 20 + 20; ++i) demos.insert(order[i] / 10);
    EXPECT_EQ(demos.size(), 2u) << "block " << block;
  }
  EXPECT_EQ(EpochWindowOrder(c, source, pool, 1, 60), order);
  EXPECT_NE(EpochWindowOrder(c, source, pool, 2, 60), order);
  // more entries than the pool: another pass, still whole groups
  EXPECT_EQ(EpochWindowOrder(c, source, pool, 1, 130).size(), 130u);
  c.shuffle_demos = 0;
  const auto global = EpochWindowOrder(c, source, pool, 1, 60);
  std::set<int64_t> first_demos;
  for (size_t i = 0; i < 20; ++i) first_demos.insert(global[i] / 10);
  EXPECT_GT(first_demos.size(), 2u);
}

TEST(ModelNet, NormStatsOfSyntheticWindows) {
  const auto windows = MakeSyntheticWindows({2, 3, 16, 16}, 20, 1);
  const NormStats s = ComputeNormStats(windows, 100);
  ASSERT_EQ(s.delta_mean.size(), 6u);
  // half left (+0.03), half right (-0.03): dy mean 0, std 0.03
  EXPECT_NEAR(s.delta_mean[1], 0.0, 1e-6);
  EXPECT_NEAR(s.delta_std[1], 0.03, 1e-5);
  EXPECT_GT(s.delta_mean[0], 0.04);
  EXPECT_GT(s.tau_mean[0], 1.0);
  EXPECT_GT(s.rgb_std[0], 0.05);
}

// the ablation sees only tau: changing the images and grids changes nothing
TEST(ModelNet, BlindNetIgnoresImagesAndGrids) {
  NetConfig c = TinyNet();
  c.blind = true;
  torch::manual_seed(3);
  Gesture2PathNet net(c);
  torch::NoGradGuard no_grad;
  const auto tau = torch::tensor({{2.f, 0.5f}});
  const auto a = net->forward(torch::zeros({1, 2, 16, 16, 3}, torch::kUInt8),
                              torch::zeros({1, 2, 16, 16}, torch::kInt8), tau);
  const auto b = net->forward(torch::full({1, 2, 16, 16, 3}, 200, torch::kUInt8),
                              torch::full({1, 2, 16, 16}, 100, torch::kInt8), tau);
  EXPECT_TRUE(torch::equal(a, b));
  const auto c2 =
      net->forward(torch::zeros({1, 2, 16, 16, 3}, torch::kUInt8),
                   torch::zeros({1, 2, 16, 16}, torch::kInt8), torch::tensor({{-2.f, 1.5f}}));
  EXPECT_FALSE(torch::equal(a, c2));
}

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

// a tiny dataset is learned: training L2 falls by >= 10x and the side is read from the pixels
TEST(ModelTrain, OverfitsTinyDatasetAndWritesRunFolder) {
  const std::string dir = TempDir("overfit");
  TrainConfig config = TinyTrain(40);
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 16, 21);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 22);
  const TrainResult r = Train(config, train, val, QuietRun(dir));
  ASSERT_EQ(r.history.size(), 40u);
  EXPECT_FALSE(r.interrupted);
  const double first = r.history.front().train_l2, last = r.history.back().train_l2;
  EXPECT_LE(last * 10, first) << "first " << first << " last " << last;
  // the run folder
  for (const char* f : {"config.yaml", "metrics.csv", "curve.png", "best.pt", "last.pt"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  const auto rows = ReadMetricsCsv(dir + "/metrics.csv");
  ASSERT_EQ(rows.size(), 40u);
  EXPECT_EQ(rows[39].epoch, 40);
  EXPECT_NEAR(rows[39].val_l2, r.history[39].val_l2, 1e-6 * r.history[39].val_l2);
  EXPECT_LT(rows[39].lr, rows[0].lr);  // cosine decay
  const auto resolved = LoadConfig<TrainConfig>(dir + "/config.yaml");
  EXPECT_EQ(resolved.net.k, 2);
  EXPECT_EQ(resolved.epochs, 40);
  // best.pt holds the lowest validation L2
  double best = 1e9;
  for (const auto& m : r.history) best = std::min(best, m.val_l2);
  EXPECT_DOUBLE_EQ(r.best_val_l2, best);
  const CheckpointInfo info = ReadCheckpointInfo(r.best_path);
  EXPECT_EQ(info.epoch, r.best_epoch);
  EXPECT_DOUBLE_EQ(info.best_val_l2, best);
  EXPECT_EQ(ReadCheckpointInfo(r.last_path).epoch, 40);
  // the predicted lateral deltas have the side of the blob
  Predictor predictor(r.last_path);
  for (int i = 0; i < 4; ++i) {
    data::Window w;
    train.Get(i, &w);
    const auto p = predictor.Predict(w);
    const float dy = p[1];
    EXPECT_EQ(dy > 0, w.gesture == "left") << i << " dy " << dy;
  }
}

// same seed, one thread: the same loss curve, number for number
TEST(ModelTrain, SameSeedGivesSameLossCurve) {
  TrainConfig config = TinyTrain(3);
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 16, 31);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 32);
  const TrainResult a = Train(config, train, val, QuietRun(TempDir("seed_a")));
  const TrainResult b = Train(config, train, val, QuietRun(TempDir("seed_b")));
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].train_l2, b.history[i].train_l2) << i;
    EXPECT_EQ(a.history[i].val_l2, b.history[i].val_l2) << i;
  }
  config.seed = 8;
  const TrainResult c = Train(config, train, val, QuietRun(TempDir("seed_c")));
  EXPECT_NE(a.history[0].train_l2, c.history[0].train_l2);
}

// an interrupted run (stop flag after epoch 2) resumed from last.pt ends where an uninterrupted
// run ends
TEST(ModelTrain, InterruptAndResumeMatchesUninterruptedRun) {
  TrainConfig config = TinyTrain(4);
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 16, 41);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 42);
  const TrainResult full = Train(config, train, val, QuietRun(TempDir("full")));

  const std::string dir = TempDir("resume");
  std::atomic<bool> stop{false};
  TrainRun run = QuietRun(dir);
  run.stop = &stop;
  run.on_epoch = [&](const EpochMetrics& m) {
    if (m.epoch == 2) stop = true;
  };
  const TrainResult first = Train(config, train, val, run);
  EXPECT_TRUE(first.interrupted);
  ASSERT_EQ(first.history.size(), 2u);
  EXPECT_EQ(ReadCheckpointInfo(dir + "/last.pt").epoch, 2);

  TrainRun again = QuietRun(dir);
  again.resume = true;
  const TrainResult second = Train(config, train, val, again);
  EXPECT_FALSE(second.interrupted);
  ASSERT_EQ(second.history.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(second.history[i].train_l2, full.history[i].train_l2,
                1e-6 * full.history[i].train_l2)
        << i;
    EXPECT_NEAR(second.history[i].val_l2, full.history[i].val_l2, 1e-6 * full.history[i].val_l2)
        << i;
  }
  EXPECT_EQ(ReadMetricsCsv(dir + "/metrics.csv").size(), 4u);
  // resuming a finished run does nothing more
  const TrainResult done = Train(config, train, val, again);
  EXPECT_EQ(done.history.size(), 4u);
  // resuming with another network is refused, naming last.pt
  TrainConfig other = config;
  other.net.hidden = 32;
  try {
    Train(other, train, val, again);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("last.pt"), std::string::npos) << e.what();
  }
}

// Ctrl-C: SIGINT during training saves last.pt and returns cleanly
TEST(ModelTrain, SigintSavesLastAndReturns) {
  TrainConfig config = TinyTrain(5);
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 16, 51);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 52);
  const std::string dir = TempDir("sigint");
  TrainRun run = QuietRun(dir);
  run.handle_sigint = true;
  run.on_epoch = [](const EpochMetrics& m) {
    if (m.epoch == 1) std::raise(SIGINT);
  };
  const TrainResult r = Train(config, train, val, run);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.history.size(), 1u);
  EXPECT_EQ(ReadCheckpointInfo(dir + "/last.pt").epoch, 1);
  // the handler is gone again: a SIGINT now would kill, so only check it was restored
  EXPECT_EQ(std::signal(SIGINT, SIG_DFL), SIG_DFL);
}

// the gesture is read from the pixels: a net that sees the images beats the blind ablation
TEST(ModelTrain, SeeingNetBeatsBlindAblation) {
  TrainConfig config = TinyTrain(15);
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 64, 61);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 32, 62);
  const TrainResult seeing = Train(config, train, val, QuietRun(TempDir("seeing")));
  config.net.blind = true;
  const TrainResult blind = Train(config, train, val, QuietRun(TempDir("blind")));
  // the blind net cannot know the side: its L2 stays near l * 0.03^2 = 0.0027
  EXPECT_GT(blind.best_val_l2, 0.0015);
  EXPECT_LT(seeing.best_val_l2 * 4, blind.best_val_l2)
      << "seeing " << seeing.best_val_l2 << " blind " << blind.best_val_l2;
}

TEST(ModelTrain, RejectsBadInput) {
  TrainConfig config = TinyTrain(1);
  const auto train = MakeSyntheticWindows({2, 3, 16, 16}, 4, 1);
  const auto val = MakeSyntheticWindows({3, 3, 16, 16}, 4, 2);
  EXPECT_THROW(Train(config, train, val, QuietRun(TempDir("bad"))), Error);
  data::InMemoryWindows empty({2, 3, 16, 16});
  EXPECT_THROW(Train(config, empty, train, QuietRun(TempDir("bad2"))), Error);
  TrainRun resume = QuietRun(TempDir("bad3"));
  resume.resume = true;
  EXPECT_THROW(Train(config, train, train, resume), Error);  // no last.pt
}

// the CLI: train on synthetic windows, then bench at a small size
TEST(ModelCli, TrainSyntheticAndBench) {
  const char* cli = std::getenv("G2P_CLI");
  ASSERT_NE(cli, nullptr);
  const std::string dir = TempDir("cli");
  const std::string train_cmd =
      std::string(cli) + " --log-level warn train --synthetic 16 --out " + dir +
      " --set epochs=2 --set net.k=2 --set net.l=3 --set net.image_size=16 --set net.grid_size=16"
      " --set net.rgb_channels=[8,16] --set net.grid_channels=[4,8] --set threads=1 2>&1";
  ASSERT_EQ(std::system(train_cmd.c_str()), 0) << train_cmd;
  EXPECT_EQ(ReadMetricsCsv(dir + "/metrics.csv").size(), 2u);
  EXPECT_EQ(ReadCheckpointInfo(dir + "/last.pt").net.k, 2);
  // resume after the end is a no-op that succeeds; a bad key is a clear error
  EXPECT_EQ(std::system((train_cmd + " --resume").c_str()), 0);
  EXPECT_NE(std::system((std::string(cli) + " train --synthetic 4 --out " + dir +
                         " --set nope=1 2>/dev/null")
                            .c_str()),
            0);
  const std::string json_path = dir + "/bench.json";
  const std::string bench_cmd = std::string(cli) +
                                " bench model --json --resolution 32 --k 2 --l 3 --iterations 5"
                                " --train-batches 1 --train-batch-size 2 > " +
                                json_path;
  ASSERT_EQ(std::system(bench_cmd.c_str()), 0);
  const auto j = nlohmann::json::parse(ReadFile(json_path));
  EXPECT_EQ(j.at("resolution").get<int>(), 32);
  EXPECT_EQ(j.at("k").get<int>(), 2);
  EXPECT_GT(j.at("infer_ms_p50").get<double>(), 0);
  EXPECT_GE(j.at("infer_ms_p99").get<double>(), j.at("infer_ms_p50").get<double>());
  EXPECT_GT(j.at("train_samples_per_s").get<double>(), 0);
  // bench train: both paths on the same batches give the same loss, and every field is there
  const std::string train_json = dir + "/bench_train.json";
  ASSERT_EQ(std::system((std::string(cli) +
                         " bench train --json --resolution 32 --k 2 --l 3 --batch-size 4 --steps 2"
                         " --warmup 1 --threads 1 > " + train_json)
                            .c_str()),
            0);
  const auto t = nlohmann::json::parse(ReadFile(train_json));
  for (const char* key : {"samples_per_s", "baseline_samples_per_s", "speedup", "gflops_achieved",
                          "peak_rss_mb"})
    EXPECT_GT(t.at(key).get<double>(), 0) << key;
  EXPECT_EQ(t.at("threads").get<int>(), 1);
  EXPECT_EQ(t.at("precision").get<std::string>(), "fp32");
  EXPECT_FALSE(t.at("isa").get<std::string>().empty());
  EXPECT_EQ(t.at("loss").get<double>(), t.at("baseline_loss").get<double>());
  EXPECT_GT(t.at("phases").at("forward_ms").get<double>(), 0);
  EXPECT_NE(std::system((std::string(cli) + " bench train --precision fp16 2>/dev/null").c_str()),
            0);
}

}  // namespace
}  // namespace g2p::model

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

// balance_gestures: each gesture's windows appear round(largest count / its count) times.
TEST(ModelTrain, BalancesTheGesturesOfAMultiGesturePool) {
  TrainConfig config = TinyTrain(1);
  data::InMemoryWindows src = MakeSyntheticWindows(ShapeOf(config.net), 14, 41);
  data::InMemoryWindows marked(src.shape());
  for (int64_t i = 0; i < src.size(); ++i) {
    data::Window w;
    src.Get(i, &w);
    w.gesture = i < 8 ? "left" : (i < 10 ? "circle" : "follow");  // 8, 2 and 4 windows
    marked.Add(std::move(w));
  }
  EXPECT_EQ(SamplingPool(marked, config).size(), 14u) << "off by default: every window once";
  config.balance_gestures = true;
  const std::vector<int64_t> pool = SamplingPool(marked, config);
  EXPECT_EQ(pool.size(), 8u + 2u * 4u + 4u * 2u);
  EXPECT_EQ(std::count(pool.begin(), pool.end(), 0), 1);
  EXPECT_EQ(std::count(pool.begin(), pool.end(), 9), 4) << "circle: 8 / 2";
  EXPECT_EQ(std::count(pool.begin(), pool.end(), 13), 2) << "follow: 8 / 4";
}

// mirror: the mirrored left/right windows join the training windows (the normalization
// statistics, computed over every training window, see tau's y symmetric about 0).
TEST(ModelTrain, MirrorAddsTheMirroredWindowsToTraining) {
  TrainConfig config = TinyTrain(1);
  config.norm_max_windows = 1000;
  data::InMemoryWindows src = MakeSyntheticWindows(ShapeOf(config.net), 8, 42);
  data::InMemoryWindows left(src.shape());
  for (int64_t i = 0; i < src.size(); ++i) {
    data::Window w;
    src.Get(i, &w);
    w.gesture = "left";
    w.tau[1] = 0.7f;
    left.Add(std::move(w));
  }
  float tau_y[2];
  for (const bool mirror : {false, true}) {
    config.mirror = mirror;
    const std::string dir = TempDir(mirror ? "mirror_on" : "mirror_off");
    const TrainResult r = Train(config, left, left, QuietRun(dir));
    tau_y[mirror] = LoadCheckpoint(r.last_path, nullptr).net->GetStats().tau_mean[1];
  }
  EXPECT_NEAR(tau_y[0], 0.7f, 1e-5);
  EXPECT_NEAR(tau_y[1], 0.0f, 1e-5);
}

// The gesture phase: windows within gesture_phase_s of the onset are scored on their own
// (val_l2_gesture, the L2 of exactly those windows) and appear gesture_weight times in the pool.
TEST(ModelTrain, ScoresAndWeightsTheGesturePhase) {
  const std::string dir = TempDir("gesture_phase");
  TrainConfig config = TinyTrain(2);
  config.gesture_phase_s = {0.0, 2.0};
  config.gesture_weight = 4;
  auto train = MakeSyntheticWindows(ShapeOf(config.net), 16, 31);
  auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 32);
  // windows 0-2 of the training set and 0-3 of the validation set are in the phase; 3 is just
  // after it, 4 has no onset at all
  auto mark = [](data::InMemoryWindows* src, int in_phase) {
    data::InMemoryWindows out(src->shape());
    for (int64_t i = 0; i < src->size(); ++i) {
      data::Window w;
      src->Get(i, &w);
      w.since_onset_s = i < in_phase ? 0.5 * double(i) : (i % 2 ? 2.5 : data::kNoOnset);
      out.Add(std::move(w));
    }
    *src = std::move(out);
  };
  mark(&train, 3);
  mark(&val, 4);
  EXPECT_TRUE(InGesturePhase(train, 0, config));
  EXPECT_TRUE(InGesturePhase(train, 2, config));
  EXPECT_FALSE(InGesturePhase(train, 3, config));  // 2.5 s after the onset
  EXPECT_FALSE(InGesturePhase(train, 4, config));  // no onset
  const std::vector<int64_t> pool = SamplingPool(train, config);
  EXPECT_EQ(pool.size(), 16u + 3u * 3u);
  for (int64_t i = 0; i < 16; ++i)
    EXPECT_EQ(std::count(pool.begin(), pool.end(), i), i < 3 ? 4 : 1) << "window " << i;
  config.gesture_weight = 1;
  EXPECT_EQ(SamplingPool(train, config).size(), 16u);
  config.gesture_weight = 4;

  const TrainResult r = Train(config, train, val, QuietRun(dir));
  ASSERT_EQ(r.history.size(), 2u);
  // val_l2_gesture is the mean L2 of the last net on validation windows 0-3
  Predictor predictor(r.last_path);
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    data::Window w;
    val.Get(i, &w);
    const auto p = predictor.Predict(w);
    for (size_t j = 0; j < p.size(); ++j) sum += std::pow(double(p[j]) - w.deltas[j], 2);
  }
  EXPECT_NEAR(r.history.back().val_l2_gesture, sum / 4, 1e-4 * sum / 4);
  EXPECT_NE(r.history.back().val_l2_gesture, r.history.back().val_l2);
  const auto rows = ReadMetricsCsv(dir + "/metrics.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NEAR(rows[1].val_l2_gesture, r.history.back().val_l2_gesture,
              1e-6 * r.history.back().val_l2_gesture);

  // without onsets the column is empty (NaN), and a metrics.csv from before the column still reads
  const std::string dir2 = TempDir("gesture_phase_none");
  config.epochs = 1;
  const auto plain = MakeSyntheticWindows(ShapeOf(config.net), 8, 33);
  const TrainResult r2 = Train(config, plain, plain, QuietRun(dir2));
  EXPECT_TRUE(std::isnan(r2.history.back().val_l2_gesture));
  EXPECT_TRUE(std::isnan(ReadMetricsCsv(dir2 + "/metrics.csv")[0].val_l2_gesture));
  WriteFileAtomic(dir2 + "/old.csv", "epoch,train_l2,val_l2,lr,seconds\n1,0.5,0.25,0.001,2.0\n");
  const auto old = ReadMetricsCsv(dir2 + "/old.csv");
  ASSERT_EQ(old.size(), 1u);
  EXPECT_DOUBLE_EQ(old[0].val_l2, 0.25);
  EXPECT_TRUE(std::isnan(old[0].val_l2_gesture));
}

// train.save_every keeps every n-th epoch's weights next to best.pt and last.pt
TEST(ModelTrain, SaveEveryKeepsTheNthEpochs) {
  const std::string dir = TempDir("save_every");
  TrainConfig config = TinyTrain(4);
  config.save_every = 2;
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 8, 71);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 4, 72);
  Train(config, train, val, QuietRun(dir));
  EXPECT_FALSE(fs::exists(dir + "/epoch_001.pt"));
  EXPECT_FALSE(fs::exists(dir + "/epoch_003.pt"));
  EXPECT_EQ(ReadCheckpointInfo(dir + "/epoch_002.pt").epoch, 2);
  EXPECT_EQ(ReadCheckpointInfo(dir + "/epoch_004.pt").epoch, 4);
  config.save_every = -1;
  EXPECT_NE(ErrorOf([&] { config.Validate(); }).find("save_every must be >= 0"),
            std::string::npos);
}

// ScoreCheckpoint: per-bin means equal the Predictor's per-window L2, the subset is evenly
// spaced, and bad edges or a checkpoint of another shape are clear errors
TEST(ModelScore, BinsTheWindowsByTimeSinceTheOnset) {
  const std::string dir = TempDir("score");
  const NetConfig net = TinyNet();
  const std::string path = dir + "/random.pt";
  WriteRandomCheckpoint(path, net, 3);
  const data::InMemoryWindows raw = MakeSyntheticWindows(ShapeOf(net), 12, 5);
  const double onsets[6] = {-1.0, 0.3, 1.0, 2.0, 7.0, data::kNoOnset};
  data::InMemoryWindows src(raw.shape());
  for (int64_t i = 0; i < raw.size(); ++i) {
    data::Window w;
    raw.Get(i, &w);
    w.since_onset_s = onsets[i % 6];
    src.Add(std::move(w));
  }
  ScoreOptions o;
  o.edges_s = {0.0, 0.6, 1.6};
  o.threads = 1;
  o.batch_size = 5;  // batches that do not divide the windows
  o.show_progress = false;
  const CheckpointScore s = ScoreCheckpoint(path, src, o);
  ASSERT_EQ(s.bins.size(), 5u);
  EXPECT_EQ(s.bins[0].label, "< 0 s");
  EXPECT_EQ(s.bins[2].label, "0.6-1.6 s");
  EXPECT_EQ(s.bins[3].label, ">= 1.6 s");
  EXPECT_EQ(s.bins[4].label, "no onset");
  EXPECT_FALSE(s.blind);
  EXPECT_EQ(s.windows, 12);

  Predictor predictor(path);
  std::vector<double> sum(5, 0.0), count(5, 0.0);
  double total = 0;
  for (int64_t i = 0; i < src.size(); ++i) {
    data::Window w;
    src.Get(i, &w);
    const auto p = predictor.Predict(w);
    double l2 = 0;
    for (size_t j = 0; j < p.size(); ++j) l2 += std::pow(double(p[j]) - w.deltas[j], 2);
    const size_t b = ScoreBinOf(o.edges_s, w.since_onset_s);
    sum[b] += l2;
    count[b] += 1;
    total += l2;
  }
  EXPECT_EQ(count[3], 4);  // 2.0 s and 7.0 s
  EXPECT_NEAR(s.mean_l2, total / 12, 1e-4 * total / 12);
  for (size_t b = 0; b < 5; ++b) {
    EXPECT_EQ(s.bins[b].windows, int64_t(count[b])) << s.bins[b].label;
    EXPECT_NEAR(s.bins[b].mean_l2, sum[b] / count[b], 1e-4 * sum[b] / count[b]) << s.bins[b].label;
  }

  // an evenly spaced subset: windows 0, 3, 6, 9 (onsets -1, 2, -1, 2); empty bins are NaN and
  // the "no onset" bin is left out when it has no window
  o.max_windows = 4;
  const CheckpointScore sub = ScoreCheckpoint(path, src, o);
  ASSERT_EQ(sub.bins.size(), 4u);
  EXPECT_EQ(sub.windows, 4);
  EXPECT_EQ(sub.bins[0].windows, 2);
  EXPECT_EQ(sub.bins[3].windows, 2);
  EXPECT_TRUE(std::isnan(sub.bins[1].mean_l2));

  o.edges_s = {0.0, 0.0};
  EXPECT_NE(ErrorOf([&] { ScoreCheckpoint(path, src, o); }).find("bin edges must increase"),
            std::string::npos);
  o.edges_s = {0.0};
  const data::InMemoryWindows other = MakeSyntheticWindows({3, 3, 16, 16}, 2, 1);
  const std::string e = ErrorOf([&] { ScoreCheckpoint(path, other, o); });
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("k 2"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] { ScoreCheckpoint(dir + "/missing.pt", src, o); }).find("missing.pt"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p::model
