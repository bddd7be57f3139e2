// The 10 Hz cycle's speed measurement (g2p/policy/bench.h): what it reports, not how fast it is.
#include "g2p/policy/bench.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace g2p::policy {
namespace {

TEST(PolicyBench, ResultJsonHasEveryField) {
  PolicyBenchResult r;
  r.resolution = 64;
  r.k = 10;
  r.steps = 5;
  r.cycle_ms_p50 = 12.5;
  r.mpc_ms_p99 = 3.25;
  const auto j = nlohmann::json::parse(r.ToJson());
  EXPECT_EQ(j["resolution"], 64);
  EXPECT_EQ(j["k"], 10);
  EXPECT_EQ(j["steps"], 5);
  EXPECT_EQ(j["cycle_ms_p50"], 12.5);
  EXPECT_EQ(j["mpc_ms_p99"], 3.25);
  for (const char* key : {"cycle_ms_p99", "net_ms_p50", "net_ms_p99", "mpc_ms_p50"})
    EXPECT_TRUE(j.contains(key)) << key;
}

// A few cycles of an untrained network; every cycle predicts. (Its episode has no time limit,
// max_time_s = 1e9: EpisodeRecorder once reserved that many steps and threw std::bad_alloc.)
TEST(PolicyBench, EveryTimedCycleRunsTheNetworkAndTheMpc) {
  PolicyBenchOptions o;
  o.resolution = 64;
  o.steps = 3;
  const PolicyBenchResult r = BenchPolicy(o);
  EXPECT_EQ(r.resolution, 64);
  EXPECT_EQ(r.k, 10);
  EXPECT_EQ(r.steps, 3);
  EXPECT_GT(r.net_ms_p50, 0.0) << "period 1: a forward pass in every cycle";
  EXPECT_GT(r.mpc_ms_p50, 0.0);
  EXPECT_LE(r.cycle_ms_p50, r.cycle_ms_p99);
  EXPECT_GE(r.cycle_ms_p50, r.mpc_ms_p50) << "the cycle includes the MPC";
}

}  // namespace
}  // namespace g2p::policy
