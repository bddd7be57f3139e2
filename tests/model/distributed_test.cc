// Data-parallel training with real c10d processes on loopback: scripts/train_ranks.sh starts the
// ranks of `gesture2path train`; the result is compared with one process.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "g2p/core/fileio.h"
#include "g2p/model/distributed.h"
#include "g2p/model/net.h"
#include "g2p/model/train.h"
#include "g2p_test_support.h"

namespace g2p::model {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) { return test_support::FreshTempDir("ddp_test", name); }

std::string Cli() {
  const char* cli = std::getenv("G2P_CLI");
  return cli ? cli : "";
}

// a TCP port nobody listens on (bound, then released); `hold` keeps it bound
int FreePort(int* hold = nullptr) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
    return -1;
  if (hold) {
    ::listen(fd, 1);
    *hold = fd;
  } else {
    ::close(fd);
  }
  return ntohs(a.sin_port);
}

// the flags of `train` on synthetic windows of a tiny net: batch 8, one thread per rank
std::string TrainFlags(const std::string& out, int epochs, int windows = 32) {
  return fmt::format(
      " --synthetic {} --set epochs={} --set net.k=2 --set net.l=3"
      " --set net.image_size=16 --set net.grid_size=16 --set net.rgb_channels=[8,16]"
      " --set net.grid_channels=[4,8] --set threads=1 --set batch_size=8 --out {}",
      windows, epochs, out);
}

// `gesture2path train FLAGS` in one process
std::string Train(const std::string& out, int epochs, int windows = 32) {
  return Cli() + " --log-level warn train" + TrainFlags(out, epochs, windows);
}

// the same on n ranks through scripts/train_ranks.sh
std::string TrainRanks(int n, const std::string& logs, const std::string& out, int epochs) {
  return fmt::format("G2P_CLI={} {}/scripts/train_ranks.sh {} {} --{}", Cli(), G2P_SOURCE_DIR, n,
                     logs, TrainFlags(out, epochs));
}

int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

// the largest absolute difference between the parameters of two checkpoints
double MaxParameterDifference(const std::string& a, const std::string& b) {
  const auto x = LoadCheckpoint(a).net->named_parameters();
  const auto y = LoadCheckpoint(b).net->named_parameters();
  double worst = 0;
  for (const auto& p : x) worst = std::max(worst, (p.value() - y[p.key()]).abs().max().item<double>());
  return worst;
}

// 2 ranks with 4 windows each per step = 1 rank with batch 8: the same parameters after 8 steps
// (within float rounding of the split batch sums and the all-reduce), only rank 0 writes
TEST(DataParallel, TwoRanksEqualOneRankWithTheWholeBatch) {
  ASSERT_FALSE(Cli().empty());
  const std::string dir = TempDir("equal");
  ASSERT_EQ(Shell(Train(dir + "/one", 2) + " 2>" + dir + "/one.log"), 0);
  ASSERT_EQ(Shell(TrainRanks(2, dir + "/logs", dir + "/two", 2) + " >" + dir + "/two.log 2>&1"), 0)
      << ReadFile(dir + "/two.log");
  EXPECT_TRUE(fs::exists(dir + "/logs/rank1.log"));
  const auto one_rows = ReadMetricsCsv(dir + "/one/metrics.csv");
  const auto two_rows = ReadMetricsCsv(dir + "/two/metrics.csv");
  ASSERT_EQ(two_rows.size(), 2u);
  for (size_t e = 0; e < 2; ++e) {
    EXPECT_NEAR(two_rows[e].train_l2, one_rows[e].train_l2, 1e-6 * one_rows[e].train_l2);
    EXPECT_NEAR(two_rows[e].val_l2, one_rows[e].val_l2, 1e-6 * one_rows[e].val_l2);
  }
  const double diff = MaxParameterDifference(dir + "/one/last.pt", dir + "/two/last.pt");
  EXPECT_LT(diff, 1e-5) << "largest parameter difference " << diff;
  EXPECT_EQ(ReadCheckpointInfo(dir + "/two/best.pt").epoch, two_rows[1].val_l2 < two_rows[0].val_l2 ? 2 : 1);
  // --resume continues the whole job from rank 0's last.pt (rank 1 receives it)
  ASSERT_EQ(Shell(TrainRanks(2, dir + "/logs", dir + "/two", 3) + " --resume >" + dir +
                  "/resume.log 2>&1"),
            0)
      << ReadFile(dir + "/resume.log");
  EXPECT_EQ(ReadMetricsCsv(dir + "/two/metrics.csv").size(), 3u);
  ASSERT_EQ(Shell(Train(dir + "/one", 3) + " --resume 2>>" + dir + "/one.log"), 0);
  EXPECT_LT(MaxParameterDifference(dir + "/one/last.pt", dir + "/two/last.pt"), 1e-5);
}

