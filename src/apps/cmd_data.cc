// `gesture2path collect`, `gesture2path data plot|info` and `gesture2path bench data`.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/eval/policies.h"
#include "g2p/core/fileio.h"
#include "g2p/core/output_guard.h"
#ifdef G2P_HAVE_COLLECT
#include "g2p/collect/collect.h"
#endif
#include "g2p/data/dataset.h"
#include "g2p/eval/project_config.h"

namespace g2p::apps {

namespace {

#ifdef G2P_HAVE_COLLECT
// "i/n" -> (i, n)
void ParseShard(const std::string& s, int* shard, int* num) {
  const auto slash = s.find('/');
  try {
    Require(slash != std::string::npos, "");
    *shard = std::stoi(s.substr(0, slash));
    *num = std::stoi(s.substr(slash + 1));
  } catch (const std::exception&) {
    Fail("--shard expects i/n (e.g. 0/4), got '{}'", s);
  }
  Require(*num >= 1 && *shard >= 0 && *shard < *num,
          "--shard expects i/n with 0 <= i < n, got '{}'", s);
}

// `collect`: drive the planned scenarios with the expert and write the kept demos
void AddCollectCommand(CLI::App& app) {
  auto cmd = app.add_subcommand(
      "collect",
      "drive every planned scenario with the scripted expert, keep the demos that "
      "pass their judge, write them as an HDF5 dataset (robomimic layout)");
  auto args = std::make_shared<ConfigArgs>();
  auto req = std::make_shared<collect::CollectRequest>();
  auto shard = std::make_shared<std::string>("0/1");
  auto plot = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  AddConfigOptions(cmd, args.get(), kDemoConfigs);
  cmd->add_option("--out", req->out, "dataset file (.h5)")->required();
  cmd->add_option("--shard", *shard, "collect episodes i, i+n, ... of the plan (i/n)")
      ->capture_default_str();
  auto resume = cmd->add_flag("--resume", req->resume,
                              "continue an interrupted collection (a finished one: nothing to do)");
  cmd->add_flag("--overwrite", req->overwrite,
                "replace a finished dataset at --out (once the new one is complete) or start an "
                "interrupted collection over")
      ->excludes(resume);
  cmd->add_option("--plot", *plot, "also write the top-down figure of the demos (PNG)");
  cmd->add_option("--summary-json", *json, "also write the summary as JSON");
  cmd->add_option("--failed-dir", req->failed_dir,
                  "write every attempt that was not kept into this folder (inspection)");
  cmd->callback([=] {
    // the project config (all stages); collect uses its sim/scenario/expert/judge/collect
    const auto project = LoadConfig<eval::ProjectConfig>(args->configs, args->overrides);
    const collect::CollectConfig cfg = project.Collect();
    ParseShard(*shard, &req->shard, &req->num_shards);
    if (!cfg.collect.dagger_checkpoint.empty()) {
      // DAgger rollouts: the learner is a study family with the configured checkpoint
      req->learner = [project] {
        return eval::MakePolicy(project, project.collect.dagger_policy,
                                project.collect.dagger_checkpoint);
      };
      req->learner();  // a missing or bad checkpoint is an error now, not at the first episode
    }
    const collect::CollectSummary s = collect::Collect(cfg, *req);
    std::fputs(s.Text().c_str(), stdout);
    if (!plot->empty()) {
      collect::PlotDemos({req->out}, *plot);
      std::printf("  figure %s\n", plot->c_str());
    }
    if (!json->empty()) WriteFileAtomic(*json, s.Json().dump(2) + "\n");
  });
}

#endif

// `data plot`: the top-down figure of all demos
void AddDataPlotCommand(CLI::App* cmd) {
  auto plot = cmd->add_subcommand("plot", "top-down figure of all demos, one panel per gesture");
  auto files = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  plot->add_option("files", *files, "dataset files")->required();
  plot->add_option("--out", *out, "PNG file")->required();
#ifdef G2P_HAVE_COLLECT
  plot->callback([=] { collect::PlotDemos(*files, *out); });
#else
  plot->callback([=] { Fail("data plot needs the collect module (built without it)"); });
#endif
}

// `data merge`: the shards of one collection into one file
void AddDataMergeCommand(CLI::App* cmd) {
  auto merge = cmd->add_subcommand(
      "merge", "merge the shards of one collection (collect --shard i/n) into one file");
  auto merge_files = std::make_shared<std::vector<std::string>>();
  auto merge_out = std::make_shared<std::string>();
  merge->add_option("files", *merge_files, "shard files")->required();
  merge->add_option("--out", *merge_out, "merged dataset file")->required();
  auto overwrite = std::make_shared<bool>(false);
  merge->add_flag("--overwrite", *overwrite,
                  "replace a dataset at --out (once the merged file is complete)");
  merge->callback([=] {
    const OutputLock lock(*merge_out, OutputKind::kFile);
    RefuseOverwrite(*merge_out, std::filesystem::exists(*merge_out), *overwrite, "a dataset");
    const data::MergeSummary m = data::MergeDatasets(*merge_files, *merge_out);
    std::printf("merged %zu files: %lld demos, %lld samples into %s\n", merge_files->size(),
                static_cast<long long>(m.demos), static_cast<long long>(m.samples),
                merge_out->c_str());
  });
}

// `data info`: one line per demo of the files (validates them)
void AddDataInfoCommand(CLI::App* cmd) {
  auto info = cmd->add_subcommand("info", "list the demos of dataset files (validates them)");
  auto info_files = std::make_shared<std::vector<std::string>>();
  info->add_option("files", *info_files, "dataset files")->required();
  info->callback([=] {
    const auto demos = data::ListDemos(*info_files);
    int64_t samples = 0;
    for (const auto& d : demos) {
      std::printf("%s %-9s %-7s %-9s %-6s T=%-4lld %5.1f s  retries %d  judge %s %.2f\n",
                  d.file.c_str(), d.name.c_str(), d.gesture.c_str(), d.participant.c_str(),
                  d.split.c_str(), static_cast<long long>(d.length), d.duration_s, d.retries,
                  d.judge_passed ? "pass" : "FAIL", d.judge_score);
      samples += d.length;
    }
    std::printf("%zu demos, %lld samples\n", demos.size(), static_cast<long long>(samples));
  });
}

// `data`: plot, merge and info
void AddDataCommand(CLI::App& app) {
  auto cmd = app.add_subcommand("data", "inspect demonstration datasets");
  cmd->require_subcommand(1);
  AddDataPlotCommand(cmd);
  AddDataMergeCommand(cmd);
  AddDataInfoCommand(cmd);
}

// the milliseconds of `count` random-order (as a shuffled training epoch) and then `count`
// sequential Gets
void TimeGets(const data::Hdf5Windows& w, int count, std::vector<double>* rnd_ms,
              std::vector<double>* seq_ms) {
  data::Window win;
  uint64_t x = 88172645463325252ull;
  for (int pass = 0; pass < 2; ++pass)
    for (int i = 0; i < count; ++i) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      const int64_t index = pass == 0 ? int64_t(x % uint64_t(w.size())) : i % w.size();
      const auto t0 = std::chrono::steady_clock::now();
      w.Get(index, &win);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
              .count();
      (pass == 0 ? rnd_ms : seq_ms)->push_back(ms);
    }
}

// throughput: `threads` readers, each with its own window, random order; windows per second
double ParallelWindowsPerS(const data::Hdf5Windows& w, int count, int threads) {
  const auto t_par = std::chrono::steady_clock::now();
  {
    std::vector<std::thread> pool;
    for (int th = 0; th < threads; ++th)
      pool.emplace_back([&, th] {
        data::Window local;
        uint64_t y = 0x9E3779B97F4A7C15ull * uint64_t(th + 1);
        for (int i = 0; i < count / threads; ++i) {
          y ^= y << 13, y ^= y >> 7, y ^= y << 17;
          w.Get(int64_t(y % uint64_t(w.size())), &local);
        }
      });
    for (auto& t : pool) t.join();
  }
  const double par_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_par).count();
  return double((count / threads) * threads) / par_s;
}

