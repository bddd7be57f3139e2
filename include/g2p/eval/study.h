#pragma once
/// The study (paper sections IV-C and V) in simulation: evaluation participants x gestures x
/// policies x trials, paired by seed, measured by EpisodeMetrics, tested with paired t-tests and
/// repeated-measures ANOVA, and written up as a report.
///
///   gesture2path study --config configs/demo.yaml --models runs/ --out report/
///
/// Policies (g2p/eval/policies.h): "mpc" (the baseline), "g2p" (the paper's three Gesture2Path
/// policies: models left_right/ for left and right, circle/ and follow/, with policy.g2p's loop),
/// "g2p_paper" (the same networks with the paper's loop and best.pt), "g2p_all" (one
/// multi-gesture policy, models all/, the paper's future work) and "expert" (the scripted
/// teleoperator, the upper bound). Trial t of participant p and gesture g uses the same scenario seed
/// Rng::Stream(study.seed, "trial", (p * 8 + g) * 1000 + t) for every policy, so comparisons
/// are paired; the order of the policy blocks is shuffled per participant (recorded, as in the
/// paper's counterbalancing; in simulation it cannot matter).
///
/// Outputs in `out/`: trials/shard_<i>.jsonl (one line per finished trial; a rerun skips the
/// finished ones, so an interrupted study resumes), summary.json, README.md, index.html,
/// figures/*.png, replay.html (the browser replay viewer of the trials in replay/*.json:
/// study.replay_participants) and, with --mcap, mcap/<policy>_<gesture>_p<i>_t<j>.mcap. Missing or censored values: a trial that never commits (legibility), never
/// departs (latency) or never reaches the goal (duration) counts as the episode time limit in the
/// participant means used by the tests, and the report says how many were censored.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "g2p/core/output_guard.h"
#include "g2p/eval/project_config.h"
#include "g2p/policy/episode.h"

namespace g2p::eval {

/// An episode's judge input, verdict and metrics, and the executed forward speeds they used.
struct MeasuredEpisode {
  judge::JudgeInput input;
  judge::Verdict verdict;
  EpisodeMetrics metrics;
  std::vector<double> speeds;  // one per trajectory sample (the last one held)
};
/// The judge and the metrics of a judge input with the executed speeds (a shorter list is padded
/// with its last value, an empty one with 0).
MeasuredEpisode Measure(judge::JudgeInput input, std::vector<double> speeds,
                        const ProjectConfig& config);
/// Measure() of an episode log (speeds from its steps).
MeasuredEpisode MeasureEpisode(const policy::EpisodeLog& log, const sim::World& world,
                               const ProjectConfig& config);

struct TrialSpec {
  int index = 0;             // position in the full trial list
  std::string policy;        // mpc | g2p | g2p_paper | g2p_all | expert
  std::string model;         // model folder under --models ("" for mpc and expert)
  sim::Gesture gesture = sim::Gesture::kLeft;
  int participant = 0;       // evaluation pool id
  int trial = 0;
  int order = 0;             // position of the policy block in the participant's session
  uint64_t seed = 0;         // scenario seed (same for all policies: paired)
};

/// Every trial of the study, in a fixed order. `policies` lists the families to run.
std::vector<TrialSpec> MakeTrials(const StudySection& study, const std::vector<std::string>& policies);

/// The model folder a Gesture2Path family uses for a gesture ("left_right", "circle", "follow",
/// "all"; "" for mpc and expert).
std::string ModelFor(const std::string& policy, sim::Gesture gesture);

struct StudyRequest {
  std::string models_dir;               // holds <model>/best.pt
  std::string out_dir;
  std::vector<std::string> policies = {"mpc", "g2p", "g2p_paper", "g2p_all", "expert"};
  int shard = 0, num_shards = 1;        // run only trials with index % n == shard (0/1: all,
                                        // forked over study.workers processes)
  bool report = true;                   // write the report after the trials
  bool progress = true;
  std::string config_yaml;              // the resolved config, written to out/config.yaml
  bool overwrite = false;               // replace a study of another config or plan in out_dir
                                        // (its trials, figures and report are removed first)
  bool mcap = false;                    // write each trial's MCAP log to out/mcap/
  std::vector<int> mcap_participants;   // only these participants' trials (empty: all)
};

/// Guards the report folder of RunStudy and MergeStudy (both call it; `study --report-only` too):
/// takes the folder's OutputLock, removes stale temporary files, and refuses a folder that holds
/// a study of another config (config.yaml differs from request.config_yaml in more than
/// study.workers; the message lists the keys) or of another plan (a finished trial whose policy,
/// gesture, participant, trial or seed is not the plan's: another --policies) unless
/// request.overwrite, which removes its trials, figures and report first. The same config
/// resumes. Returns the lock; hold it while writing.
std::unique_ptr<OutputLock> GuardStudyFolder(const StudyRequest& request,
                                             const std::vector<TrialSpec>& plan);

struct StudyOutcome {
  int trials = 0, run_now = 0, resumed = 0;
  double seconds = 0;
  nlohmann::ordered_json summary;  // summary.json (when the report was written)
  std::string headline;            // the headline table (Markdown)
  size_t replay_bytes = 0;         // size of replay.html (0: none written)
};

/// Runs (or resumes) the study and writes the report. Throws g2p::Error on bad input (a missing
/// model, a checkpoint whose image size differs from sim.camera.resolution, ...).
StudyOutcome RunStudy(const ProjectConfig& config, const StudyRequest& request);

/// `study --merge DIR ...`: the trials of studies run as shards in separate folders (`--shard i/n
/// --out DIR_i`, e.g. one per machine) gathered into request.out_dir/trials and reported, as one
/// process would have. Throws g2p::Error naming the folder when its config.yaml differs from
/// `config`, when two folders disagree on a trial, or when trials of the plan are missing.
StudyOutcome MergeStudy(const ProjectConfig& config, const std::vector<std::string>& shard_dirs,
                        const StudyRequest& request);

/// Every finished trial under out_dir/trials/*.jsonl, by trial index (a torn last line of a killed
/// run is skipped with a warning).
std::map<int, nlohmann::json> ReadTrialResults(const std::string& out_dir);

/// Reads every trials/*.jsonl under out_dir and writes summary.json, README.md, index.html and
/// the figures. Returns the summary.
StudyOutcome WriteReport(const ProjectConfig& config, const StudyRequest& request);

}  // namespace g2p::eval
