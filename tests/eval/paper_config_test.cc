// configs/paper.yaml is the paper's experiment and nothing else: every value the paper states is
// asserted here (section numbers of the paper in the messages), so a project tweak cannot creep
// back in. configs/tuned.yaml on top of it gives the project's additions, and an overlay with an
// unknown key fails with its own file, line and key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "g2p/core/config.h"
#include "g2p/core/fileio.h"
#include "g2p/eval/policies.h"
#include "g2p/eval/project_config.h"
#include "g2p_test_support.h"

namespace g2p::eval {
namespace {

using test_support::ErrorOf;

std::string Config(const std::string& name) {
  return std::string(G2P_SOURCE_DIR) + "/configs/" + name;
}

TEST(PaperConfig, IsThePaperAndNothingElse) {
  const auto c = LoadConfig<ProjectConfig>(std::vector<std::string>{Config("paper.yaml")});
  // III-A: 256x256 camera frames and occupancy grids, 64-d embeddings
  EXPECT_EQ(c.sim.camera.resolution, 256) << "III-A: 256x256 RGB";
  EXPECT_EQ(c.sim.occupancy.size, 256) << "III-A: 256x256 occupancy";
  EXPECT_EQ(c.train.net.embed_dim, 64) << "III-A: 64-d embeddings";
  // IV-B: 277 trajectories (40 follow, 30 circle, 207 left and right), 90/10 by trajectory
  EXPECT_EQ(c.collect.counts[Gesture::kFollow], 40) << "IV-B";
  EXPECT_EQ(c.collect.counts[Gesture::kCircle], 30) << "IV-B";
  EXPECT_EQ(c.collect.counts[Gesture::kLeft] + c.collect.counts[Gesture::kRight], 207) << "IV-B";
  EXPECT_EQ(c.collect.counts[Gesture::kNone], 0) << "IV-B: no non-gesture demonstrations";
  EXPECT_DOUBLE_EQ(c.collect.valid_fraction, 0.1) << "IV-B: 90/10 split";
  EXPECT_EQ(c.collect.actuation_noise[0], 0.0) << "no injected (DART) noise";
  EXPECT_EQ(c.collect.actuation_noise[1], 0.0) << "no injected (DART) noise";
  // IV-B: k = l = 10, ~120 epochs, Adam with an l2 loss, best validation checkpoint; every
  // subsequence sampled once, no augmentation, no schedule
  EXPECT_EQ(c.train.net.k, 10) << "IV-B: k = 10";
  EXPECT_EQ(c.train.net.l, 10) << "IV-B: l = 10";
  EXPECT_EQ(c.train.epochs, 120) << "IV-B: ~120 epochs";
  EXPECT_EQ(c.train.batches_per_epoch, 0) << "every window once per epoch";
  EXPECT_EQ(c.train.gesture_weight, 1) << "every window sampled once";
  EXPECT_FALSE(c.train.mirror) << "no mirror augmentation";
  EXPECT_FALSE(c.train.balance_gestures) << "no gesture balancing";
  EXPECT_FALSE(c.train.pad_end) << "only subsequences inside a demonstration";
  EXPECT_EQ(c.train.lr_final_fraction, 1.0) << "a constant learning rate";
  EXPECT_EQ(c.train.val_max_windows, 0) << "the whole validation set selects the checkpoint";
  EXPECT_FALSE(c.train.net.blind);
  EXPECT_EQ(c.study.checkpoint, "best.pt") << "IV-B: lowest validation l2";
  // III-A-2: the network every k steps, the target p_n + sum delta
  EXPECT_TRUE(c.policy.g2p.period == 0 || c.policy.g2p.period == c.train.net.k)
      << "III-A-2: a prediction every k steps";
  EXPECT_EQ(c.policy.g2p.lead_steps, 0.0) << "III-A-2: p_t = p_n + sum delta";
  EXPECT_EQ(c.policy.g2p.speed_cap_factor, 0.0) << "no speed cap";
  // IV-C: 12 participants; Gesture2Path 10 trials per gesture, MPC 10/10/5/5; three policies
  EXPECT_EQ(c.study.participants, 12) << "IV-C";
  EXPECT_EQ(c.study.g2p_trials[Gesture::kCircle], 10);
  EXPECT_EQ(c.study.g2p_trials[Gesture::kFollow], 10);
  EXPECT_EQ(c.study.g2p_trials[Gesture::kLeft], 10);
  EXPECT_EQ(c.study.g2p_trials[Gesture::kRight], 10);
  EXPECT_EQ(c.study.mpc_trials[Gesture::kCircle], 10);
  EXPECT_EQ(c.study.mpc_trials[Gesture::kFollow], 10);
  EXPECT_EQ(c.study.mpc_trials[Gesture::kLeft], 5);
  EXPECT_EQ(c.study.mpc_trials[Gesture::kRight], 5);
  EXPECT_FALSE(c.study.multi) << "the paper's three policies";
  // the baseline is the same MPC with the same limits, cruising at the demonstrators' speed
  EXPECT_DOUBLE_EQ(BaselineCruise(c),
                   0.5 * (c.expert.speed_mps[0] + c.expert.speed_mps[1]));
  // and it is not the demo's tuned config
  EXPECT_NE(c.expert.reaction_delay_s[0], 0.8) << "the tuned operator delay crept in";
}

TEST(PaperConfig, TunedIsAnOverlay) {
  const auto paper = LoadConfig<ProjectConfig>(std::vector<std::string>{Config("paper.yaml")});
  const auto tuned = LoadConfig<ProjectConfig>(
      std::vector<std::string>{Config("paper.yaml"), Config("tuned.yaml")});
  // the overlay's additions
  EXPECT_EQ(tuned.policy.g2p.period, 1);
  EXPECT_EQ(tuned.policy.g2p.lead_steps, 4.0);
  EXPECT_EQ(tuned.policy.g2p.speed_cap_factor, 1.0);
  EXPECT_TRUE(tuned.policy.g2p.plain_until_latched);
  EXPECT_FALSE(paper.policy.g2p.plain_until_latched);
  EXPECT_EQ(tuned.train.gesture_weight, 8);
  EXPECT_TRUE(tuned.train.mirror);
  EXPECT_EQ(tuned.study.checkpoint, "last.pt");
  EXPECT_EQ(tuned.collect.actuation_noise[1], 0.5);
  // and the base's sizes and counts untouched by it
  EXPECT_EQ(tuned.sim.camera.resolution, paper.sim.camera.resolution);
  EXPECT_EQ(tuned.collect.counts[Gesture::kFollow], paper.collect.counts[Gesture::kFollow]);
  EXPECT_EQ(tuned.train.epochs, paper.train.epochs);
  EXPECT_EQ(tuned.study.mpc_trials[Gesture::kLeft], paper.study.mpc_trials[Gesture::kLeft]);
  // --set still wins over every file
  const auto set = LoadConfig<ProjectConfig>(
      std::vector<std::string>{Config("paper.yaml"), Config("tuned.yaml")},
      {"policy.g2p.lead_steps=2"});
  EXPECT_EQ(set.policy.g2p.lead_steps, 2.0);
}

TEST(PaperConfig, OverlayWithAnUnknownKeyNamesItsFileAndLine) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("g2p_paper_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string bad = (dir / "bad.yaml").string();
  WriteFileAtomic(bad, "policy:\n  g2p:\n    lead_steps: 2\n    leed: 3\n");
  const std::string e = ErrorOf([&] {
    LoadConfig<ProjectConfig>(std::vector<std::string>{Config("paper.yaml"), bad});
  });
  EXPECT_NE(e.find(bad + ":4"), std::string::npos) << e;
  EXPECT_NE(e.find("policy.g2p.leed"), std::string::npos) << e;
  // a bad value in the overlay is blamed on the overlay, one in the base on the base
  WriteFileAtomic(bad, "train:\n  epochs: many\n");
  const std::string e2 = ErrorOf([&] {
    LoadConfig<ProjectConfig>(std::vector<std::string>{Config("paper.yaml"), bad});
  });
  EXPECT_NE(e2.find(bad + ":2"), std::string::npos) << e2;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace g2p::eval
