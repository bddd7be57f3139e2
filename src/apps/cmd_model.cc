#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/log.h"
#include "g2p/model/bench.h"
#include "g2p/model/config.h"
#include "g2p/model/distributed.h"
#include "g2p/model/predictor.h"
#include "g2p/model/score.h"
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
  std::vector<std::string> head_data;  // demos that train only the gesture head
  std::string gestures;
  std::string out;
  bool resume = false;
  bool overwrite = false;
  bool blind = false;
  int synthetic = 0;
  int synthetic_val = 0;
  uint64_t synthetic_seed = 1;
  double dist_timeout_s = 120;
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

// --gestures: "all" (or omitted) -> {} (every gesture)
std::vector<std::string> GestureList(const std::string& text) {
  return text == "all" ? std::vector<std::string>{} : SplitList(text);
}

// a project config (configs/demo.yaml, paper.yaml, tuned.yaml) holds the training config in
// `train:` beside the other stages' sections; a training-only file (configs/model.yaml) holds it
// at the top level
// the keys a config struct lists in its Visit (a project config's sections)
struct KeyList {
  std::vector<std::string> names;
  template <class T>
  void operator()(const char* key, T&, const char* = "") { names.push_back(key); }
};

bool IsProjectConfig(const std::vector<std::string>& paths) {
  KeyList sections;
  eval::ProjectConfig().Visit(sections);
  for (const auto& path : paths) {
    const YAML::Node root = config_internal::LoadYamlFile(path);
    if (!root.IsMap()) continue;
    for (const auto& section : sections.names)
      if (root[section].IsDefined()) return true;
  }
  return false;
}

// a training stopped by Ctrl-C kept its finished epochs: say where, and exit with 130
void ReportInterrupt(const model::TrainResult& result, const std::string& out) {
  if (!result.interrupted) return;
  std::fprintf(stderr,
               "train: interrupted; %s/last.pt holds the finished epochs (rerun with --resume to "
               "continue)\n",
               out.c_str());
  SetExitStatus(130);
}

// what a run trains on, for --resume to compare (data.json): the files by absolute path and size,
// the gestures, and the window counts they gave
std::string DataIdentity(const std::vector<std::string>& files, const std::vector<std::string>& gestures,
                         int64_t train_windows, int64_t valid_windows,
                         const std::vector<std::string>& head_data) {
  nlohmann::ordered_json j;
  for (const std::string& f : files) {
    j["files"].push_back(std::filesystem::absolute(f).lexically_normal().string());
    j["bytes"].push_back(std::filesystem::file_size(f));
  }
  for (const std::string& f : head_data) {
    j["head_data"].push_back(std::filesystem::absolute(f).lexically_normal().string());
    j["head_data_bytes"].push_back(std::filesystem::file_size(f));
  }
  j["gestures"] = gestures;
  j["train_windows"] = train_windows;
  j["valid_windows"] = valid_windows;
  return j.dump();
}

void RunTrain(const TrainArgs& a) {
  model::TrainConfig config;
  model::TrainRun run;
  if (IsProjectConfig(a.config.configs)) {
    const auto project = LoadConfig<eval::ProjectConfig>(a.config.configs, a.config.overrides);
    config = project.train;
    run.run_config_json = ToJson(project).dump();
  } else {
    config = LoadConfig<model::TrainConfig>(a.config.configs, a.config.overrides);
  }
  if (a.blind) config.net.blind = true;
  run.out_dir = a.out;
  run.resume = a.resume;
  run.overwrite = a.overwrite;
  // one rank of a data-parallel job when torchrun's variables are set
  if (const auto job = model::DistributedFromEnv(a.dist_timeout_s)) run.distributed = *job;
  if (a.synthetic > 0) {
    // left/right blob windows of the configured shape (net.k, net.l, net.image_size, ...)
    Require(a.data.empty() && a.head_data.empty(), "--synthetic and --data exclude each other");
    const data::WindowShape shape{config.net.k, config.net.l, config.net.image_size,
                                  config.net.grid_size};
    const int n_val = a.synthetic_val > 0 ? a.synthetic_val : std::max(1, a.synthetic / 4);
    const auto train = model::MakeSyntheticWindows(shape, a.synthetic, a.synthetic_seed);
    const auto val = model::MakeSyntheticWindows(shape, n_val, a.synthetic_seed + 1000003);
    run.data_json = nlohmann::ordered_json{{"synthetic", a.synthetic}, {"synthetic_val", n_val},
                                           {"synthetic_seed", a.synthetic_seed}}.dump();
    ReportInterrupt(model::TrainFromSources(config, train, val, run), a.out);
    return;
  }
  Require(!a.data.empty(), "train needs --data FILE.h5 [...] or --synthetic N");
  Require(a.head_data.empty() || config.gesture_head_weight > 0,
          "train --head-data trains the gesture head only: set train.gesture_head_weight > 0");
#ifdef G2P_MODEL_HAVE_HDF5
  // windows of the dataset's train / valid masks (split by trajectory), streamed from disk
  data::WindowOptions options;
  options.k = config.net.k;
  options.l = config.net.l;
  options.inputs = config.net.inputs;
  options.pad_end = config.pad_end;
  options.frame_cache_mb = config.frame_cache_mb;
  options.gestures = GestureList(a.gestures);
  options.split = "valid";
  const auto val = data::Hdf5Windows::Open(a.data, options);  // the deltas' validation only
  options.split = "train";
  std::vector<std::string> files = a.data;
  files.insert(files.end(), a.head_data.begin(), a.head_data.end());
  options.head_only = a.head_data;
  const auto train = data::Hdf5Windows::Open(files, options);
  // a history or horizon longer than every demo would be all padding: a typo, not a setting
  int64_t longest = 0;
  for (const auto& d : train->demos()) longest = std::max(longest, d.length);
  Require(config.net.k <= longest && config.net.l <= longest,
          "train: net.k = {} and net.l = {} must not exceed the longest training demo of --data "
          "({} samples)", config.net.k, config.net.l, longest);
  run.data_json =
      DataIdentity(a.data, options.gestures, train->size(), val->size(), a.head_data);
  ReportInterrupt(model::TrainFromSources(config, *train, *val, run), a.out);
#else
  Fail("--data needs the data module's HDF5 reader, which this build lacks; use --synthetic N");
#endif
}

