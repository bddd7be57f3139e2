#pragma once
// The communication of data-parallel training (internal to src/model): a c10d TCPStore
// rendezvous and a Gloo process group; LibTorch has no C++ DistributedDataParallel, so the
// gradient averaging (the "reducer") is written here.

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "g2p/model/distributed.h"

namespace g2p::model::internal {

class DataParallel {
 public:
  /// Rendezvous: blocks until every rank has joined or config.timeout_s has passed; throws
  /// g2p::Error (port in use, master unreachable, a rank missing) naming the address.
  explicit DataParallel(const DistributedConfig& config);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const { return config_.rank; }
  int world_size() const { return config_.world_size; }

  /// Overwrites every tensor with rank 0's values (weights and buffers at the start).
  void Broadcast(const std::vector<torch::Tensor>& tensors);
  /// Replaces each parameter's gradient by the mean over the ranks, in flat buckets of at most
  /// bucket_bytes; a parameter without a gradient counts as zeros.
  void AverageGradients(const std::vector<torch::Tensor>& parameters,
                        int64_t bucket_bytes = 25 << 20);
  /// Element-wise sums over the ranks (losses, counts, stop flags).
  std::vector<double> Sum(const std::vector<double>& values);
  /// Rank 0's bytes on every rank (a checkpoint file on resume).
  std::string BroadcastBytes(const std::string& bytes);
  /// Milliseconds spent in AverageGradients so far, and how many calls.
  double reduce_ms() const { return reduce_ms_; }
  int64_t reduce_calls() const { return reduce_calls_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DistributedConfig config_;
  double reduce_ms_ = 0;
  int64_t reduce_calls_ = 0;
};

}  // namespace g2p::model::internal
