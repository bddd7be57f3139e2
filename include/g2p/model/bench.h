#pragma once
/// Speed of the network: batch-1 inference latency through Predictor and training throughput.

#include <string>

#include "g2p/model/config.h"

namespace g2p::model {

struct BenchOptions {
  int resolution = 256;  // image_size = grid_size
  int k = 10;
  int l = 10;
  int threads = 1;        // intra-op threads for inference
  int train_threads = 2;  // intra-op threads for the training measurement
  int iterations = 200;   // timed batch-1 forward passes
  int train_batches = 3;  // timed training steps (batch train_batch_size)
  int train_batch_size = 32;
  NetConfig net;  // layer widths (shape fields are replaced by the ones above)
};

struct BenchResult {
  int resolution = 0, k = 0, l = 0, threads = 0;
  double infer_ms_p50 = 0, infer_ms_p99 = 0, infer_ms_mean = 0;
  // CPU time of the calling thread per prediction: with threads = 1 this is what the call takes
  // on an idle core (the wall-clock figures above grow with the machine's load)
  double infer_cpu_ms_p50 = 0, infer_cpu_ms_p99 = 0;
  double first_call_ms = 0;  // cold forward pass (primitive creation)
  double train_samples_per_s = 0;
  int64_t parameters = 0;
};

/// Builds a randomly initialised net of the given shape, saves it to a temporary checkpoint,
/// loads it with Predictor, warms up and times `iterations` batch-1 predictions, then times
/// training steps. Sets the process-wide torch thread count.
BenchResult BenchModel(const BenchOptions& options);

/// The result as one JSON object (the `bench model --json` output).
std::string ToJsonString(const BenchResult& result);

}  // namespace g2p::model
