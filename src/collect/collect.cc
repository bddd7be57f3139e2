#include "g2p/collect/collect.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

#include "g2p/core/canvas.h"
#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/log.h"
#include "g2p/core/output_guard.h"
#include "g2p/core/progress.h"
#include "g2p/core/rng.h"
#include "g2p/expert/truth.h"
#include "g2p/policy/episode.h"
#include "g2p/policy/expert_policy.h"

namespace g2p::collect {

using data::DatasetWriter;
using data::DemoInfo;
using data::Episode;
using data::ListDemos;
using data::ReadEpisode;
using data::WriteDataset;

namespace fs = std::filesystem;

namespace {

nlohmann::ordered_json PoseJson(const Pose2& p) { return {p.x, p.y, p.theta}; }

std::string ScenarioJson(const sim::Scenario& sc, const expert::OperatorDraw& op, uint64_t seed) {
  nlohmann::ordered_json j;
  j["gesture"] = sim::GestureName(sc.gesture);
  j["distractor"] = sim::DistractorName(sc.distractor);
  j["participant_id"] = sc.participant_id;
  j["pool"] = sim::PoolName(sc.pool);
  j["seed"] = seed;
  j["start"] = PoseJson(sc.start);
  j["goal"] = {sc.goal.x(), sc.goal.y()};
  j["goal_radius"] = sc.goal_radius;
  j["person"] = PoseJson(sc.person);
  j["follow_end"] = {sc.follow_end.x(), sc.follow_end.y()};
  j["follow_end_radius"] = sc.follow_end_radius;
  j["operator"] = {{"reaction_delay_s", op.reaction_delay_s},
                   {"speed_mps", op.speed_mps},
                   {"clearance_m", op.clearance_m},
                   {"circle_radius_m", op.circle_radius_m},
                   {"circle_distance_m", op.circle_distance_m},
                   {"follow_distance_m", op.follow_distance_m}};
  return j.dump();
}

}  // namespace

void CollectOptions::Validate() const {
  Require(participants >= 1, "participants must be >= 1, got {}", participants);
  Require(valid_fraction >= 0 && valid_fraction < 1, "valid_fraction must be in [0, 1), got {}",
          valid_fraction);
  Require(max_attempts >= 1, "max_attempts must be >= 1");
  Require(max_episode_s > 0, "max_episode_s must be > 0");
  Require(min_duration_s >= 0 && max_duration_s > min_duration_s,
          "need 0 <= min_duration_s < max_duration_s");
  Require(deflate_level >= 0 && deflate_level <= 9, "deflate_level must be in [0, 9]");
  Require(chunk_frames >= 1, "chunk_frames must be >= 1");
  Require(actuation_noise[0] >= 0 && actuation_noise[1] >= 0,
          "actuation_noise must be >= 0, got [{}, {}]", actuation_noise[0], actuation_noise[1]);
  Require(std::isfinite(dagger_switch_s[0]) && std::isfinite(dagger_switch_s[1]) &&
              dagger_switch_s[0] <= dagger_switch_s[1] && dagger_switch_s[0] >= -5,
          "dagger_switch_s must be [lo, hi] with -5 <= lo <= hi, got [{}, {}]",
          dagger_switch_s[0], dagger_switch_s[1]);
}

std::vector<PlannedEpisode> MakePlan(const CollectOptions& o) {
  // gestures interleaved round by round, so any prefix or shard holds every gesture
  std::vector<PlannedEpisode> plan;
  int most = 0;
  for (sim::Gesture g : CollectGestures()) most = std::max(most, o.counts[g]);
  for (int r = 0; r < most; ++r)
    for (sim::Gesture g : CollectGestures())
      if (r < o.counts[g]) {
        PlannedEpisode p;
        p.index = int64_t(plan.size());
        p.gesture = g;
        p.participant = int(p.index % o.participants);
        plan.push_back(p);
      }
  // the split: per gesture, a seeded shuffle puts round(fraction * n) trajectories in valid
  for (sim::Gesture g : CollectGestures()) {
    std::vector<int64_t> idx;
    for (const auto& p : plan)
      if (p.gesture == g) idx.push_back(p.index);
    Rng rng = Rng::Stream(o.seed, "split", uint64_t(g));
    rng.Shuffle(idx.begin(), idx.end());
    const size_t n_valid = size_t(std::lround(o.valid_fraction * double(idx.size())));
    for (size_t j = 0; j < n_valid && j < idx.size(); ++j) plan[size_t(idx[j])].split = "valid";
  }
  return plan;
}

uint64_t AttemptSeed(uint64_t collect_seed, int64_t episode, int attempt) {
  Require(episode >= 0 && attempt >= 0, "attempt seed: negative episode {} or attempt {}", episode,
          attempt);
  // the first 64 attempts keep the streams every dataset so far was collected with; later ones
  // draw from a stream of their own, so no two (episode, attempt) pairs share a seed
  if (attempt < 64)
    return Rng::Stream(collect_seed, "episode", uint64_t(episode) * 64 + uint64_t(attempt)).NextU64();
  Rng r = Rng::Stream(collect_seed, "episode_attempt", uint64_t(episode));
  for (int i = 64; i < attempt; ++i) r.NextU64();
  return r.NextU64();
}

const char* AttemptFailureName(AttemptFailure f) {
  switch (f) {
    case AttemptFailure::kNone: return "none";
    case AttemptFailure::kTimeout: return "timeout";
    case AttemptFailure::kCollisionPerson: return "collision with the person";
    case AttemptFailure::kCollisionRoom: return "collision with the room";
    case AttemptFailure::kCollisionBystander: return "collision with a bystander";
    case AttemptFailure::kCollision: return "collision";
    case AttemptFailure::kJudge: return "judge";
    case AttemptFailure::kDuration: return "duration";
  }
  return "?";
}

namespace {

// the failure in words (what the collection log and the failed-attempt files say)
std::string DescribeFailure(const AttemptResult& res, double dur, const CollectOptions& o) {
  switch (res.failure) {
    case AttemptFailure::kNone: return "";
    case AttemptFailure::kTimeout:
      return fmt::format("timeout: goal not reached in {:.0f} s", o.max_episode_s);
    case AttemptFailure::kCollisionPerson:
    case AttemptFailure::kCollisionRoom:
    case AttemptFailure::kCollisionBystander:
    case AttemptFailure::kCollision: return std::string(AttemptFailureName(res.failure));
    case AttemptFailure::kJudge: return "judge: " + res.verdict.reason;
    case AttemptFailure::kDuration:
      return fmt::format("duration {:.1f} s outside [{:.0f}, {:.0f}] s", dur, o.min_duration_s,
                         o.max_duration_s);
  }
  return "";
}

// the demo's name, labels and sizes, before its first sample
void StartEpisode(const PlannedEpisode& planned, uint64_t seed, const CollectConfig& config,
                  const sim::Observation& first, Episode* out) {
  Episode& e = *out;
  e.index = planned.index;
  e.gesture = std::string(sim::GestureName(planned.gesture));
  e.participant = fmt::format("train-{}", planned.participant);
  e.split = planned.split;
  e.seed = seed;
  e.dt = config.sim.dt();
  e.image_size = first.image_size;
  e.grid_size = first.occupancy.width();
  Require(e.image_size > 0, "collect needs the head camera: set sim.camera.enabled: true");
  Require(first.occupancy.width() == first.occupancy.height(), "collect needs square grids");
}

// whether an attempt is kept, and why not: collisions, the judge (a DAgger rollout needs no
// answer, the learner's part may be wrong, but a goal and windows), the duration bounds
void Decide(bool collided, bool rollout, const CollectOptions& c, AttemptResult* out) {
  AttemptResult& res = *out;
  const Episode& e = res.episode;
  const double dur = e.duration_s();
  if (res.failure == AttemptFailure::kNone && collided) res.failure = AttemptFailure::kCollision;
  if (res.failure == AttemptFailure::kNone && !rollout && !res.verdict.passed)
    res.failure = AttemptFailure::kJudge;
  if (res.failure == AttemptFailure::kNone && rollout &&
      (!res.verdict.goal_reached || e.label_start + 20 >= e.length()))
    res.failure = AttemptFailure::kJudge;
  if (res.failure == AttemptFailure::kNone && (dur < c.min_duration_s || dur > c.max_duration_s))
    res.failure = AttemptFailure::kDuration;
  res.reason = DescribeFailure(res, dur, c);
  res.kept = res.failure == AttemptFailure::kNone;
}

}  // namespace

AttemptResult RunAttempt(sim::World& world, const CollectConfig& config,
                         const PlannedEpisode& planned, uint64_t seed,
                         const LearnerFactory& make_learner) {
  AttemptResult res;
  const sim::Scenario sc = sim::MakeScenario(config.scenario, config.sim.room, planned.gesture,
                                             planned.participant, sim::Pool::kTrain, seed);
  // the expert through the one episode runner, with the demonstration's stopping rule
  policy::EpisodeOptions options;
  options.max_time_s = config.collect.max_episode_s;
  options.stop = policy::StopRule::Demonstration();
  policy::EpisodeRecorder run(world, sc, seed, options, "expert");
  policy::ExpertPolicy expert(config.expert, config.sim.robot);
  expert.Reset(sc.goal, seed);
  expert.ResetWithScenario(sc, seed);
  const sim::Observation& first = run.observation();

  Episode& e = res.episode;
  StartEpisode(planned, seed, config, first, &e);

  // one sample: the observation, the command sent after it, and the truth (the judge sees the
  // demo's samples: a timeout's track ends before the runner's last step)
  expert::TruthRecorder truth;
  truth.Reserve(size_t(std::ceil(config.collect.max_episode_s / config.sim.dt())) + 2);
  auto record = [&](const sim::Observation& o, const Twist& cmd, const sim::StepInfo& in) {
    truth.Add(in);
    e.rgb.insert(e.rgb.end(), o.rgb.begin(), o.rgb.end());
    const auto cells = o.occupancy.data();
    e.occupancy.insert(e.occupancy.end(), cells.begin(), cells.end());
    e.pose.insert(e.pose.end(), {o.pose.x, o.pose.y, o.pose.theta});
    e.goal.insert(e.goal.end(), {o.goal.x(), o.goal.y()});
    e.actions.insert(e.actions.end(), {cmd.v, cmd.w});
    e.person.insert(e.person.end(), {in.X_WH.x, in.X_WH.y, in.X_WH.theta});
    e.AppendChannels(o.channels);
  };
  // DAgger: the learner drives until the switch (after the onset), the expert from then on
  std::unique_ptr<policy::Policy> learner = make_learner ? make_learner() : nullptr;
  double switch_after_onset = 0.0;
  if (learner) {
    const std::array<double, 2>& sw = config.collect.dagger_switch_s;
    switch_after_onset = Rng::Stream(seed, "collect.dagger").Uniform(sw[0], sw[1]);
    learner->Reset(sc.goal, seed);
  }
  bool expert_drives = !learner;
  while (!run.done()) {
    const sim::StepInfo& now = world.info();
    expert.Observe(now);
    const Twist expert_cmd = expert.Act(run.observation());
    if (!expert_drives && now.gesture_onset_t >= 0 &&
        run.observation().t >= now.gesture_onset_t + switch_after_onset) {
      expert_drives = true;
      e.label_start = e.length();  // this sample's future is the expert's
    }
    const Twist cmd = expert_drives ? expert_cmd : learner->Act(run.observation());
    record(run.observation(), cmd, now);
    run.Step(cmd, expert_drives ? &expert.record() : &learner->record());
  }
  if (!expert_drives) e.label_start = e.length();  // never switched: no window is the expert's
  // the sample where it ended (at the goal or in contact) closes the demo; a timeout has none
  if (!run.timed_out()) record(run.observation(), Twist{}, world.info());
  const sim::StepInfo& info = world.info();
  if (run.end() == policy::EpisodeEnd::kCollision)
    res.failure = info.collision_person      ? AttemptFailure::kCollisionPerson
                  : info.collision_bystander ? AttemptFailure::kCollisionBystander
                                             : AttemptFailure::kCollisionRoom;
  if (run.timed_out()) res.failure = AttemptFailure::kTimeout;
  res.steps = int(e.length());
  e.gesture_onset_s = info.gesture_onset_t;  // sim time starts at 0 with the first sample

  // the judge decides; the duration bounds and the simulator's collision flag also apply
  res.verdict =
      judge::Judge(truth.JudgeInputFor(sc, world.layout(), config.sim.robot), config.judge);
  e.judge_passed = res.verdict.passed;
  e.judge_score = res.verdict.score;
  e.verdict_json = judge::ToJson(res.verdict).dump();
  e.scenario_json = ScenarioJson(sc, expert.teleoperator()->draw(), seed);
  Decide(truth.ever_collided(), learner != nullptr, config.collect, &res);
  return res;
}

std::string CollectSummary::Text() const {
  std::string s =
      already_complete
          ? fmt::format("{} is already complete: {} demos ({} train, {} valid) of this config; "
                        "nothing to collect\n",
                        out, demos, train, valid)
          : fmt::format("collected {} demos ({} train, {} valid) into {}\n", demos, train, valid,
                        out);
  s += fmt::format("  {:<8} {:>5} {:>8} {:>8} {:>15} {:>13}\n", "gesture", "demos", "retries",
                   "samples", "duration (s)", "min clear (m)");
  for (const auto& [g, gs] : per_gesture)
    s += fmt::format("  {:<8} {:>5} {:>8} {:>8} {:>6.1f} - {:>5.1f} {:>13.2f}\n", g, gs.demos,
                     gs.retries, gs.samples, gs.min_duration_s, gs.max_duration_s,
                     gs.min_clearance_m);
  s += fmt::format("  retries {} (this run:", retries);
  if (retry_reasons.empty()) s += " none";
  for (const auto& [r, n] : retry_reasons) s += fmt::format(" {} x {};", n, r);
  s += fmt::format(")\n  resumed {} demos from an earlier run\n", resumed);
  s += fmt::format("  kept demos failing their judge: {}, with collisions: {}\n",
                   judge_failures_kept, collisions_kept);
  s += fmt::format("  {} samples, {:.1f} MiB, {}\n", samples, double(bytes) / (1 << 20),
                   FormatDuration(seconds));
  return s;
}

nlohmann::ordered_json CollectSummary::Json() const {
  nlohmann::ordered_json j;
  j["out"] = out;
  j["demos"] = demos;
  j["train"] = train;
  j["valid"] = valid;
  j["retries"] = retries;
  j["retry_reasons"] = retry_reasons;
  j["resumed"] = resumed;
  j["samples"] = samples;
  j["bytes"] = bytes;
  j["seconds"] = seconds;
  j["judge_failures_kept"] = judge_failures_kept;
  j["collisions_kept"] = collisions_kept;
  j["already_complete"] = already_complete;
  for (const auto& [g, gs] : per_gesture)
    j["per_gesture"][g] = {{"demos", gs.demos},
                           {"retries", gs.retries},
                           {"samples", gs.samples},
                           {"min_duration_s", gs.min_duration_s},
                           {"max_duration_s", gs.max_duration_s},
                           {"mean_duration_s", gs.mean_duration_s},
                           {"min_clearance_m", gs.min_clearance_m}};
  return j;
}

namespace {

// the parts folder holds the finished demos of this collection until the merge; its marker
// records the config and shard, so that --resume continues only the same collection
void PrepareParts(const std::string& parts, const std::string& config_json,
                  const CollectRequest& request) {
  const std::string marker = parts + "/collection.json";
  nlohmann::ordered_json mark;
  mark["config"] = config_json;
  mark["shard"] = request.shard;
  mark["num_shards"] = request.num_shards;
  if (fs::exists(marker) && request.overwrite) fs::remove_all(parts);  // start over
  if (fs::exists(marker)) {
    Require(request.resume,
            "{} holds an interrupted collection: pass --resume to continue it, or --overwrite to "
            "start over",
            parts);
    const auto was = nlohmann::ordered_json::parse(ReadFile(marker));
    std::string diff =
        was.value("config", "") == config_json
            ? ""
            : DescribeConfigDiff(nlohmann::ordered_json::parse(was.value("config", "{}")),
                                 nlohmann::ordered_json::parse(config_json));
    if (was.value("shard", -1) != request.shard || was.value("num_shards", -1) != request.num_shards)
      diff += fmt::format("{}shard: {}/{} -> {}/{}", diff.empty() ? "" : ", ",
                          was.value("shard", -1), was.value("num_shards", -1), request.shard,
                          request.num_shards);
    Require(ReadFile(marker) == mark.dump(),
            "collect --resume: {} was collected with another config or shard ({}); use the same "
            "config, or --overwrite to start over",
            parts, diff.empty() ? "the stored config differs" : diff);
  } else {
    MakeDirs(parts);
    WriteFileAtomic(marker, mark.dump());
  }
}

// shards take every n-th episode of a seeded permutation of the plan, so that each shard holds a
// mix of all gestures (the plan itself is periodic in the gestures)
std::vector<PlannedEpisode> ShardOfPlan(const CollectOptions& options,
                                        const CollectRequest& request) {
  const std::vector<PlannedEpisode> plan = MakePlan(options);
  std::vector<int64_t> perm(plan.size());
  for (size_t j = 0; j < perm.size(); ++j) perm[j] = int64_t(j);
  Rng::Stream(options.seed, "shard").Shuffle(perm.begin(), perm.end());
  std::vector<bool> is_mine(plan.size(), false);
  for (size_t j = 0; j < perm.size(); ++j)
    is_mine[size_t(perm[j])] = int(j % size_t(request.num_shards)) == request.shard;
  std::vector<PlannedEpisode> mine;
  for (const auto& p : plan)
    if (is_mine[size_t(p.index)]) mine.push_back(p);
  Require(!mine.empty(), "collect: shard {}/{} has no episodes", request.shard, request.num_shards);
  return mine;
}

// one planned episode: attempts with fresh seeds until one is kept (written as its part file)
void CollectEpisode(sim::World& world, const CollectConfig& config, const CollectRequest& request,
                    const PlannedEpisode& p, const std::string& part,
                    const std::string& config_json, std::array<double, 2> noisy_vw,
                    CollectSummary* sum) {
  // validation demos show the expert without the DART noise (unless asked otherwise)
  const bool noisy = p.split != "valid" || config.collect.noise_in_validation;
  world.SetActuationNoise(noisy ? noisy_vw[0] : config.sim.robot.noise_v_std,
                          noisy ? noisy_vw[1] : config.sim.robot.noise_w_std);
  std::string last_reason;
  for (int a = 0; a < config.collect.max_attempts; ++a) {
    const uint64_t seed = AttemptSeed(config.collect.seed, p.index, a);
    AttemptResult r = RunAttempt(world, config, p, seed, request.learner);
    if (r.kept) {
      r.episode.retries = a;
      // in a child process, as the merge: after a failed write (a full disk) libhdf5 keeps a
      // dataset it cannot close, and the space of its unlinked temporary, until the process ends
      WriteInChildProcess(part, [&] {
        WriteDataset(part, {r.episode}, config_json,
                     {config.collect.deflate_level, config.collect.chunk_frames, true});
      });
      return;
    }
    last_reason = r.reason;
    ++sum->retry_reasons[fmt::format("{} {}", sim::GestureName(p.gesture),
                                     AttemptFailureName(r.failure))];
    log::debug("episode {} attempt {} not kept: {}", p.index, a, r.reason);
    if (!request.failed_dir.empty()) {
      const std::string failed =
          fmt::format("{}/demo_{}_attempt_{}.h5", request.failed_dir, p.index, a);
      WriteInChildProcess(failed, [&] {  // as the kept demos' parts, for the same reason
        WriteDataset(failed, {r.episode}, config_json, {1, config.collect.chunk_frames, true});
      });
    }
  }
  Fail("collect: episode {} ({}, participant {}) failed all {} attempts; last: {}", p.index,
       sim::GestureName(p.gesture), p.participant, config.collect.max_attempts, last_reason);
}

// the parts in episode order into the final file (temporary name, then rename), the config beside
// it
void MergeParts(const CollectConfig& config, const CollectRequest& request,
                const std::vector<PlannedEpisode>& mine, const std::string& parts,
                const std::string& config_json) {
  // in a child process: libhdf5's H5Ocopy segfaults when the disk fills up during the copy
  WriteInChildProcess(request.out, [&] {
    DatasetWriter w(request.out, {config.collect.deflate_level, config.collect.chunk_frames, true});
    for (const PlannedEpisode& p : mine)
      w.CopyDemosFrom(fmt::format("{}/demo_{}.h5", parts, p.index));
    w.Finish(config_json);
  });
  WriteConfig(config, request.out + ".config.yaml");
}

// the per-gesture summary, read back from the written file
void SummarizeFile(const std::string& path, CollectSummary* sum) {
  std::map<std::string, double> duration_sum;
  for (const DemoInfo& d : ListDemos({path})) {
    GestureSummary& gs = sum->per_gesture[d.gesture];
    const Episode e = ReadEpisode(path, d.name, false);
    const auto v = nlohmann::json::parse(e.verdict_json);
    const double clear = v.at("min_person_clearance_m").get<double>();
    if (gs.demos == 0) {
      gs.min_duration_s = gs.max_duration_s = d.duration_s;
      gs.min_clearance_m = clear;
    }
    gs.min_duration_s = std::min(gs.min_duration_s, d.duration_s);
    gs.max_duration_s = std::max(gs.max_duration_s, d.duration_s);
    gs.min_clearance_m = std::min(gs.min_clearance_m, clear);
    duration_sum[d.gesture] += d.duration_s;
    ++gs.demos;
    gs.retries += d.retries;
    gs.samples += d.length;
    sum->retries += d.retries;
    sum->samples += d.length;
    ++sum->demos;
    (d.split == "valid" ? sum->valid : sum->train)++;
    sum->judge_failures_kept += d.judge_passed ? 0 : 1;
    sum->collisions_kept += v.at("collisions").get<int>() > 0 ? 1 : 0;
  }
  for (auto& [g, gs] : sum->per_gesture) gs.mean_duration_s = duration_sum[g] / gs.demos;
}

// a finished dataset at --out: refused without --overwrite or --resume; with --resume and the
// config (and shard) it was collected with, its summary (nothing is collected)
std::optional<CollectSummary> FinishedDataset(const CollectRequest& request,
                                              const std::string& config_json,
                                              const std::vector<PlannedEpisode>& mine) {
  if (!fs::exists(request.out) || request.overwrite) return std::nullopt;
  if (!request.resume)
    RefuseOverwrite(request.out, true, false, "a finished dataset",
                    ", --resume to check that it is complete");
  const std::string was = data::ReadConfigJson(request.out);
  if (was != config_json) {
    const std::string diff = DescribeConfigDiff(nlohmann::ordered_json::parse(was),
                                                nlohmann::ordered_json::parse(config_json));
    Fail("collect --resume: {} was collected with another config ({}); use the same config, pass "
         "--overwrite to replace it, or choose another --out",
         request.out, diff.empty() ? "its /data attribute 'config' differs" : diff);
  }
  CollectSummary sum;
  sum.out = request.out;
  SummarizeFile(request.out, &sum);
  Require(sum.demos == int(mine.size()),
          "collect --resume: {} holds {} demos, but shard {}/{} of this config plans {}; pass "
          "--overwrite to replace it, or choose another --out",
          request.out, sum.demos, request.shard, request.num_shards, mine.size());
  sum.already_complete = true;
  sum.resumed = sum.demos;
  sum.bytes = int64_t(fs::file_size(request.out));
  // parts left by a run stopped between the merge and their removal are in the file already
  const std::string parts = request.out + ".parts";
  if (fs::exists(parts + "/collection.json")) {
    nlohmann::ordered_json mark;
    mark["config"] = config_json;
    mark["shard"] = request.shard;
    mark["num_shards"] = request.num_shards;
    if (ReadFile(parts + "/collection.json") == mark.dump()) fs::remove_all(parts);
  }
  return sum;
}

// the temporary files of a killed run: "<out>.tmp-<pid>", "<out>.config.yaml.tmp-<pid>" and those
// in the parts folder (the lock is held: no live writer owns them)
void RemoveCollectTemps(const std::string& out) {
  const fs::path p(out);
  const std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
  const int n = RemoveStaleTemps(dir, p.filename().string() + ".") +
                RemoveStaleTemps(out + ".parts");
  if (n > 0) log::info("collect: removed {} temporary file(s) of an interrupted run", n);
}

}  // namespace

CollectSummary Collect(const CollectConfig& config, const CollectRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  config.collect.Validate();
  config.collect.counts.Validate();
  Require(!request.out.empty(), "collect: --out is required");
  Require(request.num_shards >= 1 && request.shard >= 0 && request.shard < request.num_shards,
          "collect: shard must be i/n with 0 <= i < n, got {}/{}", request.shard,
          request.num_shards);
  Require(config.collect.dagger_checkpoint.empty() || request.learner,
          "collect: collect.dagger_checkpoint is set but no learner was given (run DAgger "
          "rollouts from the CLI, which builds collect.dagger_policy from the config)");
  const std::string config_json =
      request.config_json.empty() ? ToJson(config).dump() : request.config_json;
  const std::string parts = request.out + ".parts";
  const OutputLock lock(request.out, OutputKind::kFile);
  RemoveCollectTemps(request.out);
  const std::vector<PlannedEpisode> mine = ShardOfPlan(config.collect, request);
  if (auto finished = FinishedDataset(request, config_json, mine)) {
    finished->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return *finished;
  }
  PrepareParts(parts, config_json, request);

  CollectSummary sum;
  sum.out = request.out;
  // the demonstrating robot: sim.robot's noise plus the collection-only (DART) noise
  const auto& extra = config.collect.actuation_noise;
  const std::array<double, 2> noisy = {std::hypot(config.sim.robot.noise_v_std, extra[0]),
                                       std::hypot(config.sim.robot.noise_w_std, extra[1])};
  sim::World world = sim::World::Create(config.sim);
  Progress progress("collect", int64_t(mine.size()), "demos", request.progress ? 5.0 : 1e9);
  int64_t done = 0;
  for (const PlannedEpisode& p : mine) {
    const std::string part = fmt::format("{}/demo_{}.h5", parts, p.index);
    if (fs::exists(part)) {
      ++sum.resumed;
      progress.Update(++done, fmt::format("resumed {}", sum.resumed));
      continue;
    }
    try {
      CollectEpisode(world, config, request, p, part, config_json, noisy, &sum);
    } catch (const Error& e) {
      Fail("{}; the finished demos are kept in {} (rerun with --resume)", e.what(), parts);
    }
    int retries = 0;
    for (const auto& [k, v] : sum.retry_reasons) retries += v;
    progress.Update(++done, fmt::format("retries {}", retries));
  }
  progress.Finish();
  const bool had_out = fs::exists(request.out);
  try {
    MergeParts(config, request, mine, parts, config_json);
  } catch (const Error& e) {
    Fail("{}; {} {}, the demos are kept in {} (rerun with --resume)", e.what(), request.out,
         had_out ? "is unchanged" : "was not written", parts);
  }
  fs::remove_all(parts);  // only once the merged file is complete
  SummarizeFile(request.out, &sum);
  sum.bytes = int64_t(fs::file_size(request.out));
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

void PlotDemos(const std::vector<std::string>& files, const std::string& png_path) {
  struct Track {
    std::vector<Eigen::Vector2d> robot, person;
    Eigen::Vector2d goal;
    double person_yaw = 0.0;
  };
  std::map<std::string, std::vector<Track>> by_gesture;
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const DemoInfo& d : ListDemos(files)) {
    const Episode e = ReadEpisode(d.file, d.name, false);
    Track t;
    for (int64_t i = 0; i < e.length(); ++i) {
      t.robot.emplace_back(e.pose[3 * i], e.pose[3 * i + 1]);
      if (!e.person.empty()) t.person.emplace_back(e.person[3 * i], e.person[3 * i + 1]);
    }
    t.goal = {e.goal[0], e.goal[1]};
    if (!e.person.empty()) t.person_yaw = e.person[2];
    for (const auto& p : t.robot) {
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    }
    by_gesture[d.gesture].push_back(std::move(t));
  }
  Require(!by_gesture.empty(), "plot: no demos in {} file(s)", files.size());
  x0 -= 1.0, y0 -= 1.0, x1 += 1.0, y1 += 1.0;

  std::vector<std::string> order;
  for (sim::Gesture g : CollectGestures())
    if (by_gesture.count(std::string(sim::GestureName(g)))) order.emplace_back(sim::GestureName(g));
  const int panel_w = 420, panel_h = int(420 * (y1 - y0) / (x1 - x0)) + 60;
  Canvas canvas(panel_w * int(order.size()), panel_h);
  canvas.Clear({1, 1, 1, 1});
  for (size_t k = 0; k < order.size(); ++k) {
    const auto& tracks = by_gesture[order[k]];
    const double px = double(k) * panel_w;
    canvas.SetView(x0, y0, x1, y1, px + 10, 30, panel_w - 20, panel_h - 60);
    const Eigen::Vector2d a = canvas.ToPixel({x0, y1}), b = canvas.ToPixel({x1, y0});
    canvas.RectOutline(a.x(), a.y(), b.x() - a.x(), b.y() - a.y(), {0.6, 0.6, 0.6, 1});
    canvas.Text(px + 12, 20, fmt::format("{} (n = {})", order[k], tracks.size()), 15, {}, true);
    for (size_t j = 0; j < tracks.size(); ++j) {
      const Track& t = tracks[j];
      if (order[k] == "follow" && !t.person.empty())
        canvas.WorldPolyline(t.person, {0.4, 0.4, 0.4, 0.7}, 1.0, true);
      Color c = Colormap(tracks.size() > 1 ? double(j) / double(tracks.size() - 1) : 0.5);
      c.a = 0.85;
      canvas.WorldPolyline(t.robot, c, 1.6);
      canvas.WorldCircle(t.robot.front(), 0.12, {0.85, 0.1, 0.1, 1});
      canvas.WorldCircle(t.goal, 0.12, {0.1, 0.2, 0.9, 1});
      if (!t.person.empty()) {
        // the person and the way they face at t = 0 (their left is to the left of the arrow)
        const Eigen::Vector2d f(std::cos(t.person_yaw), std::sin(t.person_yaw));
        canvas.WorldCircle(t.person.front(), 0.25, {0, 0, 0, 0.8});
        canvas.WorldArrow(t.person.front(), t.person.front() + 0.7 * f, {0, 0, 0, 1}, 1.5);
      }
    }
    canvas.Text(px + 12, panel_h - 12,
                "red start, blue goal, black person + facing; dashed: person's walk", 11,
                {0.3, 0.3, 0.3, 1});
  }
  canvas.SavePng(png_path);
}

}  // namespace g2p::collect
