// The network's and the training's config (g2p/model/config.h): validation and patch sizes.
#include "g2p/model/config.h"

#include <gtest/gtest.h>

#include <string>

#include "g2p/core/config.h"
#include "g2p_test_support.h"

namespace g2p::model {
namespace {

using test_support::ErrorOf;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(NetConfigTest, DefaultsValidateAndBadShapesNameTheField) {
  EXPECT_EQ(ErrorOf([] { NetConfig{}.Validate(); }), "<no error>");
  auto error = [](auto edit) {
    NetConfig c;
    edit(c);
    return ErrorOf([&] { c.Validate(); });
  };
  EXPECT_TRUE(
      Contains(error([](NetConfig& c) { c.l = 0; }), "k and l must be in [1, 10000] (got k=10, l=0)"));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.image_size = 30; }),
                       "image_size must be a multiple of 4 in [4, 4096], got 30"));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.grid_size = 2; }), "grid_size"));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.rgb_channels.clear(); }), "need 1 to 8 entries"));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.grid_channels = {8, 0}; }),
                       "grid_channels entries must be in [1, 4096]"));
  EXPECT_TRUE(
      Contains(error([](NetConfig& c) { c.rgb_patch = 3; }), "rgb_patch must be 0 or >= 4"));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.grid_patch = 12; }), "divide grid_size, got 12"));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.pool_size = 0; }), "pool_depth and pool_size"));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.hidden = 0; }), "embed_dim and hidden"));
  // sizes a corrupt checkpoint or a typo could give are refused before anything is allocated
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.image_size = 1 << 20; }), "[4, 4096]"));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.hidden = 65536; }),
                       "the network would have "));
  EXPECT_TRUE(Contains(error([](NetConfig& c) { c.hidden = 65536; }), "GB of weights"));
  NetConfig a, b;
  b.blind = true;
  EXPECT_FALSE(a == b);
}

TEST(NetConfigTest, ResolvedPatchIsTheLargestPowerOfTwoUpToASixteenth) {
  EXPECT_EQ(ResolvedPatch(0, 64), 4);
  EXPECT_EQ(ResolvedPatch(0, 128), 4);
  EXPECT_EQ(ResolvedPatch(0, 256), 8);
  EXPECT_EQ(ResolvedPatch(0, 512), 16);
  EXPECT_EQ(ResolvedPatch(0, 16), 4) << "never below 4";
  EXPECT_EQ(ResolvedPatch(0, 320), 8) << "must divide the size: 320 / 32 = 10";
  EXPECT_EQ(ResolvedPatch(6, 512), 6) << "an explicit patch is kept";
}

TEST(TrainConfigTest, ValidateChecksTheNetAndEveryHyperParameter) {
  EXPECT_EQ(ErrorOf([] { TrainConfig{}.Validate(); }), "<no error>");
  auto error = [](auto edit) {
    TrainConfig c;
    edit(c);
    return ErrorOf([&] { c.Validate(); });
  };
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.net.k = 0; }), "k and l must be in [1, 10000]"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.epochs = 0; }), "epochs must be >= 1, got 0"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.batch_size = -2; }), "batch_size"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.lr = 0; }), "lr must be > 0"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.lr_final_fraction = 1.5; }),
                       "lr_final_fraction must be in (0, 1]"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.threads = 0; }), "threads must be >= 1"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.gesture_phase_s = {3.0, 1.0}; }),
                       "from <= to, got [3, 1]"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.gesture_weight = 0; }), "gesture_weight"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.shuffle_demos = -1; }), "shuffle_demos"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.frame_cache_mb = 1 << 21; }),
                       "frame_cache_mb must be in [0, 1048576]"));
  EXPECT_TRUE(Contains(error([](TrainConfig& c) { c.save_every = -1; }), "save_every"));
}

TEST(TrainConfigTest, ParsesFromYamlAndNamesUnknownKeys) {
  const TrainConfig c = ParseConfigString<TrainConfig>(
      "epochs: 3\nnet:\n  k: 4\n  rgb_channels: [8, 16]\ngesture_phase_s: [0.5, 2]\n");
  EXPECT_EQ(c.epochs, 3);
  EXPECT_EQ(c.net.k, 4);
  EXPECT_EQ(c.net.rgb_channels, (std::vector<int>{8, 16}));
  EXPECT_EQ(c.gesture_phase_s[0], 0.5);
  EXPECT_EQ(c.batch_size, 32) << "unset keys keep their defaults";
  const std::string e = ErrorOf([] { ParseConfigString<TrainConfig>("net:\n  hiden: 3\n"); });
  EXPECT_TRUE(Contains(e, "net.hiden")) << e;
  EXPECT_TRUE(Contains(ErrorOf([] { ParseConfigString<TrainConfig>("net:\n  k: 0\n"); }),
                       "k and l must be in [1, 10000]"));
}

}  // namespace
}  // namespace g2p::model
