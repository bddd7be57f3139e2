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
  std::string precision = "fp32";  // inference: "fp32" or "bf16" (CPU autocast)
  NetConfig net;  // layer widths (shape fields are replaced by the ones above)
};

struct BenchResult {
  int resolution = 0, k = 0, l = 0, threads = 0, train_threads = 0;
  std::string precision;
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

namespace g2p::data {
class WindowSource;
}

namespace g2p::model {

/// `gesture2path bench train`: the training step at a given resolution, today's path against the
/// project's path before this work (the baseline: inputs normalized by a chain of torch ops, and
/// blocks over 32 MB mmapped afresh on every allocation), measured in one run.
struct TrainBenchOptions {
  int resolution = 256;  // image_size = grid_size (ignored with a data source: its shape wins)
  int k = 10;
  int l = 10;
  int threads = 2;        // torch intra-op threads
  int batch_size = 32;
  int steps = 12;         // timed steps per path (after `warmup` untimed ones)
  int warmup = 2;
  bool baseline = true;   // also time the baseline path (false: baseline fields are 0)
  std::string precision = "fp32";  // "fp32" or "bf16" (CPU autocast around forward and loss)
  int shuffle_demos = 0;  // the batch order (TrainConfig::shuffle_demos): 0 random, N demo-major
  NetConfig net;          // layer widths (shape fields come from above or from the data)
};

/// Mean milliseconds per step of each phase, timed one after another in the calling thread (on
/// the batches that follow the loop's in the same order).
struct TrainPhases {
  double data_ms = 0;       // AssembleBatch: windows -> uint8/int8 batch tensors
  double normalize_ms = 0;  // bytes -> normalized float inputs
  double forward_ms = 0;    // the network and the loss
  double backward_ms = 0;
  double optimizer_ms = 0;  // zero_grad + Adam step
  double total_ms() const { return data_ms + normalize_ms + forward_ms + backward_ms + optimizer_ms; }
};

struct TrainBenchResult {
  int resolution = 0, k = 0, l = 0, threads = 0, batch_size = 0, steps = 0;
  std::string precision, isa, data;  // data: "synthetic" or the dataset's path
  // steady-state throughput of the training loop as Train() runs it (the next batch assembled
  // in a second thread while this one trains)
  double samples_per_s = 0, baseline_samples_per_s = 0, speedup = 0;
  double gflops_achieved = 0;       // analytic FLOPs of forward + backward x samples_per_s
  double gflop_per_sample = 0;
  double loss = 0, baseline_loss = 0;  // mean loss of the timed steps (same seed, same batches)
  TrainPhases phases, baseline_phases;
  double peak_rss_mb = 0;
  int64_t parameters = 0;
};

/// Runs the benchmark on synthetic windows, or on `source` when given (real demonstrations).
/// Sets the process-wide torch thread count and malloc mode.
TrainBenchResult BenchTrain(const TrainBenchOptions& options,
                            const data::WindowSource* source = nullptr);

/// The result as one JSON object (the `bench train --json` output).
std::string ToJsonString(const TrainBenchResult& result);

/// The CPU's widest vector ISA as /proc/cpuinfo names it ("amx+avx512_bf16", "avx512_bf16",
/// "avx512f", "avx2" or "baseline").
std::string CpuIsa();

}  // namespace g2p::model
