#include "g2p/eval/study.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/log.h"
#include "g2p/core/config.h"
#include "g2p/core/percentile.h"
#include "g2p/core/progress.h"
#include "g2p/core/rng.h"
#include "g2p/eval/policies.h"
#include "g2p/eval/trace.h"
#include "g2p/policy/episode.h"
#include "g2p/sim/person.h"

namespace g2p::eval {
namespace fs = std::filesystem;
namespace {


std::string ShardFile(const std::string& out_dir, int shard) {
  return (fs::path(out_dir) / "trials" / fmt::format("shard_{}.jsonl", shard)).string();
}

}  // namespace

std::map<int, nlohmann::json> ReadTrialResults(const std::string& out_dir) {
  std::map<int, nlohmann::json> done;
  const fs::path dir = fs::path(out_dir) / "trials";
  if (!fs::exists(dir)) return done;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".jsonl") continue;
    std::ifstream in(entry.path());
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      try {
        auto j = nlohmann::json::parse(line);
        const int index = j.at("index").get<int>();  // before the move below
        done[index] = std::move(j);
      } catch (const std::exception& e) {
        log::warn("{}: skipping an unreadable line (an interrupted run?): {}",
                  entry.path().string(), e.what());
      }
    }
  }
  return done;
}

namespace {

// the checkpoint a Gesture2Path family loads: <models_dir>/<model>/<best.pt | study.checkpoint>
std::string CheckpointPath(const std::string& models_dir, const std::string& model,
                           const PolicyFamily& family, const ProjectConfig& config) {
  return (fs::path(models_dir) / model / CheckpointFile(family, config)).string();
}

std::map<int, nlohmann::json> ReadFinished(const std::string& out_dir) {
  return ReadTrialResults(out_dir);
}

int CountLines(const std::string& path) {
  std::ifstream in(path);
  return static_cast<int>(std::count(std::istreambuf_iterator<char>(in), {}, '\n'));
}

std::vector<double> Flatten(const std::vector<Eigen::Vector2d>& pts, int stride) {
  std::vector<double> out;
  for (size_t i = 0; i < pts.size(); i += stride) out.insert(out.end(), {pts[i].x(), pts[i].y()});
  if (!pts.empty() && (pts.size() - 1) % stride != 0)
    out.insert(out.end(), {pts.back().x(), pts.back().y()});
  return out;
}

// answer heads: the gesture head's reading at each prediction, {"t": [s], "<class>": [p]}
// (probabilities to 3 decimals); null for the other policies
nlohmann::ordered_json HeadTrace(const policy::EpisodeLog& log) {
  nlohmann::ordered_json j;
  for (const auto& p : log.predictions) {
    if (p.answer_probs.empty()) continue;
    j["t"].push_back(std::round(p.t * 100) / 100);
    for (size_t c = 0; c < p.answer_probs.size(); ++c)
      j[std::string(InfoOf(sim::Gesture(c)).name)].push_back(
          std::round(p.answer_probs[c] * 1000) / 1000);
  }
  return j;
}

// the policies of one worker, built on first use
class PolicyCache {
 public:
  PolicyCache(const ProjectConfig& config, std::string models_dir)
      : config_(config), models_dir_(std::move(models_dir)) {}
  policy::Policy& Get(const TrialSpec& spec) {
    const std::string key = spec.policy + "/" + spec.model;
    auto it = policies_.find(key);
    if (it != policies_.end()) return *it->second;
    const PolicyFamily& family = FindPolicyFamily(spec.policy);
    std::string path;
    if (family.trained) {
      path = CheckpointPath(models_dir_, spec.model, family, config_);
      Require(fs::exists(path), "study: policy '{}' needs the checkpoint '{}' (train it with "
              "`gesture2path train --gestures ... --out {}`)", spec.policy, path,
              (fs::path(models_dir_) / spec.model).string());
    }
    return *(policies_[key] = MakePolicy(config_, spec.policy, path));
  }

