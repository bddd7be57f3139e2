#pragma once
/// Speed of one full 10 Hz Gesture2Path cycle (network + distance field + MPC) on real simulator
/// observations: `gesture2path bench policy --json`.

#include <string>

namespace g2p::policy {

struct PolicyBenchOptions {
  int resolution = 256;  // camera image and occupancy grid side (grid at 12.8 m / resolution)
  int k = 10;
  int l = 10;
  int steps = 200;       // timed cycles (after 10 warm-up cycles)
  int threads = 1;       // torch intra-op threads
};

struct PolicyBenchResult {
  int resolution = 0, k = 0, steps = 0;
  double cycle_ms_p50 = 0, cycle_ms_p99 = 0;  // network + field + MPC, every cycle predicts
  double net_ms_p50 = 0, net_ms_p99 = 0;
  double mpc_ms_p50 = 0, mpc_ms_p99 = 0;      // distance field + iLQR solve
  std::string ToJson() const;
};

/// Runs a Gesture2Path policy with an untrained network of the given shape (the weights do not
/// change the cost) in the simulated room with the prediction period forced to 1, so every
/// timed cycle includes a forward pass, and reports percentiles.
PolicyBenchResult BenchPolicy(const PolicyBenchOptions& options);

}  // namespace g2p::policy