// a rank that never comes: rank 0 fails with a message within the timeout, not a hang
TEST(DataParallel, MissingRankTimesOut) {
  ASSERT_FALSE(Cli().empty());
  const std::string dir = TempDir("missing");
  const auto t0 = std::chrono::steady_clock::now();
  const int status = Shell(fmt::format("MASTER_ADDR=127.0.0.1 MASTER_PORT={} WORLD_SIZE=2 RANK=0 {} "
                                     "--dist-timeout 2 2>{}/err.log",
                                     FreePort(), Train(dir + "/run", 1), dir));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(status, 1);
  EXPECT_LT(s, 30);
  const std::string err = ReadFile(dir + "/err.log");
  EXPECT_NE(err.find("did not all connect"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir + "/run/last.pt"));
}

// a rank that dies in the middle of training: the survivor stops with an error naming the
// collective, and rank 0's last complete checkpoint stays for --resume. Rank 1 is SIGKILLed once
// rank 0 has written its first last.pt (so the job is surely under way, however loaded the host).
TEST(DataParallel, RankThatDiesStopsTheOthers) {
  ASSERT_FALSE(Cli().empty());
  const std::string dir = TempDir("dies");
  const int port = FreePort();
  const std::string env = fmt::format("MASTER_ADDR=127.0.0.1 MASTER_PORT={} WORLD_SIZE=2 ", port);
  Shell(env + "RANK=1 " + Train(dir + "/r1", 100000, 64) + " >/dev/null 2>&1 & echo $! > " + dir +
        "/r1.pid");
  Shell("(" + env + "RANK=0 " + Train(dir + "/run", 100000, 64) + " --dist-timeout 20 2>" + dir +
        "/err.log; echo $? > " + dir + "/r0.status) &");
  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  while (!fs::exists(dir + "/run/last.pt") && Clock::now() - started < std::chrono::seconds(180))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(fs::exists(dir + "/run/last.pt")) << ReadFile(dir + "/err.log");
  const auto killed = Clock::now();
  Shell("kill -9 $(cat " + dir + "/r1.pid)");
  while (!fs::exists(dir + "/r0.status") && Clock::now() - killed < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const double s = std::chrono::duration<double>(Clock::now() - killed).count();
  ASSERT_TRUE(fs::exists(dir + "/r0.status")) << "rank 0 still running " << s << " s after";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the status line is complete
  EXPECT_EQ(ReadFile(dir + "/r0.status"), "1\n");
  EXPECT_LT(s, 40);
  const std::string err = ReadFile(dir + "/err.log");
  EXPECT_NE(err.find("rank 0 of 2"), std::string::npos) << err;
  EXPECT_NE(err.find("failed"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(dir + "/run/last.pt"));
}

TEST(DataParallel, PortInUseIsAClearError) {
  ASSERT_FALSE(Cli().empty());
  const std::string dir = TempDir("port");
  int held = -1;
  const int port = FreePort(&held);
  const int status = Shell(fmt::format("MASTER_ADDR=127.0.0.1 MASTER_PORT={} WORLD_SIZE=2 RANK=0 {} "
                                     "--dist-timeout 2 2>{}/err.log",
                                     port, Train(dir + "/run", 1), dir));
  ::close(held);
  EXPECT_EQ(status, 1);
  const std::string err = ReadFile(dir + "/err.log");
  EXPECT_NE(err.find("already in use"), std::string::npos) << err;
}

TEST(DataParallel, EnvironmentIsChecked) {
  ::unsetenv("WORLD_SIZE");
  EXPECT_FALSE(DistributedFromEnv().has_value());
  ::setenv("WORLD_SIZE", "2", 1);
  ::setenv("RANK", "2", 1);
  ::setenv("MASTER_ADDR", "127.0.0.1", 1);
  ::setenv("MASTER_PORT", "29500", 1);
  EXPECT_NE(test_support::ErrorOf([] { DistributedFromEnv(); }).find("RANK='2'"),
            std::string::npos);
  ::setenv("RANK", "1", 1);
  ::unsetenv("MASTER_PORT");
  EXPECT_NE(test_support::ErrorOf([] { DistributedFromEnv(); }).find("MASTER_PORT is not"),
            std::string::npos);
  ::setenv("MASTER_PORT", "29500", 1);
  const auto c = DistributedFromEnv(7);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->rank, 1);
  EXPECT_EQ(c->world_size, 2);
  EXPECT_EQ(c->timeout_s, 7);
  for (const char* v : {"WORLD_SIZE", "RANK", "MASTER_ADDR", "MASTER_PORT"}) ::unsetenv(v);
}

}  // namespace
}  // namespace g2p::model
