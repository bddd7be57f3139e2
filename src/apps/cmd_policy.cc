// `gesture2path run`: one closed-loop episode of a policy, with its log, verdict and pictures.

#include <fmt/ranges.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/output_guard.h"
#include "g2p/eval/metrics.h"
#include "g2p/eval/policies.h"
#include "g2p/eval/project_config.h"
#include "g2p/eval/study.h"
#include "g2p/eval/trace.h"
#include "g2p/policy/bench.h"
#include "g2p/policy/episode.h"

namespace g2p::apps {
namespace {
namespace fs = std::filesystem;

struct RunArgs {
  std::string policy = "mpc";
  std::string model;
  std::string scenario = "left";
  std::string pool = "eval";
  int participant = 0;
  uint64_t seed = 1;
  std::string out;
  std::string mcap;  // also write the episode as an MCAP log here
  bool overwrite = false;
};

// --mcap's folder must exist and a finished log stays unless --overwrite (checked before the
// episode runs, so a typo costs nothing)
void CheckMcapPath(const RunArgs& a) {
  if (a.mcap.empty()) return;
  const fs::path p(a.mcap);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  Require(fs::is_directory(dir), "--mcap '{}': the folder '{}' does not exist", a.mcap, dir.string());
  RefuseOverwrite(a.mcap, fs::exists(p), a.overwrite, "an MCAP log");
}

void RunOne(const ConfigArgs& cargs, const RunArgs& a) {
  const auto cfg = LoadConfig<eval::ProjectConfig>(cargs.configs, cargs.overrides);
  // one writer per folder; an episode written before stays unless --overwrite
  const OutputLock lock(a.out, OutputKind::kFolder);
  RemoveStaleTemps(a.out);
  RefuseOverwrite(a.out, fs::exists(fs::path(a.out) / "episode.json"), a.overwrite,
                  "an episode (episode.json, verdict.json)");
  CheckMcapPath(a);
  const std::unique_ptr<policy::Policy> pol = eval::MakePolicy(cfg, a.policy, a.model);
  const sim::Gesture gesture = sim::ParseGesture(a.scenario);
  const sim::Pool pool = sim::ParsePool(a.pool);
  sim::World world = sim::World::Create(cfg.sim);
  const sim::Scenario scenario =
      sim::MakeScenario(cfg.scenario, cfg.sim.room, gesture, a.participant, pool, a.seed);
  policy::EpisodeOptions options;
  options.max_time_s = cfg.policy.max_episode_s;
  options.frame_stride = 1;
  eval::EpisodeTrace trace(world, {.frame_stride = 1, .pose_stride = 1});
  options.on_step = trace.Recorder();
  const policy::EpisodeLog log = policy::RunEpisode(world, *pol, scenario, a.seed, options);
  const eval::MeasuredEpisode measured = eval::MeasureEpisode(log, world, cfg);
  trace.Finish(log, measured.verdict, measured.metrics);
  const judge::Verdict& verdict = measured.verdict;
  const eval::EpisodeMetrics& metrics = measured.metrics;

  // outputs: log, verdict + metrics, top-down picture, camera strip, the resolved config
  const fs::path out(a.out);
  MakeDirs(out.string());
  WriteConfig(cfg, (out / "config.yaml").string());
  WriteFileAtomic((out / "episode.json").string(), policy::ToJson(log).dump(1) + "\n");
  nlohmann::ordered_json v;
  v["verdict"] = judge::ToJson(verdict);
  v["metrics"] = eval::ToJson(metrics);
  WriteFileAtomic((out / "verdict.json").string(), v.dump(2) + "\n");
  const std::string title = fmt::format("{} / {} / participant {} / seed {}: {}", a.policy,
                                        a.scenario, a.participant, a.seed,
                                        verdict.passed ? "passed" : verdict.reason);
  policy::WriteEpisodePng((out / "top_down.png").string(), log, world.layout(), title);
  trace.title = title;
  trace.info = {{"policy", a.policy}, {"gesture", a.scenario}, {"participant", a.participant},
                {"trial", 0}, {"seed", a.seed}};
  eval::WriteReplayHtml((out / "replay.html").string(), {eval::ReplayJson(trace)}, title);
  if (!a.mcap.empty()) eval::WriteMcap(trace, a.mcap);
  const Image strip = policy::CameraStrip(log, 8, 3);
  if (strip.width > 0) WritePng((out / "camera_strip.png").string(), strip);
  std::printf("%s %s: %s (score %.2f), goal %s, collisions %d, min clearance %.2f m, "
              "duration %.1f s\n",
              a.policy.c_str(), a.scenario.c_str(), verdict.answered ? "answered" : "not answered",
              verdict.score, verdict.goal_reached ? "reached" : "not reached", verdict.collisions,
              verdict.min_person_clearance_m, log.steps.back().t);
  if (!log.fallback_reasons.empty())
    std::printf("  fallbacks: %s\n", fmt::format("{}", fmt::join(log.fallback_reasons, ", ")).c_str());
  std::printf("wrote %s/{episode.json, verdict.json, top_down.png, camera_strip.png, replay.html, "
              "config.yaml}%s%s\n", a.out.c_str(), a.mcap.empty() ? "" : " and ", a.mcap.c_str());
}

}  // namespace

void AddPolicyCommands(CLI::App& app, CLI::App& bench) {
  auto cmd = app.add_subcommand("run", "run one closed-loop episode of a policy and judge it");
  auto cargs = std::make_shared<ConfigArgs>();
  auto a = std::make_shared<RunArgs>();
  AddConfigOptions(cmd, cargs.get(), kDemoConfigs);
  cmd->add_option("--policy", a->policy,
                  "mpc (the baseline) | g2p (policy.g2p's loop) | g2p_paper (the paper's loop) | "
                  "g2p_all | expert")
      ->capture_default_str();
  cmd->add_option("--model", a->model,
                  "Gesture2Path checkpoint (best.pt, last.pt) for the g2p* policies");
  cmd->add_option("--scenario,--gesture", a->scenario, "none | circle | follow | left | right")
      ->capture_default_str();
  cmd->add_option("--participant", a->participant, "participant id")->capture_default_str();
  cmd->add_option("--pool", a->pool, "participant pool: eval (held out) | train")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "scenario seed")->capture_default_str();
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->add_option("--mcap", a->mcap,
                  "also write the episode as an MCAP log (Foxglove schemas) to this file");
  cmd->add_flag("--overwrite", a->overwrite, "replace an episode (and --mcap log) written before");
  cmd->callback([=] { RunOne(*cargs, *a); });

  auto b = bench.add_subcommand("policy", "time one full Gesture2Path cycle (network + MPC)");
  auto bo = std::make_shared<policy::PolicyBenchOptions>();
  auto json = std::make_shared<bool>(false);
  b->add_flag("--json", *json, "print one JSON object");
  b->add_option("--resolution", bo->resolution, "camera and grid side")->capture_default_str();
  b->add_option("--k", bo->k, "history length")->capture_default_str();
  b->add_option("--steps", bo->steps, "timed cycles")->capture_default_str();
  b->add_option("--threads", bo->threads, "torch threads")->capture_default_str();
  b->callback([=] {
    const policy::PolicyBenchResult r = policy::BenchPolicy(*bo);
    if (*json) {
      std::printf("%s\n", r.ToJson().c_str());
    } else {
      std::printf("policy cycle at %dx%d, k=%d: p50 %.2f ms, p99 %.2f ms (net p50 %.2f ms, mpc "
                  "p50 %.2f ms)\n", r.resolution, r.resolution, r.k, r.cycle_ms_p50,
                  r.cycle_ms_p99, r.net_ms_p50, r.mpc_ms_p50);
    }
  });
}

}  // namespace g2p::apps
