#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/log.h"
#include "g2p/model/bench.h"
#include "g2p/model/config.h"
#include "g2p/model/synthetic.h"
#include "g2p/model/train.h"
#include "g2p/eval/project_config.h"

// the data module's HDF5 reader, when it is built
#if __has_include("g2p/data/dataset.h")
#include "g2p/data/dataset.h"
#define G2P_MODEL_HAVE_HDF5 1
#endif

namespace g2p::apps {

namespace {

struct TrainArgs {
  ConfigArgs config;
  std::vector<std::string> data;
  std::string gestures;
  std::string out;
  bool resume = false;
  bool blind = false;
  int synthetic = 0;
  int synthetic_val = 0;
  uint64_t synthetic_seed = 1;
};

// "left,right" -> {"left", "right"}; "" -> {} (all gestures)
std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// a project config (configs/demo.yaml, paper.yaml) holds the training config in `train:`; a
// training-only file (configs/model.yaml) holds it at the top level
bool IsProjectConfig(const std::string& path) {
  if (path.empty()) return false;
  const YAML::Node root = config_internal::LoadYamlFile(path);
  return root.IsMap() && root["train"].IsDefined();
}

void RunTrain(const TrainArgs& a) {
  model::TrainConfig config;
  model::TrainRun run;
  if (IsProjectConfig(a.config.config)) {
    const auto project = LoadConfig<eval::ProjectConfig>(a.config.config, a.config.overrides);
    config = project.train;
    run.run_config_json = ToJson(project).dump();
  } else {
    config = LoadConfig<model::TrainConfig>(a.config.config, a.config.overrides);
  }
  if (a.blind) config.net.blind = true;
  run.out_dir = a.out;
  run.resume = a.resume;
  if (a.synthetic > 0) {
    // left/right blob windows of the configured shape (net.k, net.l, net.image_size, ...)
    Require(a.data.empty(), "--synthetic and --data exclude each other");
    const data::WindowShape shape{config.net.k, config.net.l, config.net.image_size,
                                  config.net.grid_size};
    const int n_val = a.synthetic_val > 0 ? a.synthetic_val : std::max(1, a.synthetic / 4);
    const auto train = model::MakeSyntheticWindows(shape, a.synthetic, a.synthetic_seed);
    const auto val = model::MakeSyntheticWindows(shape, n_val, a.synthetic_seed + 1000003);
    model::TrainFromSources(config, train, val, run);
    return;
  }
  Require(!a.data.empty(), "train needs --data FILE.h5 [...] or --synthetic N");
#ifdef G2P_MODEL_HAVE_HDF5
  // windows of the dataset's train / valid masks (split by trajectory), streamed from disk
  data::WindowOptions options;
  options.k = config.net.k;
  options.l = config.net.l;
  options.gestures = a.gestures == "all" ? std::vector<std::string>{} : SplitList(a.gestures);
  options.split = "train";
  const auto train = data::Hdf5Windows::Open(a.data, options);
  options.split = "valid";
  const auto val = data::Hdf5Windows::Open(a.data, options);
  model::TrainFromSources(config, *train, *val, run);
#else
  Fail("--data needs the data module's HDF5 reader, which this build lacks; use --synthetic N");
#endif
}

}  // namespace

void AddModelCommands(CLI::App& app, CLI::App& bench) {
  // gesture2path train
  auto targs = std::make_shared<TrainArgs>();
  CLI::App* train = app.add_subcommand(
      "train", "train the Gesture2Path network by imitation learning (Adam, L2 on the deltas)");
  AddConfigOptions(train, &targs->config);
  train->add_option("--data", targs->data, "HDF5 demonstration files (one or more)");
  train->add_option("--gestures", targs->gestures,
                    "comma-separated gestures to train on, e.g. left,right ('all' or omitted: every gesture)");
  train->add_option("--out", targs->out, "run folder (config.yaml, metrics.csv, curve.png, *.pt)")
      ->required();
  train->add_flag("--resume", targs->resume, "continue from OUT/last.pt");
  train->add_flag("--blind", targs->blind,
                  "ablation: the network sees tau but blank images and grids (= net.blind=true)");
  train->add_option("--synthetic", targs->synthetic,
                    "train on N synthetic left/right windows of the configured net shape");
  train->add_option("--synthetic-val", targs->synthetic_val,
                    "validation windows for --synthetic (default N/4)");
  train->add_option("--synthetic-seed", targs->synthetic_seed, "seed of the synthetic windows");
  train->callback([targs] { RunTrain(*targs); });

  // gesture2path bench model
  auto bopts = std::make_shared<model::BenchOptions>();
  auto json = std::make_shared<bool>(false);
  CLI::App* b = bench.add_subcommand("model", "batch-1 inference latency and training throughput");
  b->add_flag("--json", *json, "print one JSON object");
  b->add_option("--resolution", bopts->resolution, "image and grid side")->capture_default_str();
  b->add_option("--k", bopts->k, "history length")->capture_default_str();
  b->add_option("--l", bopts->l, "prediction length")->capture_default_str();
  b->add_option("--threads", bopts->threads, "inference threads")->capture_default_str();
  b->add_option("--train-threads", bopts->train_threads, "training threads")->capture_default_str();
  b->add_option("--iterations", bopts->iterations, "timed predictions")->capture_default_str();
  b->add_option("--train-batches", bopts->train_batches, "timed training steps (0: skip)")
      ->capture_default_str();
  b->add_option("--train-batch-size", bopts->train_batch_size, "training batch size")
      ->capture_default_str();
  b->callback([bopts, json] {
    const model::BenchResult r = model::BenchModel(*bopts);
    if (*json) {
      std::printf("%s\n", model::ToJsonString(r).c_str());
    } else {
      std::printf("model %dx%d k=%d l=%d threads=%d (%lld parameters)\n", r.resolution,
                  r.resolution, r.k, r.l, r.threads, static_cast<long long>(r.parameters));
      std::printf(
          "  inference (batch 1, warm): p50 %.3f ms, p99 %.3f ms, mean %.3f ms; first %.1f ms\n",
          r.infer_ms_p50, r.infer_ms_p99, r.infer_ms_mean, r.first_call_ms);
      std::printf("  thread CPU time per prediction: p50 %.3f ms, p99 %.3f ms\n",
                  r.infer_cpu_ms_p50, r.infer_cpu_ms_p99);
      std::printf("  training: %.1f samples/s\n", r.train_samples_per_s);
    }
  });
}

}  // namespace g2p::apps