struct ScoreArgs {
  std::vector<std::string> data;
  std::vector<std::string> checkpoints;
  std::string gestures;
  std::string split = "valid";
  std::string edges = "0,0.6,1.6,3,6";
  int64_t max_windows = 0;
  int threads = 2;
  bool json = false;
  bool pad_end = false;
};

nlohmann::json Num(double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); }

std::string Sci(double v) { return std::isnan(v) ? "-" : fmt::format("{:.3e}", v); }

void RunScore(const ScoreArgs& a) {
  Require(!a.data.empty(), "score needs --data FILE.h5 [...]");
  Require(!a.checkpoints.empty(), "score needs --checkpoint FILE.pt [...]");
  model::ScoreOptions options;
  options.edges_s = ParseNumberList(a.edges, "--edges");
  options.max_windows = a.max_windows;
  options.threads = a.threads;
  model::MakeScoreBins(options.edges_s);  // checks the edges before any file is read
  std::vector<model::CheckpointScore> scores;
#ifdef G2P_MODEL_HAVE_HDF5
  for (const std::string& path : a.checkpoints) {
    const model::CheckpointInfo info = model::ReadCheckpointInfo(path);
    data::WindowOptions wo;
    wo.k = info.net.k;
    wo.l = info.net.l;
    wo.inputs = info.net.inputs;
    wo.split = a.split;
    wo.pad_end = a.pad_end;
    wo.gestures = GestureList(a.gestures);
    const auto windows = data::Hdf5Windows::Open(a.data, wo);
    scores.push_back(model::ScoreCheckpoint(path, *windows, options));
  }
#else
  Fail("score needs the data module's HDF5 reader, which this build lacks");
#endif
  if (a.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : scores) {
      nlohmann::json bins = nlohmann::json::array();
      for (const auto& b : s.bins)
        bins.push_back({{"bin", b.label},
                        {"windows", b.windows},
                        {"mean_l2", Num(b.mean_l2)},
                        {"mean_l2_x", Num(b.mean_l2_x)},
                        {"mean_l2_y", Num(b.mean_l2_y)}});
      out.push_back({{"checkpoint", s.checkpoint},
                     {"blind", s.blind},
                     {"windows", s.windows},
                     {"mean_l2", s.mean_l2},
                     {"mean_l2_x", s.mean_l2_x},
                     {"mean_l2_y", s.mean_l2_y},
                     {"bins", bins}});
    }
    std::printf("%s\n", out.dump(2).c_str());
    return;
  }
  // one row per bin, one column per checkpoint; with several, each one's ratio to the first
  std::printf("validation L2 (m^2, mean per window) on %s, split %s, gestures %s\n",
              fmt::format("{}", fmt::join(a.data, " ")).c_str(), a.split.c_str(),
              a.gestures.empty() ? "all" : a.gestures.c_str());
  for (size_t i = 0; i < scores.size(); ++i)
    std::printf("  [%zu] %s%s: all windows %s = forward (x) %s + sideways (y) %s\n", i + 1,
                scores[i].checkpoint.c_str(), scores[i].blind ? " (blind)" : "",
                Sci(scores[i].mean_l2).c_str(), Sci(scores[i].mean_l2_x).c_str(),
                Sci(scores[i].mean_l2_y).c_str());
  std::string head = fmt::format("{:<18}{:>9}", "since onset", "windows");
  for (size_t i = 0; i < scores.size(); ++i) head += fmt::format("{:>12}", fmt::format("[{}]", i + 1));
  for (size_t i = 1; i < scores.size(); ++i)
    head += fmt::format("{:>12}", fmt::format("[{}]/[1]", i + 1));
  std::printf("%s\n", head.c_str());
  auto row = [&](const std::string& label, int64_t windows, auto value_of) {
    std::string line = fmt::format("{:<18}{:>9}", label, windows);
    for (const auto& s : scores) line += fmt::format("{:>12}", Sci(value_of(s)));
    for (size_t i = 1; i < scores.size(); ++i)
      line += fmt::format("{:>12}", fmt::format("{:.2f}", value_of(scores[i]) / value_of(scores[0])));
    std::printf("%s\n", line.c_str());
  };
  row("all", scores[0].windows, [](const model::CheckpointScore& s) { return s.mean_l2; });
  for (size_t b = 0; b < scores[0].bins.size(); ++b)
    row(scores[0].bins[b].label, scores[0].bins[b].windows,
        [b](const model::CheckpointScore& s) {
          return b < s.bins.size() ? s.bins[b].mean_l2 : std::nan("");
        });
}

