#pragma once
/// Timing helpers for benchmarks and per-cycle records: wall milliseconds since a time point,
/// and the calling thread's CPU time (what an idle core would take, less sensitive to load).

#include <time.h>

#include <chrono>

namespace g2p {

inline double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

inline double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

}  // namespace g2p
