// The `gesture2path sim` and `bench sim` commands end to end.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string out;
};

CliRun Cli(const std::string& args) {
  const char* cli = std::getenv("G2P_CLI");
  if (!cli) return {-1, "G2P_CLI not set"};
  std::string out;
  FILE* p = popen((std::string(cli) + " " + args + " 2>&1").c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), p)) out.append(buf, n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

TEST(SimCli, WritesFramesGridsContactSheetAndTopDown) {
  const fs::path dir = fs::path(G2P_BINARY_DIR) / "sim_cli_test_out";
  fs::remove_all(dir);
  const CliRun r = Cli("sim --scenario left --participant 3 --steps 30 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir / "frames" / "cam_0000.png"));
  EXPECT_TRUE(fs::exists(dir / "frames" / "cam_0030.png"));
  EXPECT_TRUE(fs::exists(dir / "frames" / "occ_0030.png"));
  EXPECT_TRUE(fs::exists(dir / "gesture_sheet.png"));
  EXPECT_TRUE(fs::exists(dir / "top_down.png"));
  EXPECT_TRUE(fs::exists(dir / "sim.yaml"));
  EXPECT_GT(fs::file_size(dir / "top_down.png"), 5000u);
}

// --pool-sheet: the picture of a pool's people and the table of their drawn styles
TEST(SimCli, PoolSheetWritesThePictureAndTheTable) {
  const fs::path dir = fs::path(G2P_BINARY_DIR) / "sim_cli_pool_sheet";
  fs::remove_all(dir);
  const CliRun r = Cli("sim --pool-sheet 3 --pool hard --scenario circle --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir / "pool_sheet.png"));
  std::FILE* f = std::fopen((dir / "pool_sheet.csv").c_str(), "r");
  ASSERT_NE(f, nullptr);
  int lines = 0, hard_rows = 0;
  char buf[1024];
  while (std::fgets(buf, sizeof(buf), f)) {
    ++lines;
    hard_rows += std::string(buf).rfind("hard,", 0) == 0 ? 1 : 0;
  }
  std::fclose(f);
  EXPECT_EQ(lines, 4);  // the header and participants 0, 1, 2
  EXPECT_EQ(hard_rows, 3);
  EXPECT_THAT(r.out, ::testing::HasSubstr("pool_sheet.csv"));
}

TEST(SimCli, BadInputIsOneClearLine) {
  CliRun r = Cli("sim --scenario wave --out /tmp/g2p_sim_never");
  EXPECT_NE(r.code, 0);
  EXPECT_THAT(r.out, ::testing::HasSubstr("unknown gesture 'wave'"));
  r = Cli("sim --scenario left --out /tmp/g2p_sim_never --set sim.room.width=-2");
  EXPECT_NE(r.code, 0);
  EXPECT_THAT(r.out, ::testing::HasSubstr("sim.room"));
}

TEST(SimCli, BenchPrintsJson) {
  const CliRun r = Cli("bench sim --json --steps 20 --resolutions 64");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* key : {"\"resolution\": 64", "step_ms_p50", "render_ms_p50", "lidar_ms_p50",
                          "step_ms_p99"})
    EXPECT_THAT(r.out, ::testing::HasSubstr(key));
}

}  // namespace