// `train`: imitation learning on demonstration files (or synthetic windows)
void AddTrainCommand(CLI::App& app) {
  auto targs = std::make_shared<TrainArgs>();
  CLI::App* train = app.add_subcommand(
      "train", "train the Gesture2Path network by imitation learning (Adam, L2 on the deltas)");
  AddConfigOptions(train, &targs->config);
  train->add_option("--data", targs->data, "HDF5 demonstration files (one or more)");
  train->add_option("--head-data", targs->head_data,
                    "HDF5 files whose demos train only the gesture head, at every step (e.g. "
                    "DAgger rollouts, the learner's part included); their deltas are no target");
  train->add_option("--gestures", targs->gestures,
                    "comma-separated gestures to train on, e.g. left,right ('all' or omitted: every gesture)");
  train->add_option("--out", targs->out, "run folder (config.yaml, metrics.csv, curve.png, *.pt)")
      ->required();
  auto resume = train->add_flag("--resume", targs->resume,
                                "continue from OUT/last.pt (the same config: a finished run does "
                                "nothing)");
  train->add_flag("--overwrite", targs->overwrite,
                  "replace a finished run in OUT (its checkpoints, metrics.csv, curve.png)")
      ->excludes(resume);
  train->add_option("--dist-timeout", targs->dist_timeout_s,
                    "data-parallel jobs (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT set): seconds "
                    "the rendezvous and each collective wait for a peer before failing")
      ->capture_default_str();
  train->add_flag("--blind", targs->blind,
                  "ablation: the network sees tau but blank images and grids (= net.blind=true)");
  train->add_option("--synthetic", targs->synthetic,
                    "train on N synthetic left/right windows of the configured net shape");
  train->add_option("--synthetic-val", targs->synthetic_val,
                    "validation windows for --synthetic (default N/4)");
  train->add_option("--synthetic-seed", targs->synthetic_seed, "seed of the synthetic windows");
  train->callback([targs] { RunTrain(*targs); });
}

// `score`: the validation L2 of checkpoints, overall and by time since the gesture onset
void AddScoreCommand(CLI::App& app) {
  auto sargs = std::make_shared<ScoreArgs>();
  CLI::App* score = app.add_subcommand(
      "score", "validation L2 of trained checkpoints on demonstration windows, over all windows "
               "and by time since the gesture onset (compare a net with its --blind ablation)");
  score->add_option("--data", sargs->data, "HDF5 demonstration files (one or more)")->required();
  score->add_option("--checkpoint", sargs->checkpoints, "checkpoints to score (one or more)")
      ->required();
  score->add_option("--gestures", sargs->gestures,
                    "comma-separated gestures, e.g. left,right ('all' or omitted: every gesture)");
  score->add_option("--split", sargs->split, "train, valid or all")->capture_default_str();
  score->add_option("--edges", sargs->edges, "bin edges, seconds since the onset")
      ->capture_default_str();
  score->add_option("--max-windows", sargs->max_windows,
                    "score an evenly spaced subset of N windows (0: all)")
      ->capture_default_str();
  score->add_option("--threads", sargs->threads, "torch threads")->capture_default_str();
  score->add_flag("--json", sargs->json, "print JSON instead of the table");
  score->add_flag("--pad-end", sargs->pad_end,
                  "also the windows whose l deltas run past the demonstration's end (zero "
                  "padding; train.pad_end)");
  score->callback([sargs] { RunScore(*sargs); });
}

