// Training (g2p/model/train.h): overfitting, determinism, resume, SIGINT, sampling, weighting.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <string>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/gesture.h"
#include "g2p/model/augment.h"
#include "g2p/model/net.h"
#include "g2p/model/predictor.h"
#include "g2p/model/score.h"
#include "g2p/model/synthetic.h"
#include "g2p/model/train.h"
#include "model_test_support.h"

namespace g2p::model {
namespace {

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

// train --head-data: windows marked head_only teach the gesture head but not the deltas. Every
// training window comes twice, the copy with the other side's deltas: marked head-only, the net
// still reads the side from the pixels; without a gesture head they are refused
TEST(ModelTrain, HeadOnlyWindowsDoNotTeachTheDeltas) {
  const std::string dir = TempDir("head_only");
  TrainConfig config = TinyTrain(40);
  config.gesture_head_weight = 0.05;
  const auto plain = MakeSyntheticWindows(ShapeOf(config.net), 16, 21);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 22);
  data::InMemoryWindows mixed(ShapeOf(config.net));
  for (int64_t i = 0; i < plain.size(); ++i) {
    data::Window w;
    plain.Get(i, &w);
    mixed.Add(w);
    for (size_t j = 1; j < w.deltas.size(); j += 2) w.deltas[j] = -w.deltas[j];
    w.head_only = true;
    mixed.Add(w);
  }
  const TrainResult r = Train(config, mixed, val, QuietRun(dir));
  Predictor predictor(r.last_path);
  for (int i = 0; i < 4; ++i) {
    data::Window w;
    plain.Get(i, &w);
    EXPECT_EQ(predictor.Predict(w)[1] > 0, w.gesture == "left") << i;
  }
  config.gesture_head_weight = 0;
  const std::string err =
      ErrorOf([&] { Train(config, mixed, val, QuietRun(TempDir("head_only_no_head"))); });
  EXPECT_NE(err.find("--head-data"), std::string::npos) << err;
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

// a finished run is not written over: without --resume or --overwrite it is refused, --resume
// with another config names the keys (the runtime keys may change), --overwrite starts over
TEST(ModelTrain, AFinishedRunIsNeverWrittenOverWithoutOverwrite) {
  const TrainConfig config = TinyTrain(1);
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 16, 71);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 72);
  const std::string dir = TempDir("finished");
  Train(config, train, val, QuietRun(dir));
  const std::string best = ReadFile(dir + "/best.pt"), csv = ReadFile(dir + "/metrics.csv");
  std::string e = ErrorOf([&] { Train(config, train, val, QuietRun(dir)); });
  EXPECT_NE(e.find(dir + " already holds a training run"), std::string::npos) << e;
  EXPECT_NE(e.find("pass --overwrite to replace it, --resume to continue it"), std::string::npos)
      << e;
  TrainRun resume = QuietRun(dir);
  resume.resume = true;
  TrainConfig other = config;
  other.lr = 1e-3;
  other.threads = 2;
  e = ErrorOf([&] { Train(other, train, val, resume); });
  EXPECT_NE(e.find("trained with another config (lr: 0.003 -> 0.001)"), std::string::npos) << e;
  EXPECT_EQ(ReadFile(dir + "/best.pt"), best);
  EXPECT_EQ(ReadFile(dir + "/metrics.csv"), csv);
  other.lr = config.lr;  // threads alone: how, not what
  EXPECT_EQ(Train(other, train, val, resume).history.size(), 1u);
  EXPECT_EQ(ReadFile(dir + "/metrics.csv"), csv);
  // --overwrite: the old run goes as a whole (an epoch_<e>.pt of it too)
  WriteFileAtomic(dir + "/epoch_005.pt", "of the old run");
  TrainRun over = QuietRun(dir);
  over.overwrite = true;
  EXPECT_EQ(Train(TinyTrain(2), train, val, over).history.size(), 2u);
  EXPECT_EQ(ReadMetricsCsv(dir + "/metrics.csv").size(), 2u);
  EXPECT_FALSE(fs::exists(dir + "/epoch_005.pt"));
  EXPECT_FALSE(fs::exists(dir + "/.lock"));
  over.resume = true;
  EXPECT_NE(ErrorOf([&] { Train(config, train, val, over); }).find("exclude each other"),
            std::string::npos);
}