 private:
  const ProjectConfig& config_;
  std::string models_dir_;
  std::map<std::string, std::unique_ptr<policy::Policy>> policies_;
};

// the trial's file name under replay/ and mcap/
std::string TrialName(const TrialSpec& spec) {
  return fmt::format("{}_{}_p{}_t{}", spec.policy, sim::GestureName(spec.gesture),
                     spec.participant, spec.trial);
}

bool WantsMcap(const StudyRequest& request, const TrialSpec& spec) {
  return request.mcap && (request.mcap_participants.empty() ||
                          std::count(request.mcap_participants.begin(),
                                     request.mcap_participants.end(), spec.participant) > 0);
}

// the replay viewer's trial and the MCAP log, when this trial has either
void WriteTrace(EpisodeTrace& trace, const policy::EpisodeLog& log, const MeasuredEpisode& m,
                const TrialSpec& spec, const StudyRequest& request, bool replay) {
  trace.Finish(log, m.verdict, m.metrics);
  trace.title = fmt::format("{} / {} / participant {} / trial {}", spec.policy,
                            sim::GestureName(spec.gesture), spec.participant, spec.trial);
  trace.info = {{"policy", spec.policy}, {"gesture", std::string(sim::GestureName(spec.gesture))},
                {"participant", spec.participant}, {"trial", spec.trial}, {"seed", spec.seed},
                {"index", spec.index}};
  const fs::path out(request.out_dir);
  if (replay)
    WriteFileAtomic((out / "replay" / (TrialName(spec) + ".json")).string(),
                    ReplayJson(trace).dump());
  if (WantsMcap(request, spec)) WriteMcap(trace, (out / "mcap" / (TrialName(spec) + ".mcap")).string());
}

nlohmann::ordered_json RunTrial(sim::World& world, policy::Policy& pol, const ProjectConfig& config,
                                const TrialSpec& spec, const StudyRequest& request) {
  const std::string& out_dir = request.out_dir;
  const sim::Scenario scenario = sim::MakeScenario(config.scenario, config.sim.room, spec.gesture,
                                                   spec.participant, config.study.Pool(), spec.seed);
  // the first trial of participant 0 is the example of its (policy, gesture): keep its frames
  const bool example = spec.participant == 0 && spec.trial == 0;
  policy::EpisodeOptions options;
  options.max_time_s = config.policy.max_episode_s;
  options.frame_stride = example ? 1 : 0;
  const bool replay = spec.participant < config.study.replay_participants && spec.trial == 0;
  std::unique_ptr<EpisodeTrace> trace;
  if (replay || WantsMcap(request, spec)) {
    trace = std::make_unique<EpisodeTrace>(
        world, TraceOptions{.frame_stride = config.study.trace_frame_stride, .pose_stride = 2});
    options.on_step = trace->Recorder();
  }
  const policy::EpisodeLog log = policy::RunEpisode(world, pol, scenario, spec.seed, options);
  const MeasuredEpisode measured = MeasureEpisode(log, world, config);
  if (trace) WriteTrace(*trace, log, measured, spec, request, replay);
  const judge::JudgeInput& in = measured.input;
  const judge::Verdict& verdict = measured.verdict;
  const EpisodeMetrics& m = measured.metrics;

  const std::string name = fmt::format("{}_{}", spec.policy, sim::GestureName(spec.gesture));
  if (example) {
    const fs::path fig = fs::path(out_dir) / "figures";
    policy::WriteEpisodePng((fig / ("episode_" + name + ".png")).string(), log, world.layout(),
                            fmt::format("{} / {}: {}", spec.policy, sim::GestureName(spec.gesture),
                                        verdict.answered ? "answered" : "not answered"));
    const Image strip = policy::CameraStrip(log, config.study.strip_frames, 3);
    if (strip.width > 0) WritePng((fig / ("strip_" + name + ".png")).string(), strip);
  }
  std::vector<Eigen::Vector2d> path, person;
  std::vector<double> net_ms, cycle_ms;
  for (const auto& s : log.steps) {
    path.push_back(s.X_WR.translation());
    if (s.predicted) net_ms.push_back(s.net_ms);
    cycle_ms.push_back(s.cycle_ms);
  }
  for (const Pose2& p : log.truth.person()) person.push_back(p.translation());
  nlohmann::ordered_json j;
  j["index"] = spec.index;
  j["policy"] = spec.policy;
  j["model"] = spec.model;
  j["gesture"] = std::string(sim::GestureName(spec.gesture));
  j["participant"] = spec.participant;
  j["trial"] = spec.trial;
  j["order"] = spec.order;
  j["seed"] = spec.seed;
  j["metrics"] = ToJson(m);
  j["verdict"] = judge::ToJson(verdict);
  j["answer"] = std::string(judge::AnswerOf(in, verdict, config.judge));
  if (log.latched_answer >= 0)  // answer heads only: the answer the policy latched, and when
    j["latched"] = {{"answer", std::string(InfoOf(sim::Gesture(log.latched_answer)).name)},
                    {"t_s", log.latched_s}};
  if (log.first_latched_answer > 0 && log.first_latched_answer != log.latched_answer)
    j["latched"]["first"] = std::string(InfoOf(sim::Gesture(log.first_latched_answer)).name);
  if (spec.gesture == sim::Gesture::kNone)  // which motion that is not a gesture the person made
    j["distractor"] = std::string(sim::DistractorName(scenario.distractor));
  j["onset_s"] = in.gesture_start_s;
  j["timed_out"] = log.timed_out;
  j["fallback_reasons"] = log.fallback_reasons;
  j["net_ms_p50"] = Percentile(net_ms, 0.5);
  j["cycle_ms_p99"] = Percentile(cycle_ms, 0.99);
  j["start"] = {scenario.start.x, scenario.start.y, scenario.start.theta};
  j["goal"] = {scenario.goal.x(), scenario.goal.y()};
  j["person"] = {scenario.person.x, scenario.person.y, scenario.person.theta};
  j["path"] = Flatten(path, 3);
  j["person_path"] = Flatten(person, 5);
  if (auto head = HeadTrace(log); !head.is_null()) j["head"] = std::move(head);
  return j;
}

void RunShard(const ProjectConfig& config, const StudyRequest& request,
              const std::vector<TrialSpec>& trials, int shard, int num_shards, bool progress) {
  const auto done = ReadFinished(request.out_dir);
  std::vector<const TrialSpec*> todo;
  for (const auto& t : trials)
    if (t.index % num_shards == shard && !done.count(t.index)) todo.push_back(&t);
  if (todo.empty()) return;
  sim::World world = sim::World::Create(config.sim);
  PolicyCache cache(config, request.models_dir);
  const std::string file = ShardFile(request.out_dir, shard);
  MakeDirs(fs::path(file).parent_path().string());
  std::ofstream out(file, std::ios::app);
  Require(bool(out), "study: cannot append to '{}'", file);
  std::unique_ptr<Progress> bar;
  if (progress) bar = std::make_unique<Progress>("study", static_cast<int64_t>(todo.size()), "trials");
  for (const TrialSpec* t : todo) {
    const auto j = RunTrial(world, cache.Get(*t), config, *t, request);
    // one line per trial, flushed: a killed run loses at most the trial in flight
    out << j.dump() << "\n";
    out.flush();
    if (bar) bar->Increment(fmt::format("{} {}", t->policy, sim::GestureName(t->gesture)));
  }
}

// a finished trial that is not the plan's trial of its index: "trial 3 is mpc/left/participant
// 0/trial 0 there, g2p/left/... now" ("" when it is)
std::string PlanMismatch(const nlohmann::json& j, const std::vector<TrialSpec>& plan, int index) {
  auto describe = [](const std::string& policy, const std::string& gesture, int participant,
                     int trial) {
    return fmt::format("{}/{} participant {} trial {}", policy, gesture, participant, trial);
  };
  const std::string there =
      describe(j.value("policy", "?"), j.value("gesture", "?"), j.value("participant", -1),
               j.value("trial", -1));
  if (index < 0 || index >= int(plan.size()))
    return fmt::format("trial {} ({}) is not in this plan of {} trials", index, there,
                       plan.size());
  const TrialSpec& t = plan[size_t(index)];
  const std::string now =
      describe(t.policy, std::string(sim::GestureName(t.gesture)), t.participant, t.trial);
  if (there == now && j.value("seed", uint64_t(0)) == t.seed) return "";
  return fmt::format("trial {} is {} there, {} now", index, there, now);
}

// the study's own contents of a report folder (what --overwrite removes)
void RemoveStudy(const std::string& out_dir) {
  for (const char* name :
       {"trials", "figures", "replay", "mcap", "index.html", "replay.html", "README.md",
        "summary.json", "config.yaml"})
    fs::remove_all(fs::path(out_dir) / name);
}

}  // namespace