// `bench model`: inference latency and training throughput of a random network
void AddBenchModelCommand(CLI::App& bench) {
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
  b->add_option("--precision", bopts->precision, "inference precision: fp32 or bf16 (autocast)")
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

// `bench train`: the benchmark on synthetic windows or on the `files`
model::TrainBenchResult RunBenchTrain(const model::TrainBenchOptions& topts,
                                      const std::vector<std::string>& files, int cache_mb) {
  model::TrainBenchResult r;
  if (!files.empty()) {
#ifdef G2P_MODEL_HAVE_HDF5
    data::WindowOptions options;
    options.k = topts.k;
    options.l = topts.l;
    options.pad_end = false;
    options.frame_cache_mb = cache_mb;
    const auto windows = data::Hdf5Windows::Open(files, options);
    r = model::BenchTrain(topts, windows.get());
    r.data = files[0];
#else
    (void)cache_mb;
    Fail("--data needs the data module's HDF5 reader, which this build lacks");
#endif
  } else {
    r = model::BenchTrain(topts);
  }
  return r;
}

// `bench train`: the result as a table of the per-phase times
void PrintTrainBench(const model::TrainBenchResult& r) {
  std::printf("training %dx%d k=%d l=%d, batch %d, %d threads, %s on %s, %s windows\n",
              r.resolution, r.resolution, r.k, r.l, r.batch_size, r.threads,
              r.precision.c_str(), r.isa.c_str(), r.data.empty() ? "synthetic" : r.data.c_str());
  std::printf("  %-10s %9s %9s %9s %9s %9s %9s %11s\n", "path", "data", "normalize",
              "forward", "backward", "optimizer", "sum ms", "samples/s");
  auto row = [](const char* name, const model::TrainPhases& p, double rate) {
    std::printf("  %-10s %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %11.1f\n", name, p.data_ms,
                p.normalize_ms, p.forward_ms, p.backward_ms, p.optimizer_ms, p.total_ms(), rate);
  };
  if (r.baseline_samples_per_s > 0) row("baseline", r.baseline_phases, r.baseline_samples_per_s);
  row("now", r.phases, r.samples_per_s);
  if (r.speedup > 0) std::printf("  speed-up %.2fx", r.speedup);
  std::printf("  %.1f GFLOP/s (%.2f GFLOP per sample), peak RSS %.0f MB\n", r.gflops_achieved,
              r.gflop_per_sample, r.peak_rss_mb);
}

// `bench train`: training throughput and per-phase times
void AddBenchTrainCommand(CLI::App& bench) {
  auto topts = std::make_shared<model::TrainBenchOptions>();
  auto tdata = std::make_shared<std::vector<std::string>>();
  auto tjson = std::make_shared<bool>(false);
  auto no_baseline = std::make_shared<bool>(false);
  CLI::App* t = bench.add_subcommand(
      "train", "training throughput, per-phase times and the speed-up over the baseline path");
  t->add_flag("--json", *tjson, "print one JSON object");
  t->add_option("--resolution", topts->resolution, "image and grid side (synthetic windows)")
      ->capture_default_str();
  t->add_option("--k", topts->k, "history length")->capture_default_str();
  t->add_option("--l", topts->l, "prediction length")->capture_default_str();
  t->add_option("--threads", topts->threads, "torch intra-op threads")->capture_default_str();
  t->add_option("--batch-size", topts->batch_size, "training batch size")->capture_default_str();
  t->add_option("--steps", topts->steps, "timed steps per path")->capture_default_str();
  t->add_option("--warmup", topts->warmup, "untimed steps first")->capture_default_str();
  t->add_option("--precision", topts->precision, "fp32 or bf16 (CPU autocast)")
      ->capture_default_str();
  t->add_flag("--no-baseline", *no_baseline, "skip the baseline path");
  t->add_option("--data", *tdata, "HDF5 demonstrations (training split) instead of synthetic");
  auto cache_mb = std::make_shared<int>(0);
  t->add_option("--shuffle-demos", topts->shuffle_demos,
                "batch order: 0 random, N demo-major (train.shuffle_demos)")
      ->capture_default_str();
  t->add_option("--frame-cache-mb", *cache_mb, "--data: inflated frames kept per loader thread")
      ->capture_default_str();
  t->callback([topts, tdata, tjson, no_baseline, cache_mb] {
    topts->baseline = !*no_baseline;
    const model::TrainBenchResult r = RunBenchTrain(*topts, *tdata, *cache_mb);
    if (*tjson)
      std::printf("%s\n", model::ToJsonString(r).c_str());
    else
      PrintTrainBench(r);
  });
}

}  // namespace

void AddModelCommands(CLI::App& app, CLI::App& bench) {
  AddTrainCommand(app);
  AddScoreCommand(app);
  AddBenchModelCommand(bench);
  AddBenchTrainCommand(bench);
}

}  // namespace g2p::apps
