#pragma once
/// `gesture2path bench mpc`: the controller's warm and cold cycle times along its closed loop on
/// seeded random scenes, and iLQR against IPOPT on the same problems (cost gap, speed).

#include <cstdint>

#include <nlohmann/json.hpp>

#include "g2p/mpc/mpc_controller.h"

namespace g2p::mpc::reference {

struct MpcBenchOptions {
  int scenes = 20;        // random scenes (MakeRandomScene(seed, i))
  int sample_every = 10;  // time a cold solve and compare with IPOPT every N cycles
  uint64_t seed = 7;
  bool progress = true;   // one line per scene on stderr
};

/// The figures as one JSON object (keys in docs/BENCHMARKS.md). Throws g2p::Error on bad options.
nlohmann::ordered_json BenchMpc(const MpcConfig& config, const MpcBenchOptions& options,
                                const RobotDescription& robot = {});

}  // namespace g2p::mpc::reference