// a full disk while saving: one error naming the file and the cause (no abort inside torch),
// last.pt of the finished epochs intact, no temporary left; with space again --resume goes on
TEST(ModelTrain, AFullDiskIsAnErrorThatKeepsTheFinishedEpochs) {
  test_support::SmallTmpfs tmpfs(5);
  if (!tmpfs.ok()) GTEST_SKIP() << tmpfs.why();
  const TrainConfig config = TinyTrain(2);
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 16, 81);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 82);
  const std::string dir = tmpfs.dir() + "/run";
  std::atomic<bool> stop{false};
  TrainRun first = QuietRun(dir);
  first.stop = &stop;
  first.on_epoch = [&](const EpochMetrics& m) { stop = m.epoch == 1; };
  ASSERT_TRUE(Train(config, train, val, first).interrupted);
  const std::string last = ReadFile(dir + "/last.pt");
  tmpfs.FillLeaving(8192);
  TrainRun again = QuietRun(dir);
  again.resume = true;
  const std::string e = ErrorOf([&] { Train(config, train, val, again); });
  EXPECT_NE(e.find("No space left on device"), std::string::npos) << e;
  EXPECT_NE(e.find(dir + "/"), std::string::npos) << e;
  EXPECT_EQ(ReadFile(dir + "/last.pt"), last);
  EXPECT_EQ(test_support::SmallTmpfs::Temporaries(tmpfs.dir()), std::vector<std::string>{});
  tmpfs.Unfill();
  EXPECT_EQ(Train(config, train, val, again).history.size(), 2u);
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

// windows whose frames are blank and whose one input channel "side" (+1 / -1, constant over the
// k steps) decides the answer: l deltas of (0.05, 0.03 * side)
data::InMemoryWindows SideWindows(const NetConfig& net, int count, uint64_t seed) {
  data::WindowShape shape = ShapeOf(net);
  shape.inputs = {"side"};
  shape.input_mirror = {-1.f};
  data::InMemoryWindows windows(shape);
  std::mt19937_64 rng(seed);
  for (int i = 0; i < count; ++i) {
    const float side = (rng() & 1) ? 1.f : -1.f;
    data::Window w;
    w.rgb.assign(size_t(net.k) * net.image_size * net.image_size * 3, 128);
    w.occupancy.assign(size_t(net.k) * net.grid_size * net.grid_size, 0);
    w.tau = {4.f, 0.f};
    for (int j = 0; j < net.l; ++j) w.deltas.insert(w.deltas.end(), {0.05f, 0.03f * side});
    w.inputs.assign(size_t(net.k), side);
    w.gesture = side > 0 ? "left" : "right";
    windows.Add(std::move(w));
  }
  return windows;
}

// an observation channel is learned from: with only the channel (blind to frames) the net finds
// the side; without it it cannot. The checkpoint keeps the inputs, and the Predictor needs them.
TEST(ModelTrain, LearnsFromAnInputChannel) {
  TrainConfig config = TinyTrain(15);
  config.net.blind = true;
  config.net.inputs = {"side"};
  const auto train = SideWindows(config.net, 64, 71);
  const auto val = SideWindows(config.net, 32, 72);
  const std::string dir = TempDir("inputs");
  const TrainResult with = Train(config, train, val, QuietRun(dir));
  EXPECT_LT(with.best_val_l2, 2e-4) << "with the channel";
  // the same windows without the channel: the side is a coin flip, L2 near l * 0.03^2 = 0.0027
  data::WindowShape plain_shape = ShapeOf(config.net);
  data::InMemoryWindows plain_train(plain_shape), plain_val(plain_shape);
  for (int64_t i = 0; i < train.size(); ++i) {
    data::Window w;
    train.Get(i, &w);
    w.inputs.clear();
    plain_train.Add(w);
  }
  for (int64_t i = 0; i < val.size(); ++i) {
    data::Window w;
    val.Get(i, &w);
    w.inputs.clear();
    plain_val.Add(w);
  }
  TrainConfig plain = config;
  plain.net.inputs.clear();
  const TrainResult without = Train(plain, plain_train, plain_val, QuietRun(TempDir("noinputs")));
  EXPECT_GT(without.best_val_l2, 10 * with.best_val_l2)
      << "without " << without.best_val_l2 << " with " << with.best_val_l2;
  // the checkpoint: inputs and their size, the statistics of the channel
  const CheckpointInfo info = ReadCheckpointInfo(with.best_path);
  EXPECT_EQ(info.net.inputs, std::vector<std::string>{"side"});
  EXPECT_EQ(info.net.input_dim, 1);
  ASSERT_EQ(info.stats.input_mean.size(), 1u);
  EXPECT_NEAR(info.stats.input_std[0], 1.0, 0.1);
  Predictor predictor(with.best_path);
  EXPECT_EQ(predictor.shape().inputs, std::vector<std::string>{"side"});
  data::Window w;
  val.Get(0, &w);
  const std::vector<float> out = predictor.Predict(w);
  EXPECT_NEAR(out[1], w.deltas[1], 0.01) << "the predicted side";
  // the low-level call without the channel values is an error naming them
  std::vector<const uint8_t*> frames(2, w.rgb.data());
  std::vector<const int8_t*> grids(2, w.occupancy.data());
  std::vector<float> deltas(6);
  EXPECT_NE(ErrorOf([&] { predictor.Predict(frames.data(), grids.data(), w.tau, deltas.data()); })
                .find("reads the input channels [side]"),
            std::string::npos);
  // training asks the windows for exactly the configured channels
  TrainConfig other = config;
  other.net.inputs = {"odometry"};
  EXPECT_NE(ErrorOf([&] { Train(other, train, val, QuietRun(TempDir("other"))); })
                .find("the windows carry the input channels [side] but train.net.inputs is "
                      "[odometry]"),
            std::string::npos);
}

