// `gesture2path study`: the paired evaluation and its report; `gesture2path config`: the resolved
// project config.

#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "g2p/core/config.h"
#include "g2p/eval/study.h"

namespace g2p::apps {

namespace {

// `gesture2path config`: the fully resolved project config (every section, defaults filled in)
void AddConfigCommand(CLI::App& app) {
  auto cmd = app.add_subcommand(
      "config", "print the fully resolved project config (every section, defaults filled in) as "
                "YAML: what a run with these --config files and --set overrides really uses");
  auto cargs = std::make_shared<ConfigArgs>();
  auto out = std::make_shared<std::string>();
  AddConfigOptions(cmd, cargs.get());
  cmd->add_option("--out", *out, "also write it to this file");
  cmd->callback([=] {
    const auto cfg = LoadConfig<eval::ProjectConfig>(cargs->configs, cargs->overrides);
    if (!out->empty()) WriteConfig(cfg, *out);
    std::fputs(ToYaml(cfg).c_str(), stdout);
  });
}

}  // namespace

void AddEvalCommands(CLI::App& app, CLI::App& bench) {
  AddConfigCommand(app);
  auto cmd = app.add_subcommand(
      "study", "run the paired study (held-out participants x gestures x policies x trials) and "
               "write the report (index.html, README.md, summary.json, figures)");
  auto cargs = std::make_shared<ConfigArgs>();
  auto req = std::make_shared<eval::StudyRequest>();
  auto shard = std::make_shared<std::string>("0/1");
  auto policies = std::make_shared<std::string>("mpc,g2p,g2p_paper,g2p_all,expert");
  auto report_only = std::make_shared<bool>(false);
  auto merge = std::make_shared<std::vector<std::string>>();
  AddConfigOptions(cmd, cargs.get(), kDemoConfigs);
  cmd->add_option("--models", req->models_dir, "folder of trained policies: left_right/, circle/, "
                  "follow/, all/ each with best.pt")->required();
  cmd->add_option("--out", req->out_dir, "report folder")->required();
  cmd->add_option("--policies", *policies,
                  "comma list of mpc, g2p, g2p_paper, g2p_all, expert (g2p_all runs only with "
                  "study.multi, g2p_paper only with study.paper_loop)")
      ->capture_default_str();
  cmd->add_option("--shard", *shard, "run trials i, i+n, ... only (i/n), no report")
      ->capture_default_str();
  auto only = cmd->add_flag("--report-only", *report_only,
                            "only rewrite the report from finished trials");
  cmd->add_flag("--overwrite", req->overwrite,
                "replace a study of another config or plan in --out (its trials, figures and "
                "report); the same config resumes without it")
      ->excludes(only);
  cmd->add_flag("--mcap", req->mcap, "also write each trial's MCAP log to --out/mcap/");
  cmd->add_option("--mcap-participants", req->mcap_participants,
                  "only these participants' trials get an MCAP log (default: all)")
      ->delimiter(',');
  cmd->add_option("--merge", *merge,
                  "gather the trials of shard folders (each run with --shard i/n --out DIR_i) "
                  "into --out and write the report (repeatable or several folders)");
  cmd->callback([=] {
    auto cfg = LoadConfig<eval::ProjectConfig>(cargs->configs, cargs->overrides);
    req->policies.clear();
    std::stringstream ss(*policies);
    for (std::string p; std::getline(ss, p, ',');)
      if (!p.empty()) req->policies.push_back(p);
    if (!cfg.study.multi) std::erase(req->policies, std::string("g2p_all"));
    if (!cfg.study.paper_loop) std::erase(req->policies, std::string("g2p_paper"));
    const auto slash = shard->find('/');
    Require(slash != std::string::npos, "--shard expects i/n, got '{}'", *shard);
    req->shard = std::stoi(shard->substr(0, slash));
    req->num_shards = std::stoi(shard->substr(slash + 1));
    req->report = req->num_shards == 1;
    req->config_yaml = ToYaml(cfg);
    if (!merge->empty()) {
      req->report = true;
      const eval::StudyOutcome o = eval::MergeStudy(cfg, *merge, *req);
      std::printf("study --merge: %d trials from %zu folders\n\n%s\n", o.trials, merge->size(),
                  o.headline.c_str());
      std::printf("report: %s/index.html (also README.md, summary.json, figures/)\n",
                  req->out_dir.c_str());
      return;
    }
    std::unique_ptr<OutputLock> lock;  // RunStudy takes its own
    if (*report_only)
      lock = eval::GuardStudyFolder(*req, eval::MakeTrials(cfg.study, req->policies));
    const eval::StudyOutcome o =
        *report_only ? eval::WriteReport(cfg, *req) : eval::RunStudy(cfg, *req);
    if (!*report_only)
      std::printf("study: %d trials (%d run now, %d resumed) in %.0f s\n", o.trials, o.run_now,
                  o.resumed, o.seconds);
    if (req->report) {
      std::printf("\n%s\n", o.headline.c_str());
      std::printf("report: %s/index.html (also README.md, summary.json, figures/)\n",
                  req->out_dir.c_str());
      if (o.replay_bytes > 0)
        std::printf("replay: %s/replay.html (%.1f MB)\n", req->out_dir.c_str(), o.replay_bytes / 1e6);
    }
    if (req->mcap) std::printf("mcap logs: %s/mcap/\n", req->out_dir.c_str());
  });
  (void)bench;
}

}  // namespace g2p::apps
