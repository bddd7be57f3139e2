// The network (g2p/model/net.h): shapes, input checks, normalization, the blind ablation.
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

// NetConfig::Validate bounds the network by ParameterEstimate, computed without building it: it
// may round up (the stem and tau layers) but never under-counts
TEST(ModelNet, ParameterEstimateBoundsTheRealCount) {
  NetConfig with_inputs = TinyNet(3, 4, 16, 16);
  with_inputs.inputs = {"odometry"};
  with_inputs.input_dim = 2;
  NetConfig paper;
  paper.image_size = paper.grid_size = 256;
  for (const NetConfig& c : {TinyNet(2, 3, 16, 16), with_inputs, NetConfig{}, paper}) {
    const int64_t real = Gesture2PathNet(c)->ParameterCount();
    EXPECT_GE(c.ParameterEstimate(), real);
    EXPECT_LE(c.ParameterEstimate(), real + real / 20 + 1000) << "within 5 %";
  }
}

// the input branch exists only with inputs: a net without them has the paper's parameters only
TEST(ModelNet, InputBranchOnlyWithInputs) {
  Gesture2PathNet plain(TinyNet());
  for (const auto& item : plain->named_parameters())
    EXPECT_EQ(item.key().find("input"), std::string::npos) << item.key();
  NetConfig c = TinyNet();
  c.inputs = {"odometry"};
  c.input_dim = 2;
  Gesture2PathNet net(c);
  EXPECT_EQ(net->ParameterCount() - plain->ParameterCount(), int64_t(c.k) * 2 * c.embed_dim + c.embed_dim);
  const auto rgb = torch::zeros({3, c.k, 16, 16, 3}, torch::kUInt8);
  const auto grid = torch::zeros({3, c.k, 16, 16}, torch::kInt8);
  const auto tau = torch::zeros({3, 2});
  torch::NoGradGuard no_grad;
  const auto a = net->forward(rgb, grid, tau, torch::zeros({3, c.k, 2}));
  const auto b = net->forward(rgb, grid, tau, torch::ones({3, c.k, 2}));
  EXPECT_EQ(a.size(0), 3);
  EXPECT_FALSE(torch::equal(a, b)) << "the inputs change the output";
  EXPECT_NE(ErrorOf([&] { net->forward(rgb, grid, tau); }).find("inputs must be float (B, 2, 2)"),
            std::string::npos);
  EXPECT_THROW(net->forward(rgb, grid, tau, torch::zeros({3, c.k, 3})), Error);
  c.input_dim = 0;
  EXPECT_NE(ErrorOf([&] { Gesture2PathNet bad(c); }).find("input_dim is 0"), std::string::npos);
}

// the auxiliary gesture head (train.gesture_head_weight): registered last, so the deltas of a net
// with it are those of the same seed's net without it; ForwardWithGesture adds its logits
TEST(ModelNet, GestureHeadAddsLogitsAndLeavesTheDeltasAlone) {
  NetConfig c = TinyNet();
  torch::manual_seed(3);
  Gesture2PathNet plain(c);
  c.gesture_classes = 5;
  torch::manual_seed(3);
  Gesture2PathNet headed(c);
  EXPECT_EQ(headed->ParameterCount() - plain->ParameterCount(), int64_t(c.hidden + 1) * 5);
  EXPECT_GE(c.ParameterEstimate(), headed->ParameterCount());
  Batch b;
  b.rgb = torch::randint(0, 256, {3, c.k, 16, 16, 3}).to(torch::kUInt8);
  b.grid = torch::zeros({3, c.k, 16, 16}, torch::kInt8);
  b.tau = torch::randn({3, 2});
  torch::NoGradGuard no_grad;
  torch::Tensor logits;
  const auto with = headed->ForwardWithGesture(b, &logits);
  EXPECT_TRUE(torch::equal(with, plain->forward(b.rgb, b.grid, b.tau)));
  EXPECT_TRUE(torch::equal(with, headed->forward(b.rgb, b.grid, b.tau)));
  ASSERT_TRUE(logits.defined());
  EXPECT_EQ(logits.sizes(), (std::vector<int64_t>{3, 5}));
  EXPECT_NE(ErrorOf([&] { plain->ForwardWithGesture(b, &logits); }).find("no gesture head"),
            std::string::npos);
  c.gesture_classes = 65;
  EXPECT_NE(ErrorOf([&] { c.Validate(); }).find("gesture_classes"), std::string::npos);
}