// `bench data`: times Hdf5Windows::Get and prints the result (text or JSON)
void RunBenchData(const std::vector<std::string>& files, const data::WindowOptions& opts,
                  int count, int threads, bool as_json) {
  auto w = data::Hdf5Windows::Open(files, opts);
  std::vector<double> rnd_ms, seq_ms;
  TimeGets(*w, count, &rnd_ms, &seq_ms);
  const double par_rate = ParallelWindowsPerS(*w, count, threads);
  auto pct = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
  };
  if (as_json) {
    std::printf(
        "{\"windows\": %lld, \"image_size\": %d, \"random_median_ms\": %.4f, "
        "\"random_p99_ms\": %.4f, \"sequential_median_ms\": %.4f, \"sequential_p99_ms\": "
        "%.4f, \"threads\": %d, \"random_windows_per_s\": %.1f}\n",
        static_cast<long long>(w->size()), w->shape().image_size, pct(rnd_ms, 0.5),
        pct(rnd_ms, 0.99), pct(seq_ms, 0.5), pct(seq_ms, 0.99), threads, par_rate);
  } else {
    std::printf(
        "%lld windows (%dx%d)\n  random:     median %.3f ms  p99 %.3f ms\n"
        "  sequential: median %.3f ms  p99 %.3f ms\n  %d threads, random: %.1f windows/s\n",
        static_cast<long long>(w->size()), w->shape().image_size, w->shape().image_size,
        pct(rnd_ms, 0.5), pct(rnd_ms, 0.99), pct(seq_ms, 0.5), pct(seq_ms, 0.99), threads,
        par_rate);
  }
}

// `bench data`: time Hdf5Windows::Get
void AddBenchDataCommand(CLI::App& bench) {
  auto cmd = bench.add_subcommand("data", "time Hdf5Windows::Get (k past frames + l deltas)");
  auto files = std::make_shared<std::vector<std::string>>();
  auto opts = std::make_shared<data::WindowOptions>();
  auto count = std::make_shared<int>(500);
  auto as_json = std::make_shared<bool>(false);
  auto threads = std::make_shared<int>(2);
  cmd->add_option("files", *files, "dataset files")->required();
  cmd->add_option("--threads", *threads, "threads for the throughput run")->capture_default_str();
  cmd->add_option("--split", opts->split, "train|valid|all")->capture_default_str();
  cmd->add_option("--count", *count, "windows to read")->capture_default_str();
  cmd->add_flag("--json", *as_json, "print JSON");
  cmd->callback([=] { RunBenchData(*files, *opts, *count, *threads, *as_json); });
}

}  // namespace

void AddDataCommands(CLI::App& app, CLI::App& bench) {
#ifdef G2P_HAVE_COLLECT
  AddCollectCommand(app);
#endif
  AddDataCommand(app);
  AddBenchDataCommand(bench);
}

}  // namespace g2p::apps
