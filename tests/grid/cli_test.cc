// Runs the `gesture2path map` subcommands as a user would.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "g2p/core/fileio.h"

namespace {

const std::string kData = std::string(G2P_SOURCE_DIR) + "/tests/grid/data/";

struct CliRun {
  int status = -1;
  std::string output;  // stdout and stderr
};

CliRun RunCli(const std::string& args) {
  const char* cli = std::getenv("G2P_CLI");
  EXPECT_NE(cli, nullptr) << "G2P_CLI is not set";
  CliRun r;
  if (cli == nullptr) return r;
  // under the asan preset: fontconfig (cairo's text) keeps caches at exit; suppress only that
  const std::string command =
      "LSAN_OPTIONS=suppressions=" + kData + "lsan.supp " + std::string(cli) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  EXPECT_NE(pipe, nullptr);
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(GridCli, MapInfoPrintsSizeAndCounts) {
  const CliRun r = RunCli("map info " + kData + "tiny_trinary.yaml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "4 x 3 cells")) << r.output;
  EXPECT_TRUE(Contains(r.output, "0.1 m/cell")) << r.output;
  EXPECT_TRUE(Contains(r.output, "origin:      [-1, 2, 0]")) << r.output;
  EXPECT_TRUE(Contains(r.output, "free:        3 ")) << r.output;
  EXPECT_TRUE(Contains(r.output, "occupied:    3 ")) << r.output;
  EXPECT_TRUE(Contains(r.output, "unknown:     6 ")) << r.output;
}

TEST(GridCli, MapInfoFailsWithTheFileName) {
  const CliRun r = RunCli("map info " + kData + "no_such_map.yaml");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(Contains(r.output, "no_such_map.yaml")) << r.output;
}

TEST(GridCli, MapRenderWritesAPng) {
  const std::string out =
      (std::filesystem::path(G2P_BINARY_DIR) / "tmp" / "grid_cli" / "atrium.png").string();
  std::filesystem::remove(out);
  const CliRun r = RunCli("map render " + std::string(G2P_SOURCE_DIR) +
                          "/configs/maps/atrium.yaml --out " + out + " --size 400");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string png = g2p::ReadFile(out);
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

// `mpc plan` refuses a start or goal it cannot use, naming the flag (it once reported
// "reached": true for a NaN start, or a start inside a wall)
TEST(MpcPlanCli, RefusesStartsAndGoalsItCannotUse) {
  const std::string map = std::string(G2P_SOURCE_DIR) + "/configs/maps/atrium.yaml";
  const std::string out = " --out " + (std::filesystem::temp_directory_path() /
                                       ("g2p_plan_" + std::to_string(getpid()) + ".png"))
                                          .string();
  const std::string base = "mpc plan --map " + map + out;
  CliRun r = RunCli(base + " --start=nan,4.5,0 --goal 10.5,4.5");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, "--start: 'nan,4.5,0' is not finite")) << r.output;
  r = RunCli(base + " --start=-100,4.5,0 --goal 10.5,4.5");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, "--start: (-100, 4.5) is outside the map")) << r.output;
  r = RunCli(base + " --start=1.5,4.5,0 --goal 0.02,4.5");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, "--goal: (0.02, 4.5) is inside an obstacle")) << r.output;
  r = RunCli(base + " --start=1.5,4.5,0 --goal 10.5,4.5 --max-steps -1");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, "--max-steps must be >= 1")) << r.output;
}

// the acceptance check from the command line: through configs/maps/maze.yaml (the test
// maze) `mpc plan` follows its global path to the goal; with --no-global-path the MPC alone does
// not get there
TEST(MpcPlanCli, GlobalPathThroughTheMaze) {
  const std::string map = std::string(G2P_SOURCE_DIR) + "/configs/maps/maze.yaml";
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("g2p_maze_" + std::to_string(getpid()) + ".png")).string();
  const std::string base =
      "mpc plan --map " + map + " --start 1.2,1.3,0 --goal 8.8,6.6 --out " + out;
  CliRun r = RunCli(base);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "\"reached\":true")) << r.output;
  EXPECT_TRUE(Contains(r.output, "\"global_path\":true")) << r.output;
  EXPECT_TRUE(Contains(r.output, "\"global_path_length_m\":")) << r.output;
  EXPECT_TRUE(Contains(g2p::ReadFile(out + ".config.yaml"), "global_path")) << r.output;
  r = RunCli(base + " --no-global-path --max-steps 300");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "\"reached\":false")) << r.output;
  EXPECT_TRUE(Contains(r.output, "\"global_path\":false")) << r.output;
  EXPECT_TRUE(Contains(r.output, "\"global_path_length_m\":null")) << r.output;
  // a path the planner cannot find is an error that says why and how to go without it
  r = RunCli(base + " --set mpc.global_path.inflation=1.5");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, "global path: ")) << r.output;
  EXPECT_TRUE(Contains(r.output, "--no-global-path")) << r.output;
  std::filesystem::remove(out);
  std::filesystem::remove(out + ".config.yaml");
}

// unknown cells of a map file are lethal: a goal in the atrium's unknown corner is refused,
// naming --allow-unknown, which plans through them
TEST(MpcPlanCli, UnknownCellsAreLethalUnlessAllowed) {
  const std::string map = std::string(G2P_SOURCE_DIR) + "/configs/maps/atrium.yaml";
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("g2p_unknown_" + std::to_string(getpid()) + ".png")).string();
  const std::string base =
      "mpc plan --map " + map + " --start 8.5,1,0 --goal 11,0.9 --out " + out;
  CliRun r = RunCli(base);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, "--goal: (11, 0.9) is in an unknown cell")) << r.output;
  EXPECT_TRUE(Contains(r.output, "--allow-unknown")) << r.output;
  r = RunCli(base + " --allow-unknown");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "\"reached\":true")) << r.output;
  std::filesystem::remove(out);
  std::filesystem::remove(out + ".config.yaml");
}

// bad flags exit with 2 and name the flag; --help with 0
TEST(GridCli, BadFlagsExitWith2) {
  const std::string map = kData + "tiny_trinary.yaml";
  CliRun r = RunCli("map render " + map + " --out /dev/null --size 100000");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(Contains(r.output, "--size")) << r.output;
  r = RunCli("map render " + map + " --out /dev/null --no-such-flag");
  EXPECT_EQ(r.status, 2) << r.output;
  r = RunCli("map render --help");
  EXPECT_EQ(r.status, 0) << r.output;
}

}  // namespace
