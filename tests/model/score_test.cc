// Scoring by time since the gesture onset (g2p/model/score.h).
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
