#pragma once
/// Data-parallel training across processes and machines (plain C++ interface, no torch).
///
/// `gesture2path train` runs as one rank of a job when torchrun's variables are set: RANK,
/// WORLD_SIZE, MASTER_ADDR, MASTER_PORT (LOCAL_RANK optional). Rank 0 hosts the rendezvous (a
/// c10d TCPStore on MASTER_ADDR:MASTER_PORT), the ranks talk through c10d's Gloo process group:
/// rank 0's initial weights are broadcast, every step's gradients are averaged in buckets, each
/// rank trains on a disjoint slice of every global batch (batch_size / WORLD_SIZE windows) and
/// validates a disjoint share of the validation windows, and only rank 0 writes the run folder.
/// A rank that dies or never connects makes the others fail with an error within `timeout_s`.

#include <optional>
#include <string>

namespace g2p::model {

struct DistributedConfig {
  int rank = 0;
  int world_size = 1;  // 1: a single process, no communication
  int local_rank = 0;  // rank on this host (informational)
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  double timeout_s = 120;  // rendezvous, and the longest any collective waits for a peer
  std::string socket_ifname;  // GLOO_SOCKET_IFNAME: the network interface Gloo binds to
  bool enabled() const { return world_size > 1; }
  /// Throws g2p::Error naming the variable that is out of range.
  void Validate() const;
};

/// The job from the environment (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT, LOCAL_RANK,
/// GLOO_SOCKET_IFNAME); nullopt when WORLD_SIZE is unset. Throws g2p::Error naming the variable
/// when one is malformed or missing.
std::optional<DistributedConfig> DistributedFromEnv(double timeout_s = 120);

}  // namespace g2p::model