// answer heads: one set of deltas per class; forward() gives the set the gesture head names,
// ForwardWithGesture each window's own label's set (none's for -1), ForwardAnswers all of them
TEST(ModelNet, AnswerHeadsGiveOneSetPerGestureAndTheNamedOneForward) {
  NetConfig c = TinyNet();
  c.gesture_classes = 5;
  c.answer_heads = true;
  torch::manual_seed(4);
  Gesture2PathNet net(c);
  EXPECT_GE(c.ParameterEstimate(), net->ParameterCount());
  EXPECT_EQ(net->fc3->weight.size(0), 5 * c.l * 2);
  Batch b;
  b.rgb = torch::randint(0, 256, {4, c.k, 16, 16, 3}).to(torch::kUInt8);
  b.grid = torch::zeros({4, c.k, 16, 16}, torch::kInt8);
  b.tau = torch::randn({4, 2}) * 3;
  b.gesture = torch::tensor({3, 1, -1, 4}, torch::kInt64);
  torch::NoGradGuard no_grad;
  torch::Tensor logits, logits2;
  const auto labelled = net->ForwardWithGesture(b, &logits);
  const auto all = net->ForwardAnswers(net->NormalizeRgb(b.rgb), net->NormalizeGrid(b.grid), b.tau,
                                       {}, &logits2);
  ASSERT_EQ(all.sizes(), (std::vector<int64_t>{4, 5, c.l, 2}));
  EXPECT_TRUE(torch::allclose(logits, logits2));
  const auto named = net->forward(b.rgb, b.grid, b.tau);
  const auto argmax = logits.argmax(1);
  const int64_t label[4] = {3, 1, 0, 4};
  for (int64_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(torch::allclose(labelled[i], all[i][label[i]])) << "window " << i;
    EXPECT_TRUE(torch::allclose(named[i], all[i][argmax[i].item<int64_t>()])) << "window " << i;
  }
  EXPECT_FALSE(torch::allclose(all[0][0], all[0][1])) << "the heads differ";
  // each head fits only its own windows: a step on label 3 leaves head 1's outputs alone
  NetConfig one = c;
  Gesture2PathNet trained(one);
  torch::Tensor before_logits;
  const auto before = trained->ForwardAnswers(trained->NormalizeRgb(b.rgb),
                                              trained->NormalizeGrid(b.grid), b.tau, {},
                                              &before_logits);
  {
    torch::AutoGradMode grad(true);
    Batch only = b;
    only.gesture = torch::full({4}, 3, torch::kInt64);
    torch::Tensor l;
    const auto d = trained->ForwardWithGesture(only, &l);
    d.pow(2).sum().backward();
    const auto g = trained->fc3->weight.grad().view({5, c.l * 2, -1});
    EXPECT_GT(g[3].abs().sum().item<double>(), 0);
    EXPECT_EQ(g[1].abs().sum().item<double>(), 0) << "no gradient into another gesture's head";
  }
  // answer heads need a gesture head to choose; without them ForwardAnswers is an error
  NetConfig bad = c;
  bad.gesture_classes = 0;
  EXPECT_NE(ErrorOf([&] { Gesture2PathNet none(bad); }).find("answer_heads needs a gesture head"),
            std::string::npos);
  Gesture2PathNet plain(TinyNet());
  EXPECT_NE(ErrorOf([&] { plain->ForwardAnswers(torch::Tensor(), torch::Tensor(), b.tau, {},
                                                &logits); })
                .find("no answer heads"),
            std::string::npos);
  TrainConfig tc;
  tc.net = c;
  EXPECT_NE(ErrorOf([&] { tc.Validate(); }).find("set train.gesture_head_weight > 0"),
            std::string::npos);
}

// train.gesture_label_s: the head's targets are none again from that many s after the onset on
TEST(ModelNet, ShownLabelsEndAfterTheGestureIsShown) {
  Batch b;
  b.gesture = torch::tensor({1, 3, 0, 4, -1}, torch::kInt64);
  b.since_onset = torch::tensor({0.5f, 4.5f, float(data::kNoOnset), 3.9f, 9.f});
  EXPECT_TRUE(torch::equal(ShownLabels(b, 0), b.gesture)) << "0: the gesture to the end";
  EXPECT_TRUE(torch::equal(ShownLabels(b, 4.0), torch::tensor({1, 0, 0, 4, 0}, torch::kInt64)));
  // train.follow_label_s: follow's targets last longer (its walk), the others' do not
  static_assert(int(Gesture::kFollow) == 2);
  Batch f;
  f.gesture = torch::tensor({2, 2, 2, 3, 1}, torch::kInt64);
  f.since_onset = torch::tensor({3.f, 6.f, 8.5f, 6.f, 6.f});
  EXPECT_TRUE(torch::equal(ShownLabels(f, 4.0), torch::tensor({2, 0, 0, 0, 0}, torch::kInt64)));
  EXPECT_TRUE(
      torch::equal(ShownLabels(f, 4.0, 8.0), torch::tensor({2, 2, 0, 0, 0}, torch::kInt64)));
  // train.gesture_label_ignore_after: no target (-1, ignored by the loss) instead of none, but
  // a none demo's windows stay none
  EXPECT_TRUE(torch::equal(ShownLabels(f, 4.0, 0, true),
                           torch::tensor({2, -1, -1, -1, -1}, torch::kInt64)));
  Batch n;
  n.gesture = torch::tensor({0, 0, 4}, torch::kInt64);
  n.since_onset = torch::tensor({1.f, 6.f, 6.f});
  EXPECT_TRUE(torch::equal(ShownLabels(n, 4.0, 0, true), torch::tensor({0, 0, -1}, torch::kInt64)));
}

