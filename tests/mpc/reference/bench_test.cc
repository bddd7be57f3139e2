#include "g2p/mpc/reference/bench.h"

#include <gtest/gtest.h>

#include "g2p_test_support.h"

namespace g2p::mpc::reference {
namespace {

// (a whole run drives closed loops on random scenes and compares with IPOPT: too slow for a unit
// test; `gesture2path bench mpc` runs it)
TEST(MpcBenchTest, BadOptionsAreErrorsBeforeAnyScene) {
  using test_support::ErrorOf;
  MpcBenchOptions o;
  o.scenes = 0;
  EXPECT_NE(ErrorOf([&] { BenchMpc(MpcConfig{}, o); })
                .find("--scenes and --sample-every must be >= 1"),
            std::string::npos);
  o = {};
  o.sample_every = 0;
  EXPECT_NE(ErrorOf([&] { BenchMpc(MpcConfig{}, o); }).find("--sample-every"), std::string::npos);
}

}  // namespace
}  // namespace g2p::mpc::reference