std::unique_ptr<OutputLock> GuardStudyFolder(const StudyRequest& request,
                                             const std::vector<TrialSpec>& plan) {
  auto lock = std::make_unique<OutputLock>(request.out_dir, OutputKind::kFolder);
  for (const char* sub : {"", "trials", "figures", "replay", "mcap"})
    RemoveStaleTemps((fs::path(request.out_dir) / sub).string());
  if (request.overwrite) {
    RemoveStudy(request.out_dir);
    return lock;
  }
  const fs::path yaml = fs::path(request.out_dir) / "config.yaml";
  if (!request.config_yaml.empty() && fs::exists(yaml) &&
      ReadFile(yaml.string()) != request.config_yaml) {
    auto was =
        g2p::ToJson(ParseConfigString<ProjectConfig>(ReadFile(yaml.string()), yaml.string()));
    auto now =
        g2p::ToJson(ParseConfigString<ProjectConfig>(request.config_yaml, "this run's config"));
    was["study"].erase("workers"), now["study"].erase("workers");
    const std::string diff = DescribeConfigDiff(was, now);
    Require(diff.empty(),
            "study: {} holds a study of another config ({}); pass --overwrite to replace it, or "
            "choose another --out",
            request.out_dir, diff);
  }
  for (const auto& [index, trial] : ReadTrialResults(request.out_dir)) {
    const std::string mismatch = PlanMismatch(trial, plan, index);
    Require(mismatch.empty(),
            "study: {} holds trials of another plan ({}: another --policies or config?); pass "
            "--overwrite to replace them, or choose another --out",
            request.out_dir, mismatch);
  }
  return lock;
}

