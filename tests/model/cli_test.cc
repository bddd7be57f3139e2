// The model commands of the CLI (train --synthetic, bench).
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/output_guard.h"
#include "g2p/model/augment.h"
#include "g2p/model/net.h"
#include "g2p/model/predictor.h"
#include "g2p/model/score.h"
#include "g2p/model/synthetic.h"
#include "g2p/model/train.h"
#include "model_test_support.h"

namespace g2p::model {
namespace {

// Ctrl-C during `train`: the finished epochs are kept in last.pt, the exit status is 130 (as a
// shell reports SIGINT), and --resume goes on from there
TEST(ModelCli, CtrlCKeepsTheEpochsAndExitsWith130) {
  const char* cli = std::getenv("G2P_CLI");
  ASSERT_NE(cli, nullptr);
  const std::string dir = TempDir("cli_sigint");
  const std::vector<std::string> args = {
      cli, "--log-level", "warn", "train", "--synthetic", "16", "--out", dir,
      "--set", "epochs=100000", "--set", "net.k=2", "--set", "net.l=3",
      "--set", "net.image_size=16", "--set", "net.grid_size=16", "--set",
      "net.rgb_channels=[8,16]", "--set", "net.grid_channels=[4,8]", "--set", "threads=1"};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  // wait until an epoch is done (metrics.csv has a row), at most 120 s
  const std::string csv = dir + "/metrics.csv";
  for (int i = 0; i < 1200; ++i) {
    if (std::filesystem::exists(csv) && ReadMetricsCsv(csv).size() >= 1) break;
    usleep(100 * 1000);
  }
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed instead of stopping cleanly";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const size_t done = ReadMetricsCsv(csv).size();
  EXPECT_GE(done, 1u);
  EXPECT_LT(done, 100000u);
  EXPECT_TRUE(std::filesystem::exists(dir + "/last.pt"));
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
  // the finished run is not written over (exit 1); --overwrite with --resume is a flag error (2)
  const std::string csv = ReadFile(dir + "/metrics.csv");
  EXPECT_EQ(WEXITSTATUS(std::system((train_cmd + " >/dev/null").c_str())), 1);
  EXPECT_EQ(WEXITSTATUS(std::system((train_cmd + " --resume --overwrite >/dev/null").c_str())), 2);
  EXPECT_EQ(ReadFile(dir + "/metrics.csv"), csv);
  {
    // a second writer of the run folder is told who holds it
    const OutputLock lock(dir, OutputKind::kFolder);
    const std::string log = dir + "/../cli_lock.log";
    EXPECT_EQ(WEXITSTATUS(std::system((train_cmd + " --resume >" + log + " 2>&1").c_str())), 1);
    EXPECT_NE(ReadFile(log).find(dir + " is in use by PID " + std::to_string(::getpid())),
              std::string::npos)
        << ReadFile(log);
  }
  {
    // --resume on other data is refused, naming what differs (the run's data.json)
    std::string other = train_cmd;
    other.replace(other.find("--synthetic 16"), 14, "--synthetic 24");
    const std::string log = dir + "/../cli_data.log";
    EXPECT_EQ(WEXITSTATUS(std::system((other + " --resume >" + log + " 2>&1").c_str())), 1);
    EXPECT_NE(ReadFile(log).find("was trained on other data (synthetic: 16 -> 24"),
              std::string::npos)
        << ReadFile(log);
    EXPECT_EQ(ReadFile(dir + "/metrics.csv"), csv);
  }
  EXPECT_EQ(std::system((train_cmd + " --overwrite >/dev/null").c_str()), 0);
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