// head-only windows (train --head-data): the batch weighs their deltas 0 and the L2 is the mean
// over the others; a batch without one has no weights and the plain mean
TEST(ModelNet, HeadOnlyWindowsHaveNoDeltaLoss) {
  const data::WindowShape shape{1, 2, 4, 4};
  data::InMemoryWindows windows(shape);
  for (int i = 0; i < 3; ++i) {
    data::Window w;
    w.rgb.assign(4 * 4 * 3, uint8_t(i));
    w.occupancy.assign(4 * 4, 0);
    w.deltas.assign(4, float(i));
    w.gesture = "left";
    w.head_only = i == 2;
    windows.Add(w);
  }
  EXPECT_FALSE(AssembleBatch(windows, {0, 1}).delta_weight.defined());
  const Batch b = AssembleBatch(windows, {0, 1, 2});
  ASSERT_TRUE(b.delta_weight.defined());
  EXPECT_TRUE(torch::equal(b.delta_weight, torch::tensor({1.f, 1.f, 0.f})));
  const torch::Tensor zero = torch::zeros({3, 2, 2});
  // per window 4 * i^2: 0, 4, 16; the head-only window's 16 is left out
  EXPECT_FLOAT_EQ(DeltaL2(zero, b.deltas).item<float>(), 20.f / 3);
  EXPECT_FLOAT_EQ(DeltaL2(zero, b.deltas, b.delta_weight).item<float>(), 2.f);
  EXPECT_FLOAT_EQ(DeltaL2(zero, b.deltas, torch::zeros({3})).item<float>(), 0.f);
}

// train.head_data_trains_trunk false: a head-only window's gesture loss reaches the head's own
// layer and no shared layer; true (the default) or a window with deltas reaches both
TEST(ModelNet, HeadOnlyWindowsCanBeKeptOffTheSharedLayers) {
  NetConfig c = TinyNet();
  c.gesture_classes = 5;
  torch::manual_seed(4);
  Gesture2PathNet net(c);
  Batch b;
  b.rgb = torch::randint(0, 256, {2, c.k, 16, 16, 3}).to(torch::kUInt8);
  b.grid = torch::zeros({2, c.k, 16, 16}, torch::kInt8);
  b.tau = torch::randn({2, 2});
  b.gesture = torch::zeros({2}, torch::kInt64);
  // the gradient norms of fc1 (shared) and of the gesture head from the logits alone
  auto grads = [&](const torch::Tensor& weight, bool to_trunk) {
    b.delta_weight = weight;
    net->zero_grad();
    torch::Tensor logits;
    net->ForwardWithGesture(b, &logits, to_trunk);
    logits.pow(2).sum().backward();
    const auto& shared = net->fc1->weight.grad();
    return std::make_pair(shared.defined() ? shared.norm().item<double>() : 0.0,
                          net->gesture_head->weight.grad().norm().item<double>());
  };
  const auto kept_off = grads(torch::zeros({2}), false);
  EXPECT_EQ(kept_off.first, 0.0);
  EXPECT_GT(kept_off.second, 0.0);
  EXPECT_GT(grads(torch::zeros({2}), true).first, 0.0);
  EXPECT_GT(grads(torch::tensor({1.f, 0.f}), false).first, 0.0);
}

// a window's label: its gesture from the onset on, none before it (nothing shown yet)
TEST(ModelNet, GestureLabelsFollowTheOnset) {
  data::Window w;
  w.gesture = "right";
  w.since_onset_s = 0.4;
  EXPECT_EQ(GestureLabel(w), int64_t(Gesture::kRight));
  w.since_onset_s = -0.5;
  EXPECT_EQ(GestureLabel(w), int64_t(Gesture::kNone));
  w.since_onset_s = data::kNoOnset;
  EXPECT_EQ(GestureLabel(w), int64_t(Gesture::kNone));
  w.gesture = "wave";
  w.since_onset_s = 1.0;
  EXPECT_EQ(GestureLabel(w), -1) << "an unknown gesture is ignored by the loss";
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

}  // namespace
}  // namespace g2p::model