MeasuredEpisode Measure(judge::JudgeInput input, std::vector<double> speeds,
                        const ProjectConfig& config) {
  MeasuredEpisode out;
  out.input = std::move(input);
  out.verdict = judge::Judge(out.input, config.judge);
  out.speeds = std::move(speeds);
  out.speeds.resize(out.input.robot.t.size(), out.speeds.empty() ? 0.0 : out.speeds.back());
  out.metrics = ComputeMetrics(out.input, out.verdict, out.speeds, config.metrics, config.judge);
  return out;
}

MeasuredEpisode MeasureEpisode(const policy::EpisodeLog& log, const sim::World& world,
                               const ProjectConfig& config) {
  std::vector<double> speeds;
  for (const auto& s : log.steps) speeds.push_back(s.velocity.v);
  return Measure(policy::JudgeInputOf(log, world), std::move(speeds), config);
}

std::string ModelFor(const std::string& policy, sim::Gesture gesture) {
  const PolicyFamily& family = FindPolicyFamily(policy);
  if (family.multi_model) return "all";
  if (!family.trained) return "";
  return std::string(InfoOf(gesture).model);
}

std::vector<TrialSpec> MakeTrials(const StudySection& study, const std::vector<std::string>& policies) {
  for (const auto& p : policies) FindPolicyFamily(p);  // throws naming the known ones
  std::vector<TrialSpec> out;
  for (int participant = 0; participant < study.participants; ++participant) {
    // counterbalancing: each participant meets the policy blocks in their own order
    std::vector<std::string> order = policies;
    Rng rng = Rng::Stream(study.seed, "order", participant);
    rng.Shuffle(order.begin(), order.end());
    for (size_t block = 0; block < order.size(); ++block) {
      for (sim::Gesture g : StudyGestures()) {
        const int n = TrialsOf(FindPolicyFamily(order[block]), study)[g];
        for (int trial = 0; trial < n; ++trial) {
          TrialSpec t;
          t.index = static_cast<int>(out.size());
          t.policy = order[block];
          t.model = ModelFor(t.policy, g);
          t.gesture = g;
          t.participant = participant;
          t.trial = trial;
          t.order = static_cast<int>(block);
          t.seed = Rng::Stream(study.seed, "trial",
                               uint64_t(participant * 8 + static_cast<int>(g)) * 1000 + trial)
                       .NextU64();
          out.push_back(t);
        }
      }
    }
  }
  return out;
}