// a run whose loss turns non-finite stops with an error naming the epoch, and a batch that cannot
// fit in memory is refused before any allocation
TEST(ModelTrain, DivergenceAndHugeBatchesAreErrors) {
  TrainConfig config = TinyTrain(2);
  data::InMemoryWindows train = MakeSyntheticWindows(ShapeOf(config.net), 16, 81);
  data::InMemoryWindows poisoned(ShapeOf(config.net));
  for (int64_t i = 0; i < train.size(); ++i) {
    data::Window w;
    train.Get(i, &w);
    if (i == 5) w.deltas[0] = std::numeric_limits<float>::infinity();
    poisoned.Add(w);
  }
  const std::string e = ErrorOf([&] { Train(config, poisoned, train, QuietRun(TempDir("nan"))); });
  EXPECT_NE(e.find("training diverged in epoch 1"), std::string::npos) << e;
  config.batch_size = 100000000;
  const std::string big = ErrorOf([&] { Train(config, train, train, QuietRun(TempDir("big"))); });
  EXPECT_NE(big.find("a batch of 100000000 windows of k = 2 frames at 16x16 needs"),
            std::string::npos) << big;
  EXPECT_NE(big.find("lower train.batch_size or train.net.k"), std::string::npos) << big;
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

// balance_gestures: each gesture's windows appear round(largest count / its count) times, or
// with balance_exact the unrounded ratio on average.
TEST(ModelTrain, BalancesTheGesturesOfAMultiGesturePool) {
  TrainConfig config = TinyTrain(1);
  const data::InMemoryWindows src = MakeSyntheticWindows(ShapeOf(config.net), 14, 41);
  // windows 0..7 left, then circle up to `follow_from`, the rest follow
  auto with_gestures = [&](int64_t follow_from) {
    data::InMemoryWindows out(src.shape());
    for (int64_t i = 0; i < src.size(); ++i) {
      data::Window w;
      src.Get(i, &w);
      w.gesture = i < 8 ? "left" : (i < follow_from ? "circle" : "follow");
      out.Add(std::move(w));
    }
    return out;
  };
  const data::InMemoryWindows marked = with_gestures(10);  // 8, 2 and 4 windows
  EXPECT_EQ(SamplingPool(marked, config).size(), 14u) << "off by default: every window once";
  config.balance_gestures = true;
  const std::vector<int64_t> pool = SamplingPool(marked, config);
  EXPECT_EQ(pool.size(), 8u + 2u * 4u + 4u * 2u);
  EXPECT_EQ(std::count(pool.begin(), pool.end(), 0), 1);
  EXPECT_EQ(std::count(pool.begin(), pool.end(), 9), 4) << "circle: 8 / 2";
  EXPECT_EQ(std::count(pool.begin(), pool.end(), 13), 2) << "follow: 8 / 4";

  // balance_exact: 8 left, 3 circle, 3 follow windows; circle and follow weigh 8 / 3 each, so
  // their windows come 3, 2, 3 times (error diffusion) and each gesture's share is 8
  const data::InMemoryWindows uneven = with_gestures(11);
  EXPECT_EQ(SamplingPool(uneven, config).size(), 8u + 3u * 3u + 3u * 3u) << "rounded: 8 / 3 -> 3";
  config.balance_exact = true;
  const std::vector<int64_t> exact = SamplingPool(uneven, config);
  ASSERT_EQ(exact.size(), 8u + 8u + 8u);
  const std::vector<int64_t> copies = {3, 2, 3};
  for (int64_t k = 0; k < 3; ++k) {
    EXPECT_EQ(std::count(exact.begin(), exact.end(), 8 + k), copies[size_t(k)]) << "circle " << k;
    EXPECT_EQ(std::count(exact.begin(), exact.end(), 11 + k), copies[size_t(k)]) << "follow " << k;
  }
  EXPECT_EQ(std::count(exact.begin(), exact.end(), 0), 1) << "the largest gesture: once";
  config.balance_gestures = false;
  EXPECT_EQ(SamplingPool(uneven, config).size(), 14u) << "balance_exact alone does nothing";
}

// train.gesture_head_weight: the checkpoint carries the head, and the head learns to name the
// gesture of the synthetic windows (the blob's side)
TEST(ModelTrain, GestureHeadLearnsToNameTheGesture) {
  TrainConfig config = TinyTrain(15);
  config.gesture_head_weight = 0.5;
  auto with_onset = [&](uint64_t seed, int n) {
    const auto src = MakeSyntheticWindows(ShapeOf(config.net), n, seed);
    data::InMemoryWindows out(src.shape());
    for (int64_t i = 0; i < src.size(); ++i) {
      data::Window w;
      src.Get(i, &w);
      w.since_onset_s = 1.0;
      out.Add(std::move(w));
    }
    return out;
  };
  const auto train = with_onset(71, 64), val = with_onset(72, 16);
  const TrainResult r = Train(config, train, val, QuietRun(TempDir("gesture_head")));
  LoadedCheckpoint ck = LoadCheckpoint(r.last_path);
  EXPECT_EQ(ck.net->config().gesture_classes, int(kGestureCount));
  std::vector<int64_t> all(size_t(val.size()));
  std::iota(all.begin(), all.end(), 0);
  const Batch b = AssembleBatch(val, all);
  ck.net->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor logits;
  ck.net->ForwardWithGesture(b, &logits);
  const double accuracy = logits.argmax(1).eq(b.gesture).to(torch::kFloat).mean().item<double>();
  EXPECT_GE(accuracy, 0.9) << "held-out windows named right";
  // the policy's path (the Predictor) reads such a checkpoint like any other
  Predictor predictor(r.last_path);
  data::Window w;
  val.Get(0, &w);
  EXPECT_EQ(predictor.Predict(w).size(), size_t(2 * config.net.l));
}

// train.color_jitter: seeded (the same curve twice) and not a no-op (another curve than without)
TEST(ModelTrain, ColorJitterIsSeededAndChangesTheTraining) {
  TrainConfig config = TinyTrain(3);
  const auto train = MakeSyntheticWindows(ShapeOf(config.net), 32, 81);
  const auto val = MakeSyntheticWindows(ShapeOf(config.net), 8, 82);
  const TrainResult plain = Train(config, train, val, QuietRun(TempDir("jitter_off")));
  config.color_jitter = 0.3;
  const TrainResult a = Train(config, train, val, QuietRun(TempDir("jitter_a")));
  const TrainResult b = Train(config, train, val, QuietRun(TempDir("jitter_b")));
  ASSERT_EQ(a.history.size(), 3u);
  for (size_t e = 0; e < 3; ++e) EXPECT_EQ(a.history[e].train_l2, b.history[e].train_l2);
  EXPECT_NE(a.history[0].train_l2, plain.history[0].train_l2);
  config.color_jitter = 1.0;
  EXPECT_NE(ErrorOf([&] { config.Validate(); }).find("color_jitter must be in [0, 1)"),
            std::string::npos);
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

}  // namespace
}  // namespace g2p::model
