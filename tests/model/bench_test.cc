// The network's speed measurements (g2p/model/bench.h): what they report, not how fast it is.
#include "g2p/model/bench.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "g2p/core/error.h"

namespace g2p::model {
namespace {

TEST(ModelBench, CpuIsaIsOneOfTheDocumentedNames) {
  const std::set<std::string> known = {"amx+avx512_bf16", "avx512_bf16", "avx512f", "avx2",
                                       "baseline", "amx+avx512f", "amx+avx2", "amx+baseline",
                                       "unknown"};
  EXPECT_TRUE(known.count(CpuIsa())) << CpuIsa();
}

TEST(ModelBench, ResultJsonHasEveryField) {
  BenchResult r;
  r.resolution = 64;
  r.k = 3;
  r.precision = "bf16";
  r.infer_ms_p50 = 1.5;
  r.parameters = 1234;
  const auto j = nlohmann::json::parse(ToJsonString(r));
  EXPECT_EQ(j["resolution"], 64);
  EXPECT_EQ(j["k"], 3);
  EXPECT_EQ(j["precision"], "bf16");
  EXPECT_EQ(j["infer_ms_p50"], 1.5);
  EXPECT_EQ(j["parameters"], 1234);
  for (const char* key : {"l", "threads", "train_threads", "infer_ms_p99", "infer_ms_mean",
                          "infer_cpu_ms_p50", "infer_cpu_ms_p99", "first_call_ms",
                          "train_samples_per_s"})
    EXPECT_TRUE(j.contains(key)) << key;
}

// a tiny network through the real checkpoint + Predictor path (a few passes, no timing checked)
TEST(ModelBench, BenchModelRunsATinyNetwork) {
  BenchOptions o;
  o.resolution = 16;
  o.k = 2;
  o.l = 3;
  o.iterations = 3;
  o.train_batches = 1;
  o.train_batch_size = 2;
  o.train_threads = 1;
  o.net.rgb_channels = {4, 8};
  o.net.grid_channels = {4};
  o.net.hidden = 16;
  const BenchResult r = BenchModel(o);
  EXPECT_EQ(r.resolution, 16);
  EXPECT_EQ(r.k, 2);
  EXPECT_EQ(r.l, 3);
  EXPECT_GT(r.parameters, 0);
  EXPECT_GT(r.infer_ms_p50, 0.0);
  EXPECT_LE(r.infer_ms_p50, r.infer_ms_p99);
  EXPECT_GT(r.train_samples_per_s, 0.0);
  o.resolution = 18;  // not a multiple of 4
  EXPECT_THROW(BenchModel(o), Error);
}

}  // namespace
}  // namespace g2p::model
