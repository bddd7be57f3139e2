#include "g2p/core/clock.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace g2p {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

TEST(Clock, MsSinceCountsWallMilliseconds) {
  const auto start = steady_clock::now();
  EXPECT_GE(MsSince(start), 0.0);
  EXPECT_NEAR(MsSince(start - milliseconds(250)), 250.0, 200.0);
  EXPECT_GE(MsSince(start - milliseconds(250)), 250.0);
  std::this_thread::sleep_for(milliseconds(20));
  EXPECT_GE(MsSince(start), 20.0);
  EXPECT_LT(MsSince(steady_clock::now() + milliseconds(100)), 0.0) << "a future time point";
}

TEST(Clock, ThreadCpuMsAdvancesWhenWorkingNotWhenSleeping) {
  const double before_sleep = ThreadCpuMs();
  EXPECT_GT(before_sleep, 0.0);
  std::this_thread::sleep_for(milliseconds(60));
  EXPECT_LT(ThreadCpuMs() - before_sleep, 30.0) << "sleeping takes (almost) no CPU time";
  // spin until the thread has used 5 ms of CPU (at most 5 s of wall time on a loaded machine)
  const double before = ThreadCpuMs();
  const auto start = steady_clock::now();
  volatile double sink = 0;
  while (ThreadCpuMs() - before < 5.0 && MsSince(start) < 5000.0)
    for (int i = 0; i < 10000; ++i) sink = sink + 1e-9 * i;
  EXPECT_GE(ThreadCpuMs() - before, 5.0);
  EXPECT_LE(ThreadCpuMs() - before, MsSince(start) + 1.0) << "one thread: CPU time <= wall time";
}

}  // namespace
}  // namespace g2p
