#include <sys/wait.h>
#include <unistd.h>

#include "g2p/collect/collect.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/output_guard.h"
#include "g2p/core/rng.h"
#include "g2p/data/dataset.h"
#include "g2p/data/sampler.h"
#include "g2p_test_support.h"
#include <nlohmann/json.hpp>

namespace g2p::collect {

using namespace g2p::data;
namespace {

namespace fs = std::filesystem;

// collect.counts with these episodes per gesture
GestureCounts Counts(int left, int right, int circle, int follow, int none) {
  GestureCounts c = CollectOptions{}.counts;
  c[Gesture::kLeft] = left;
  c[Gesture::kRight] = right;
  c[Gesture::kCircle] = circle;
  c[Gesture::kFollow] = follow;
  c[Gesture::kNone] = none;
  return c;
}

std::string TempDir(const std::string& name) {
  // per process: ctest runs the tests of this file in parallel processes
  const fs::path dir = fs::path(G2P_BINARY_DIR) / "test_tmp" / "collect" /
                       (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// The collection part of project config files (configs/*.yaml also hold the later stages'
// sections, eval::ProjectConfig), later files overlaid on the first; keep collect's.
CollectConfig LoadCollectPart(const std::string& name, const std::string& overlay = "") {
  const std::string dir = std::string(G2P_SOURCE_DIR) + "/configs/";
  config_internal::Source source{dir + name, {}, {}};
  YAML::Node node = YAML::LoadFile(dir + name);
  if (!overlay.empty())
    config_internal::MergeOverlay(node, YAML::LoadFile(dir + overlay), "", dir + overlay, &source);
  for (const char* later : {"train", "policy", "study", "metrics"}) node.remove(later);
  return ParseConfig<CollectConfig>(node, source);
}

// the demo's config (configs/demo.yaml + configs/tuned.yaml) with tiny images and few demos, so
// a collection takes a few seconds
CollectConfig SmallConfig() {
  CollectConfig c = LoadCollectPart("demo.yaml", "tuned.yaml");
  c.sim.camera.resolution = 16;
  c.sim.occupancy.size = 32;
  c.sim.occupancy.resolution = 0.4;
  c.collect.counts = Counts(2, 1, 1, 1, 0);
  return c;
}

using test_support::ErrorOf;


TEST(CollectPlanTest, CountsInterleavingAndStratifiedSplit) {
  CollectOptions o;
  o.counts = Counts(20, 20, 10, 10, 0);
  const auto plan = MakePlan(o);
  ASSERT_EQ(plan.size(), 60u);
  // round robin: the first four are one of each gesture
  EXPECT_EQ(plan[0].gesture, sim::Gesture::kLeft);
  EXPECT_EQ(plan[1].gesture, sim::Gesture::kRight);
  EXPECT_EQ(plan[2].gesture, sim::Gesture::kCircle);
  EXPECT_EQ(plan[3].gesture, sim::Gesture::kFollow);
  std::map<sim::Gesture, int> count, valid;
  for (const auto& p : plan) {
    ++count[p.gesture];
    valid[p.gesture] += p.split == "valid";
    EXPECT_EQ(p.participant, p.index % o.participants);
  }
  EXPECT_EQ(count[sim::Gesture::kLeft], 20);
  EXPECT_EQ(valid[sim::Gesture::kLeft], 2);
  EXPECT_EQ(valid[sim::Gesture::kCircle], 1);
  // the split is seeded: same seed same split, another seed another split
  EXPECT_EQ(MakePlan(o)[5].split, plan[5].split);
  o.seed = 99;
  const auto other = MakePlan(o);
  int differ = 0;
  for (size_t i = 0; i < plan.size(); ++i) differ += other[i].split != plan[i].split;
  EXPECT_GT(differ, 0);
}

TEST(CollectPlanTest, PaperConfigReproducesThePaperCounts) {
  const CollectConfig c = LoadCollectPart("paper.yaml");
  EXPECT_EQ(c.collect.counts[Gesture::kFollow], 40);
  EXPECT_EQ(c.collect.counts[Gesture::kCircle], 30);
  EXPECT_EQ(c.collect.counts[Gesture::kLeft] + c.collect.counts[Gesture::kRight], 207);
  EXPECT_EQ(c.collect.counts.total(), 277);
  EXPECT_EQ(c.sim.camera.resolution, 256);
  EXPECT_EQ(c.sim.occupancy.size, 256);
  const auto plan = MakePlan(c.collect);
  int valid = 0;
  for (const auto& p : plan) valid += p.split == "valid";
  EXPECT_NEAR(valid, 28, 1);  // 10% of 277
}

class CollectTest : public ::testing::Test {
 protected:
  // the reference collection, collected once for the suite
  static void SetUpTestSuite() {
    dir_ = new std::string(TempDir("reference"));
    CollectRequest r;
    r.out = *dir_ + "/a.h5";
    r.progress = false;
    summary_ = new CollectSummary(Collect(SmallConfig(), r));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete summary_;
  }
  static std::string* dir_;
  static CollectSummary* summary_;
};
std::string* CollectTest::dir_ = nullptr;
CollectSummary* CollectTest::summary_ = nullptr;

// The DART noise acts while demonstrating only: the demo config sets it, a clean collection of
// the same first episode (same seed, same participant) drives a different path.
TEST_F(CollectTest, ActuationNoiseActsWhileDemonstrating) {
  CollectConfig c = SmallConfig();
  ASSERT_GT(c.collect.actuation_noise[1], 0.0) << "configs/tuned.yaml demonstrates with noise";
  c.collect.actuation_noise = {0.0, 0.0};
  c.collect.counts = Counts(1, 0, 0, 0, 0);
  const std::string dir = TempDir("clean");
  CollectRequest r;
  r.out = dir + "/clean.h5";
  r.progress = false;
  Collect(c, r);
  const Episode clean = ReadEpisode(r.out, "demo_0", false);
  const Episode noisy = ReadEpisode(*dir_ + "/a.h5", "demo_0", false);
  ASSERT_EQ(clean.gesture, "left");
  ASSERT_EQ(noisy.gesture, "left");
  EXPECT_EQ(clean.seed, noisy.seed);
  double max_diff = 0;
  for (size_t i = 0; i < std::min(clean.pose.size(), noisy.pose.size()); ++i)
    max_diff = std::max(max_diff, std::abs(clean.pose[i] - noisy.pose[i]));
  EXPECT_GT(max_diff, 0.05) << "the noise should move the robot by centimetres at least";

  // the same episode as a validation demo: demonstrated without the noise (the same path as the
  // clean collection's), unless noise_in_validation asks for it
  CollectConfig v = SmallConfig();
  v.collect.counts = Counts(1, 0, 0, 0, 0);
  v.collect.valid_fraction = 0.9;  // round(0.9 * 1): the one left demo is a validation demo
  for (const bool noise_in_validation : {false, true}) {
    v.collect.noise_in_validation = noise_in_validation;
    r.out = dir + (noise_in_validation ? "/valid_noisy.h5" : "/valid.h5");
    Collect(v, r);
    const Episode e = ReadEpisode(r.out, "demo_0", false);
    ASSERT_EQ(e.split, "valid");
    if (noise_in_validation) {
      EXPECT_EQ(e.pose, noisy.pose);
    } else {
      EXPECT_EQ(e.pose, clean.pose) << "validation demos show the expert without the DART noise";
    }
  }
  c.collect.actuation_noise = {0.0, -0.1};
  const std::string m = ErrorOf([&] { c.collect.Validate(); });
  EXPECT_NE(m.find("actuation_noise must be >= 0"), std::string::npos) << m;
}

TEST_F(CollectTest, EveryKeptDemoPassesItsJudgeWithoutCollision) {
  const CollectSummary& s = *summary_;
  EXPECT_EQ(s.demos, 5);
  EXPECT_EQ(s.per_gesture.at("left").demos, 2);
  EXPECT_EQ(s.per_gesture.at("follow").demos, 1);
  EXPECT_EQ(s.judge_failures_kept, 0);
  EXPECT_EQ(s.collisions_kept, 0);
  EXPECT_GT(s.bytes, 0);
  EXPECT_FALSE(fs::exists(*dir_ + "/a.h5.parts"));
  EXPECT_TRUE(fs::exists(*dir_ + "/a.h5.config.yaml"));
  for (const DemoInfo& d : ListDemos({*dir_ + "/a.h5"})) {
    EXPECT_TRUE(d.judge_passed) << d.name;
    EXPECT_GE(d.duration_s, 20.0) << d.name;
    EXPECT_LE(d.duration_s, 40.0) << d.name;
    EXPECT_EQ(d.image_size, 16);
    EXPECT_EQ(d.grid_size, 32);
    const Episode e = ReadEpisode(*dir_ + "/a.h5", d.name, false);
    const auto v = nlohmann::json::parse(e.verdict_json);
    EXPECT_EQ(v["collisions"], 0);
    EXPECT_EQ(v["gesture"], d.gesture);
    // the onset of the gesture, from the simulator: after the robot started moving (0.8 s onset
    // delay by default), well before the end
    EXPECT_GT(d.gesture_onset_s, 0.5) << d.name;
    EXPECT_LT(d.gesture_onset_s, 5.0) << d.name;
    EXPECT_DOUBLE_EQ(e.gesture_onset_s, d.gesture_onset_s);
  }
  // each window knows how long after the onset its step is
  WindowOptions wo;
  wo.k = 2;
  wo.l = 3;
  wo.split = "all";
  const auto windows = Hdf5Windows::Open({*dir_ + "/a.h5"}, wo);
  const DemoInfo& d0 = windows->demos()[0];
  for (const int64_t n : {int64_t(0), int64_t(12), d0.length - 1}) {
    EXPECT_NEAR(windows->SinceOnset(n), double(n) * d0.dt - d0.gesture_onset_s, 1e-9) << n;
    Window w;
    windows->Get(n, &w);
    EXPECT_DOUBLE_EQ(w.since_onset_s, windows->SinceOnset(n));
  }
  const std::string text = s.Text();
  EXPECT_NE(text.find("collected 5 demos"), std::string::npos) << text;
  EXPECT_NE(text.find("MiB"), std::string::npos) << text;
  // the stored config is the resolved one
  const auto config = nlohmann::json::parse(ReadConfigJson(*dir_ + "/a.h5"));
  EXPECT_EQ(config["sim"]["camera"]["resolution"], 16);
}

TEST_F(CollectTest, SameSeedGivesAByteIdenticalDataset) {
  CollectRequest r;
  r.out = TempDir("again") + "/b.h5";
  r.progress = false;
  Collect(SmallConfig(), r);
  EXPECT_EQ(ReadFile(r.out), ReadFile(*dir_ + "/a.h5"));
}

TEST_F(CollectTest, InterruptedCollectionResumesToTheSameDataset) {
  const std::string dir = TempDir("resume");
  const std::string out = dir + "/c.h5";
  const std::string cfg = dir + "/small.yaml";
  WriteConfig(SmallConfig(), cfg);
  const char* cli = std::getenv("G2P_CLI");
  ASSERT_NE(cli, nullptr);
  // start the CLI, kill it hard once two demos are done
  const std::string script = fmt::format(
      "{} collect --config {} --out {} >/dev/null 2>&1 & pid=$!; "
      "for i in $(seq 600); do n=$(ls {}.parts 2>/dev/null | grep -c '^demo_.*h5$'); "
      "[ \"$n\" -ge 2 ] && break; sleep 0.05; done; kill -9 $pid; wait $pid 2>/dev/null; true",
      cli, cfg, out, out);
  ASSERT_EQ(std::system(script.c_str()), 0);
  ASSERT_FALSE(fs::exists(out)) << "the collection finished before it was interrupted";
  ASSERT_TRUE(fs::exists(out + ".parts"));
  // without --resume the leftover is an error, with it the collection completes
  const CollectConfig c = LoadConfig<CollectConfig>(cfg);
  CollectRequest r;
  r.out = out;
  r.progress = false;
  EXPECT_NE(ErrorOf([&] { Collect(c, r); }).find("pass --resume"), std::string::npos);
  r.resume = true;
  CollectConfig changed = c;
  changed.collect.seed = 2;
  EXPECT_NE(ErrorOf([&] { Collect(changed, r); }).find("another config"), std::string::npos);
  const CollectSummary s = Collect(c, r);
  EXPECT_GE(s.resumed, 2);
  EXPECT_EQ(s.demos, 5);
  EXPECT_EQ(ReadFile(out), ReadFile(*dir_ + "/a.h5"));
}

// the PID of a process that has exited (for temporaries of a killed run)
pid_t DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

// a finished dataset is not written over: without a flag, with --resume and another config (the
// keys named), and --resume with its own config finds it complete without collecting anything;
// --overwrite replaces it
TEST_F(CollectTest, AFinishedDatasetIsNeverWrittenOverWithoutOverwrite) {
  const std::string dir = TempDir("finished");
  const std::string out = dir + "/c.h5";
  fs::copy_file(*dir_ + "/a.h5", out);
  const std::string before = ReadFile(out);
  const std::string stale = out + ".tmp-" + std::to_string(DeadPid());
  WriteFileAtomic(stale, "half a file of a killed run");
  CollectRequest r;
  r.out = out;
  r.progress = false;
  std::string e = ErrorOf([&] { Collect(SmallConfig(), r); });
  EXPECT_NE(e.find(out + " already holds a finished dataset; pass --overwrite"), std::string::npos)
      << e;
  EXPECT_NE(e.find("--resume"), std::string::npos) << e;
  CollectConfig fewer = SmallConfig();
  fewer.collect.counts = Counts(1, 0, 0, 0, 0);
  r.resume = true;
  e = ErrorOf([&] { Collect(fewer, r); });
  EXPECT_NE(e.find("collected with another config (collect.counts.left: 2 -> 1, "
                   "collect.counts.right: 1 -> 0"),
            std::string::npos)
      << e;
  EXPECT_EQ(ReadFile(out), before);
  EXPECT_FALSE(fs::exists(out + ".parts"));
  const CollectSummary done = Collect(SmallConfig(), r);
  EXPECT_TRUE(done.already_complete);
  EXPECT_EQ(done.demos, 5);
  EXPECT_EQ(done.resumed, 5);
  EXPECT_TRUE(done.retry_reasons.empty());
  EXPECT_NE(done.Text().find(out + " is already complete: 5 demos"), std::string::npos)
      << done.Text();
  EXPECT_EQ(ReadFile(out), before);
  EXPECT_FALSE(fs::exists(stale)) << "the temporary of the killed run is removed";
  r.resume = false;
  r.overwrite = true;
  EXPECT_EQ(Collect(fewer, r).demos, 1);
  EXPECT_EQ(ListDemos({out}).size(), 1u);
  EXPECT_FALSE(fs::exists(out + ".lock"));
}

// one writer per output: a second collect on an output in use is told who holds it and exits 1
// without touching it
TEST_F(CollectTest, ASecondWriterIsToldThePidOfTheFirstAndExitsWithOne) {
  const char* cli = std::getenv("G2P_CLI");
  ASSERT_NE(cli, nullptr);
  const std::string dir = TempDir("lock");
  const std::string out = dir + "/c.h5", cfg = dir + "/small.yaml";
  WriteConfig(SmallConfig(), cfg);
  const OutputLock lock(out, OutputKind::kFile);  // this test process is the first writer
  for (const char* resume : {"", " --resume"}) {
    const int status = std::system(
        fmt::format("{} collect --config {} --out {}{} >{}/log 2>&1", cli, cfg, out, resume, dir)
            .c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1);
    const std::string log = ReadFile(dir + "/log");
    EXPECT_NE(log.find(fmt::format("gesture2path: error: {} is in use by PID {} (another "
                                   "gesture2path run); wait for it or stop it",
                                   out, ::getpid())),
              std::string::npos)
        << log;
    EXPECT_FALSE(fs::exists(out + ".parts"));
  }
}

// a full disk while collecting, and again while merging: one error naming the file and the
// cause, no crash, no temporary left, the finished dataset there before intact, the finished demos
// kept; with space again --resume ends with the same dataset as an undisturbed collection
TEST_F(CollectTest, AFullDiskIsAnErrorThatKeepsWhatWasFinished) {
  test_support::SmallTmpfs tmpfs(5);
  if (!tmpfs.ok()) GTEST_SKIP() << tmpfs.why();
  const int64_t size = summary_->bytes;
  // while collecting: a finished dataset is at --out (--overwrite), half its size is free
  const std::string out = tmpfs.dir() + "/c.h5";
  fs::copy_file(*dir_ + "/a.h5", out);
  const std::string before = ReadFile(out);
  CollectRequest r;
  r.out = out;
  r.progress = false;
  r.overwrite = true;
  tmpfs.FillLeaving(size / 2);
  std::string e = ErrorOf([&] { Collect(SmallConfig(), r); });
  EXPECT_NE(e.find("No space left on device"), std::string::npos) << e;
  EXPECT_NE(e.find(out + ".parts/demo_"), std::string::npos) << e;
  EXPECT_NE(e.find("rerun with --resume"), std::string::npos) << e;
  EXPECT_EQ(ReadFile(out), before);
  EXPECT_EQ(test_support::SmallTmpfs::Temporaries(tmpfs.dir()), std::vector<std::string>{});

  // while merging: every part is there, a third of the merged file's size is free. The parts
  // come from a collection elsewhere whose merged file could not be renamed (a folder in the way)
  const std::string blocked = TempDir("parts_for_merge") + "/c.h5";
  fs::create_directories(blocked);
  CollectRequest b;
  b.out = blocked;
  b.progress = false;
  b.overwrite = true;
  EXPECT_NE(ErrorOf([&] { Collect(SmallConfig(), b); }).find("the demos are kept in"),
            std::string::npos);
  tmpfs.Unfill();
  fs::remove(out);
  fs::remove_all(out + ".parts");
  fs::copy(blocked + ".parts", out + ".parts");
  r.overwrite = false;
  r.resume = true;
  tmpfs.FillLeaving(size / 3);
  e = ErrorOf([&] { Collect(SmallConfig(), r); });
  EXPECT_NE(e.find("No space left on device"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot write '" + out + "': No space left on device"), std::string::npos) << e;
  EXPECT_NE(e.find(out + " was not written"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(test_support::SmallTmpfs::Temporaries(tmpfs.dir()), std::vector<std::string>{});
  tmpfs.Unfill();
  const CollectSummary resumed = Collect(SmallConfig(), r);
  EXPECT_EQ(resumed.resumed, 5);
  EXPECT_EQ(ReadFile(out), ReadFile(*dir_ + "/a.h5"));
  EXPECT_FALSE(fs::exists(out + ".parts"));
}

TEST_F(CollectTest, ShardsTogetherHoldTheWholeCollection) {
  const std::string dir = TempDir("shards");
  std::vector<std::string> files;
  for (int s = 0; s < 2; ++s) {
    CollectRequest r;
    r.out = fmt::format("{}/shard{}.h5", dir, s);
    r.shard = s;
    r.num_shards = 2;
    r.progress = false;
    Collect(SmallConfig(), r);
    files.push_back(r.out);
  }
  std::set<std::string> sharded, whole;
  for (const DemoInfo& d : ListDemos(files)) sharded.insert(d.name + "/" + d.split);
  for (const DemoInfo& d : ListDemos({*dir_ + "/a.h5"})) whole.insert(d.name + "/" + d.split);
  EXPECT_EQ(sharded, whole);
  // each shard holds some demos, and a demo has the same content as in the whole collection
  for (const std::string& f : files) {
    const auto demos = ListDemos({f});
    ASSERT_FALSE(demos.empty()) << f;
    EXPECT_EQ(ReadEpisode(f, demos[0].name).rgb, ReadEpisode(*dir_ + "/a.h5", demos[0].name).rgb);
  }
  // the reader takes the shard files as one list
  WindowOptions o;
  o.split = "all";
  EXPECT_EQ(Hdf5Windows::Open(files, o)->size(), summary_->samples);

  // data merge: the shards merged equal the single-process collection demo by demo
  const std::string merged = dir + "/merged.h5";
  const MergeSummary m = MergeDatasets({files[1], files[0]}, merged);
  EXPECT_EQ(m.samples, summary_->samples);
  EXPECT_EQ(ReadConfigJson(merged), ReadConfigJson(*dir_ + "/a.h5"));
  const auto got = ListDemos({merged}), want = ListDemos({*dir_ + "/a.h5"});
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].name, want[i].name);  // numbered in episode order, whatever the file order
    EXPECT_EQ(got[i].split, want[i].split);
    EXPECT_EQ(got[i].gesture, want[i].gesture);
    EXPECT_EQ(got[i].participant, want[i].participant);
    EXPECT_EQ(got[i].length, want[i].length);
    EXPECT_EQ(got[i].judge_score, want[i].judge_score);
    const Episode a = ReadEpisode(merged, got[i].name), b = ReadEpisode(*dir_ + "/a.h5", want[i].name);
    EXPECT_EQ(a.rgb, b.rgb) << got[i].name;
    EXPECT_EQ(a.occupancy, b.occupancy) << got[i].name;
    EXPECT_EQ(a.actions, b.actions) << got[i].name;
  }
  // a shard merged twice, a file of another collection, or the output among the inputs: errors
  EXPECT_NE(ErrorOf([&] { MergeDatasets({files[0], files[0]}, dir + "/twice.h5"); }).find("demo_"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/twice.h5"));
  CollectConfig other = SmallConfig();
  other.collect.seed = 2;
  CollectRequest r;
  r.out = dir + "/other.h5";
  r.progress = false;
  other.collect.counts = Counts(1, 0, 0, 0, 0);
  Collect(other, r);
  const std::string e = ErrorOf([&] { MergeDatasets({files[0], r.out}, dir + "/mixed.h5"); });
  EXPECT_NE(e.find("collected with another config"), std::string::npos) << e;
  EXPECT_NE(e.find(r.out), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] { MergeDatasets({merged}, merged); }).find("is also an input"),
            std::string::npos);
}

// `train --data` and `score` on collected demos: with the paper's subsequences (train.pad_end
// false, the default) a demo of T samples gives T - l windows, with pad_end T; score's bins add up
// to its windows; a missing checkpoint or bad bin edges are errors that name the problem
TEST_F(CollectTest, TrainAndScoreCountTheSubsequencesOfEachDemo) {
  const char* cli = std::getenv("G2P_CLI");
  ASSERT_NE(cli, nullptr);
  const std::string dir = TempDir("score");
  // two left demos, one of them for validation
  CollectConfig small = SmallConfig();
  small.collect.counts = Counts(2, 0, 0, 0, 0);
  small.collect.valid_fraction = 0.5;
  CollectRequest request;
  request.out = dir + "/two.h5";
  request.progress = false;
  Collect(small, request);
  const std::string data = request.out;
  const auto demos = ListDemos({data});
  ASSERT_EQ(demos.size(), 2u);
  const int l = 3;
  std::map<std::string, int64_t> subsequences, padded;  // per split
  for (const DemoInfo& d : demos) {
    subsequences[d.split] += d.length - l;
    padded[d.split] += d.length;
  }
  ASSERT_EQ(subsequences.size(), 2u);
  for (const bool pad : {false, true}) {
    const std::string run = fmt::format("{}/run_{}", dir, pad);
    const std::string log = run + ".log";
    const std::string train = fmt::format(
        "{} train --data {} --out {} --set epochs=1 --set batches_per_epoch=2 --set net.k=2 "
        "--set net.l={} --set net.rgb_channels=[8,16] --set net.grid_channels=[4,8] "
        "--set threads=1 --set pad_end={} > {} 2>&1",
        cli, data, run, l, pad, log);
    ASSERT_EQ(std::system(train.c_str()), 0) << train << "\n" << ReadFile(log);
    const auto& n = pad ? padded : subsequences;
    EXPECT_NE(ReadFile(log).find(fmt::format("training on {} windows, validating on {}",
                                             n.at("train"), n.at("valid"))),
              std::string::npos)
        << ReadFile(log);
    const std::string json = run + "/score.json";
    const std::string score = fmt::format(
        "{} --log-level warn score --data {} --split all --checkpoint {}/best.pt --json {} > {}",
        cli, data, run, pad ? "--pad-end" : "", json);
    ASSERT_EQ(std::system(score.c_str()), 0) << score;
    const auto j = nlohmann::json::parse(ReadFile(json)).at(0);
    EXPECT_EQ(j.at("windows").get<int64_t>(), n.at("train") + n.at("valid"));
    int64_t in_bins = 0;
    for (const auto& b : j.at("bins")) in_bins += b.at("windows").get<int64_t>();
    EXPECT_EQ(in_bins, j.at("windows").get<int64_t>());
    EXPECT_NEAR(j.at("mean_l2").get<double>(),
                j.at("mean_l2_x").get<double>() + j.at("mean_l2_y").get<double>(), 1e-12);
    EXPECT_GT(j.at("mean_l2").get<double>(), 0.0);
  }
  // a history longer than every demo is refused with the demos' length (k against the data)
  const std::string log = dir + "/long_k.log";
  const std::string long_k = fmt::format(
      "{} train --data {} --out {}/run_long_k --set epochs=1 --set net.k=5000 > {} 2>&1", cli,
      data, dir, log);
  EXPECT_EQ(WEXITSTATUS(std::system(long_k.c_str())), 1);
  EXPECT_NE(ReadFile(log).find("net.k = 5000 and net.l = 10 must not exceed the longest training "
                               "demo of --data"),
            std::string::npos)
      << ReadFile(log);
  const std::string checkpoint = dir + "/run_false/best.pt";
  // a non-zero exit and one message naming the problem
  auto fails_with = [&](const std::string& args, const std::string& text) {
    const std::string cmd = fmt::format(
        "out=$({} score --data {} {} 2>&1); [ $? -ne 0 ] && echo \"$out\" | grep -qF \"{}\"", cli,
        data, args, text);
    return std::system(cmd.c_str()) == 0;
  };
  EXPECT_TRUE(fails_with(fmt::format("--checkpoint {}/nope.pt", dir), "nope.pt"));
  EXPECT_TRUE(fails_with(fmt::format("--checkpoint {} --edges 0,x", checkpoint),
                         "'x' is not a number"));
  EXPECT_TRUE(fails_with(fmt::format("--checkpoint {} --edges 1,0", checkpoint),
                         "bin edges must increase"));
}

TEST_F(CollectTest, FigureOfAllDemos) {
  const std::string png = *dir_ + "/demos.png";
  PlotDemos({*dir_ + "/a.h5"}, png);
  const std::string bytes = ReadFile(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
}

TEST(CollectPlanTest, AttemptSeedsNeverCollide) {
  // the old i * 64 + a gave episode 1 attempt 0 the seed of episode 0 attempt 64
  std::set<uint64_t> seen;
  for (int64_t episode = 0; episode < 20; ++episode)
    for (int a = 0; a < 200; ++a)
      EXPECT_TRUE(seen.insert(AttemptSeed(1, episode, a)).second) << episode << " " << a;
  // attempts below 64 keep the seeds of every dataset collected before
  EXPECT_EQ(AttemptSeed(7, 3, 5), Rng::Stream(7, "episode", 3 * 64 + 5).NextU64());
  EXPECT_NE(AttemptSeed(7, 0, 64), AttemptSeed(7, 1, 0));
}

TEST(CollectErrorsTest, BadRequests) {
  CollectRequest r;
  r.out = TempDir("errors") + "/x.h5";
  r.shard = 2;
  r.num_shards = 2;
  EXPECT_NE(ErrorOf([&] { Collect(SmallConfig(), r); }).find("shard must be i/n"),
            std::string::npos);
  CollectConfig c = SmallConfig();
  c.collect.counts = Counts(0, 0, 0, 0, 0);
  r.shard = 0;
  EXPECT_NE(ErrorOf([&] { Collect(c, r); }).find("at least 1 needed"), std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ParseConfigString<CollectConfig>("collect:\n  countz: {left: 1}\n", "x.yaml");
            }).find("collect.countz"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p::collect

namespace g2p::collect {
namespace {

// a learner that always drives straight on at a walking pace
class StraightOn : public policy::Policy {
 public:
  std::string name() const override { return "straight_on"; }
  void Reset(const Eigen::Vector2d&, uint64_t) override {}
  Twist Act(const sim::Observation&) override { return {0.35, 0.0}; }
  const policy::StepRecord& record() const override { return record_; }

 private:
  policy::StepRecord record_;
};

// DAgger rollouts: the learner drives until the switch after the onset, the expert after it; the
// windows start at the switch, and without a learner nothing changes
TEST(CollectDaggerTest, TheLearnerDrivesUntilTheSwitchAndTheWindowsStartThere) {
  CollectConfig c = SmallConfig();
  c.collect.counts = Counts(1, 1, 0, 0, 0);
  c.collect.actuation_noise = {0.0, 0.0};
  c.collect.dagger_checkpoint = "(the test's learner)";
  c.collect.dagger_switch_s = {1.0, 2.0};
  const std::string dir = TempDir("dagger");
  CollectRequest r;
  r.out = dir + "/dagger.h5";
  r.progress = false;
  EXPECT_NE(ErrorOf([&] { Collect(c, r); }).find("no learner was given"), std::string::npos);
  r.learner = [] { return std::make_unique<StraightOn>(); };
  Collect(c, r);
  const std::vector<DemoInfo> demos = ListDemos({r.out});
  ASSERT_EQ(demos.size(), 2u);
  for (const DemoInfo& d : demos) {
    const Episode e = ReadEpisode(r.out, d.name, false);
    ASSERT_GT(e.label_start, 0) << d.name;
    EXPECT_EQ(e.label_start, d.label_start);
    // switched 1-2 s after the onset (one sample per 0.1 s from t = 0)
    const double t_switch = double(e.label_start) * e.dt;
    EXPECT_GE(t_switch, e.gesture_onset_s + 1.0 - 1e-9) << d.name;
    EXPECT_LE(t_switch, e.gesture_onset_s + 2.0 + e.dt + 1e-9) << d.name;
    for (int64_t i = 0; i < e.label_start; ++i) {  // the learner's commands
      EXPECT_DOUBLE_EQ(e.actions[size_t(2 * i)], 0.35) << d.name << " sample " << i;
      EXPECT_DOUBLE_EQ(e.actions[size_t(2 * i + 1)], 0.0) << d.name << " sample " << i;
    }
    bool steered = false;  // then the expert's, which steer to the answer
    for (int64_t i = e.label_start; i < e.length(); ++i)
      steered = steered || std::abs(e.actions[size_t(2 * i + 1)]) > 0.05;
    EXPECT_TRUE(steered) << d.name;
  }
  // the windows of a rollout start at its switch
  WindowOptions o;
  o.split = "all";
  const auto w = Hdf5Windows::Open({r.out}, o);
  int64_t expected = 0;
  for (const DemoInfo& d : demos) expected += WindowCount(d.length, o.l, o.pad_end) - d.label_start;
  EXPECT_EQ(w->size(), expected);
  const DemoInfo& first = w->demos().front();
  EXPECT_NEAR(w->SinceOnset(0), double(first.label_start) * first.dt - first.gesture_onset_s,
              1e-9);
  // a bad switch range is named
  c.collect.dagger_switch_s = {3.0, 1.0};
  EXPECT_NE(ErrorOf([&] { c.collect.Validate(); }).find("dagger_switch_s"), std::string::npos);
}

}  // namespace
}  // namespace g2p::collect
