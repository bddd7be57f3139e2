// World::Step's speed measurement (g2p/sim/benchmark.h): its rows, not its speed.
#include "g2p/sim/benchmark.h"

#include <gtest/gtest.h>

#include "g2p_test_support.h"

namespace g2p::sim {
namespace {

TEST(BenchSim, OneRowPerResolutionAndTheirJson) {
  SimConfig base;
  base.occupancy.size = 32;
  base.occupancy.resolution = 0.2;
  SimBenchOptions o;
  o.resolutions = {16, 24};
  o.steps = 3;
  o.warmup = 1;
  const std::vector<SimBenchRow> rows = BenchSim(base, o);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].resolution, 16);
  EXPECT_EQ(rows[1].resolution, 24);
  for (const SimBenchRow& r : rows) {
    EXPECT_EQ(r.steps, 3);
    EXPECT_GT(r.step_ms_p50, 0.0);
    EXPECT_LE(r.step_ms_p50, r.step_ms_p99);
    EXPECT_LE(r.render_ms_p50, r.step_ms_p99) << "a part of the step";
  }
  const auto j = ToJson(rows);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[1]["resolution"], 24);
  EXPECT_EQ(j[0]["steps"], 3);
  for (const char* key : {"step_ms_p50", "step_ms_p99", "render_ms_p50", "lidar_ms_p50",
                          "occupancy_ms_p50", "person_ms_p50", "step_cpu_ms_p50", "reset_ms"})
    EXPECT_TRUE(j[0].contains(key)) << key;
  o.steps = 0;
  EXPECT_NE(test_support::ErrorOf([&] { BenchSim(base, o); }).find("steps must be > 0"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p::sim
