// Output guards (g2p/core/output_guard.h): the lock, the overwrite refusal, config diffs, stale
// temporary files.
#include "g2p/core/output_guard.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p_test_support.h"

namespace g2p {
namespace {
namespace fs = std::filesystem;
using test_support::ErrorOf;

std::string TempDir(const std::string& name) { return test_support::FreshTempDir("output_guard", name); }

TEST(OutputLock, SecondWriterIsToldThePidAndTheLockGoesWithTheFirst) {
  const std::string out = TempDir("lock") + "/demos.h5";
  {
    OutputLock lock(out, OutputKind::kFile);
    EXPECT_EQ(lock.lock_path(), out + ".lock");
    EXPECT_EQ(ReadFile(out + ".lock"), std::to_string(::getpid()) + "\n");
    // another open of the lock file conflicts even in this process; a forked child is a real
    // second process
    EXPECT_NE(ErrorOf([&] { OutputLock again(out, OutputKind::kFile); })
                  .find(out + " is in use by PID " + std::to_string(::getpid())),
              std::string::npos);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      const std::string e = ErrorOf([&] { OutputLock other(out, OutputKind::kFile); });
      ::_exit(e.find("in use by PID") != std::string::npos ? 0 : 1);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  EXPECT_FALSE(fs::exists(out + ".lock"));
  OutputLock after(out, OutputKind::kFile);  // free again
}

TEST(OutputLock, FolderLockLivesInsideAndAStaleLockFileIsTakenOver) {
  const std::string dir = TempDir("folder") + "/run/";
  EXPECT_EQ(LockPathFor(dir, OutputKind::kFolder), dir.substr(0, dir.size() - 1) + "/.lock");
  fs::create_directories(dir);
  WriteFileAtomic(dir + ".lock", "999999\n");  // left by a killed run: nobody holds it
  {
    OutputLock lock(dir, OutputKind::kFolder);
    EXPECT_EQ(ReadFile(dir + ".lock"), std::to_string(::getpid()) + "\n");
  }
  EXPECT_FALSE(fs::exists(dir + ".lock"));
  EXPECT_NE(ErrorOf([] { OutputLock bad("/proc/no/such/out", OutputKind::kFile); })
                .find("/proc/no/such"),
            std::string::npos);
}

TEST(OutputGuard, RefuseOverwriteNamesThePathAndTheFlag) {
  EXPECT_EQ(ErrorOf([] { RefuseOverwrite("a.h5", false, false, "a dataset"); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { RefuseOverwrite("a.h5", true, true, "a dataset"); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { RefuseOverwrite("a.h5", true, false, "a dataset", ", --resume to go on"); }),
            "a.h5 already holds a dataset; pass --overwrite to replace it, --resume to go on, or "
            "choose another --out");
}

TEST(OutputGuard, ConfigDiffNamesTheDottedKeysWithBothValues) {
  const auto a = nlohmann::ordered_json::parse(
      R"({"collect": {"counts": {"left": 40, "right": 40}, "seed": 1}, "sim": {"dt": 0.1},
          "net": {"channels": [8, 16]}, "old": 1})");
  const auto b = nlohmann::ordered_json::parse(
      R"({"collect": {"counts": {"left": 1, "right": 40}, "seed": 1}, "sim": {"dt": 0.1},
          "net": {"channels": [8, 32]}, "new": true})");
  EXPECT_EQ(ConfigDiff(a, a), std::vector<std::string>{});
  EXPECT_EQ(ConfigDiff(a, b),
            (std::vector<std::string>{"collect.counts.left", "net.channels", "old", "new"}));
  EXPECT_EQ(DescribeConfigDiff(a, b, 2),
            "collect.counts.left: 40 -> 1, net.channels: [8,16] -> [8,32] and 2 more");
  EXPECT_EQ(DescribeConfigDiff(a, b).find("old: 1 -> (absent), new: (absent) -> true") !=
                std::string::npos,
            true);
  EXPECT_EQ(DescribeConfigDiff(a, a), "");
  EXPECT_EQ(ConfigDiff(nlohmann::ordered_json(1), nlohmann::ordered_json(2)),
            std::vector<std::string>{"(the whole config)"});
}

TEST(OutputGuard, StaleTemporariesOfDeadWritersAreRemoved) {
  const std::string dir = TempDir("temps");
  // a child that exits at once: its PID names no process afterwards
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string stale = dir + "/demos.h5.tmp-" + std::to_string(dead);
  const std::string mine = TempPathFor(dir + "/demos.h5");
  const std::string other = dir + "/other.h5.tmp-" + std::to_string(dead);
  const std::string plain = dir + "/demos.h5";
  for (const auto& f : {stale, mine, other, plain}) std::ofstream(f) << "x";
  EXPECT_EQ(RemoveStaleTemps(dir, "demos.h5"), 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(mine));   // this process still writes it
  EXPECT_TRUE(fs::exists(other));  // another output's
  EXPECT_TRUE(fs::exists(plain));
  EXPECT_EQ(RemoveStaleTemps(dir), 1);
  EXPECT_EQ(RemoveStaleTemps(dir + "/missing"), 0);
}

}  // namespace
}  // namespace g2p