StudyOutcome RunStudy(const ProjectConfig& config, const StudyRequest& request) {
  Require(!request.out_dir.empty(), "study: --out is required");
  Require(request.num_shards >= 1 && request.shard >= 0 && request.shard < request.num_shards,
          "study: bad shard {}/{}", request.shard, request.num_shards);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<TrialSpec> trials = MakeTrials(config.study, request.policies);
  // the checkpoints must exist before anything runs
  std::set<std::string> checkpoints;
  for (const auto& t : trials)
    if (!t.model.empty())
      checkpoints.insert(
          CheckpointPath(request.models_dir, t.model, FindPolicyFamily(t.policy), config));
  for (const auto& path : checkpoints)
    Require(fs::exists(path), "study: missing checkpoint '{}' for the '{}' policy", path,
            fs::path(path).parent_path().filename().string());
  const auto lock = GuardStudyFolder(request, trials);
  MakeDirs((fs::path(request.out_dir) / "figures").string());
  MakeDirs((fs::path(request.out_dir) / "trials").string());
  if (!request.config_yaml.empty())
    WriteFileAtomic((fs::path(request.out_dir) / "config.yaml").string(), request.config_yaml);
  const int resumed = static_cast<int>(ReadFinished(request.out_dir).size());

  // a registered policy (a Python callable) lives in this process only: no forked workers
  bool in_process = false;
  for (const auto& p : request.policies) in_process |= FindPolicyFamily(p).registered;
  if (in_process && config.study.workers > 1 && request.num_shards <= 1)
    log::info("study: one worker (a registered policy runs in this process)");
  const int workers = request.num_shards > 1 || in_process ? 1 : config.study.workers;
  if (workers <= 1) {
    RunShard(config, request, trials, request.shard, request.num_shards, request.progress);
  } else {
    // fork the workers before any renderer or network exists in this process
    std::vector<pid_t> children;
    for (int w = 0; w < workers; ++w) {
      const pid_t pid = ::fork();
      Require(pid >= 0, "study: fork failed");
      if (pid == 0) {
        int code = 0;
        try {
          RunShard(config, request, trials, w, workers, false);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "gesture2path: study worker %d: %s\n", w, e.what());
          code = 1;
        }
        std::fflush(stderr);
        ::_exit(code);
      }
      children.push_back(pid);
    }
    // one progress bar for all workers: count the finished lines
    Progress bar("study", static_cast<int64_t>(trials.size()), "trials");
    std::vector<bool> running(workers, true);
    int failed = 0, alive = workers;
    while (alive > 0) {
      for (int w = 0; w < workers; ++w) {
        if (!running[w]) continue;
        int status = 0;
        if (::waitpid(children[w], &status, WNOHANG) == children[w]) {
          running[w] = false;
          --alive;
          if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
        }
      }
      int finished = 0;
      for (int w = 0; w < workers; ++w) finished += CountLines(ShardFile(request.out_dir, w));
      bar.Update(finished);
      if (alive > 0) std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    bar.Finish();
    Require(failed == 0, "study: {} of {} workers failed (see their messages above); rerun the "
            "same command to resume", failed, workers);
  }
  StudyOutcome outcome;
  if (request.report) outcome = WriteReport(config, request);
  outcome.trials = static_cast<int>(trials.size());
  outcome.resumed = resumed;
  outcome.run_now = static_cast<int>(ReadFinished(request.out_dir).size()) - resumed;
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

StudyOutcome MergeStudy(const ProjectConfig& config, const std::vector<std::string>& shard_dirs,
                        const StudyRequest& request) {
  Require(!shard_dirs.empty(), "study --merge: no shard folders");
  Require(!request.out_dir.empty(), "study --merge: --out is required");
  const std::vector<TrialSpec> plan = MakeTrials(config.study, request.policies);
  std::map<int, nlohmann::json> merged;
  for (const auto& dir : shard_dirs) {
    const fs::path cfg = fs::path(dir) / "config.yaml";
    Require(fs::exists(cfg), "study --merge: '{}' has no config.yaml (not a study folder?)", dir);
    Require(request.config_yaml.empty() || ReadFile(cfg.string()) == request.config_yaml,
            "study --merge: '{}' was run with another config than this command's (compare its "
            "config.yaml with `gesture2path config ...`)", dir);
    for (auto& [index, trial] : ReadTrialResults(dir)) {
      const auto [it, inserted] = merged.emplace(index, trial);
      Require(inserted || it->second == trial,
              "study --merge: trial {} differs between '{}' and an earlier folder", index, dir);
    }
  }
  int missing = 0;
  for (const auto& t : plan) missing += merged.count(t.index) ? 0 : 1;
  Require(missing == 0, "study --merge: {} of the plan's {} trials are in none of the folders "
          "(a shard not finished? rerun it with the same --shard and --out)", missing, plan.size());
  Require(merged.size() == plan.size(), "study --merge: the folders hold {} trials, the plan {} "
          "(another --policies or config?)", merged.size(), plan.size());
  const auto lock = GuardStudyFolder(request, plan);
  MakeDirs((fs::path(request.out_dir) / "trials").string());
  MakeDirs((fs::path(request.out_dir) / "figures").string());
  std::string lines;
  for (const auto& [index, trial] : merged) lines += trial.dump() + "\n";
  WriteFileAtomic((fs::path(request.out_dir) / "trials" / "merged.jsonl").string(), lines);
  if (!request.config_yaml.empty())
    WriteFileAtomic((fs::path(request.out_dir) / "config.yaml").string(), request.config_yaml);
  // the example figures, replay trials and logs of a trial are written where the trial ran:
  // copy them from the shards
  for (const auto& dir : shard_dirs) {
    if (fs::exists(fs::path(dir) / "figures"))
      for (const auto& e : fs::directory_iterator(fs::path(dir) / "figures"))
        if (e.path().filename().string().starts_with("episode_") ||
            e.path().filename().string().starts_with("strip_"))
          fs::copy_file(e.path(), fs::path(request.out_dir) / "figures" / e.path().filename(),
                        fs::copy_options::overwrite_existing);
    for (const char* sub : {"replay", "mcap"}) {
      if (!fs::exists(fs::path(dir) / sub)) continue;
      MakeDirs((fs::path(request.out_dir) / sub).string());
      for (const auto& e : fs::directory_iterator(fs::path(dir) / sub))
        fs::copy_file(e.path(), fs::path(request.out_dir) / sub / e.path().filename(),
                      fs::copy_options::overwrite_existing);
    }
  }
  StudyOutcome outcome = WriteReport(config, request);
  outcome.trials = static_cast<int>(plan.size());
  outcome.resumed = static_cast<int>(plan.size());
  return outcome;
}

}  // namespace g2p::eval
