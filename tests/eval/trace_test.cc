// eval::EpisodeTrace: what an episode's MCAP log and replay viewer hold.
#include "g2p/eval/trace.h"

#include <gtest/gtest.h>
#include <zstd.h>

#include <filesystem>
#include <string>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/mcap.h"
#include "g2p/eval/policies.h"
#include "g2p/eval/study.h"
#include "g2p/policy/mpc_policy.h"
#include "eval_test_support.h"
#include "g2p_test_support.h"

namespace g2p::eval {
namespace {
namespace fs = std::filesystem;

struct Traced {
  policy::EpisodeLog log;
  std::unique_ptr<EpisodeTrace> trace;
};

Traced RunTraced(const ProjectConfig& c, sim::World& world, TraceOptions o) {
  const sim::Scenario sc =
      sim::MakeScenario(c.scenario, c.sim.room, Gesture::kLeft, 1, sim::Pool::kEval, 3);
  policy::MpcPolicy mpc(c.policy.mpc, BaselineCruise(c));
  Traced t;
  t.trace = std::make_unique<EpisodeTrace>(world, o);
  policy::EpisodeOptions options;
  options.max_time_s = c.policy.max_episode_s;
  options.on_step = t.trace->Recorder();
  t.log = policy::RunEpisode(world, mpc, sc, 3, options);
  const MeasuredEpisode m = MeasureEpisode(t.log, world, c);
  t.trace->Finish(t.log, m.verdict, m.metrics);
  return t;
}

TEST(Trace, RecordsEveryStepWithoutChangingTheEpisode) {
  const ProjectConfig c = DemoConfig();
  sim::World world = sim::World::Create(c.sim);
  const Traced t = RunTraced(c, world, {.frame_stride = 3, .pose_stride = 1});
  // the same episode without a trace: the hook only reads
  policy::MpcPolicy mpc(c.policy.mpc, BaselineCruise(c));
  policy::EpisodeOptions options;
  options.max_time_s = c.policy.max_episode_s;
  const policy::EpisodeLog plain = policy::RunEpisode(world, mpc, t.log.scenario, 3, options);
  ASSERT_EQ(plain.steps.size(), t.log.steps.size());
  for (size_t i = 0; i < plain.steps.size(); ++i) {  // bit for bit (timings aside)
    EXPECT_EQ(plain.steps[i].X_WR.x, t.log.steps[i].X_WR.x);
    EXPECT_EQ(plain.steps[i].X_WR.y, t.log.steps[i].X_WR.y);
    EXPECT_EQ(plain.steps[i].X_WR.theta, t.log.steps[i].X_WR.theta);
    EXPECT_EQ(plain.steps[i].command.v, t.log.steps[i].command.v);
    EXPECT_EQ(plain.steps[i].command.w, t.log.steps[i].command.w);
  }

  const EpisodeTrace& tr = *t.trace;
  ASSERT_EQ(tr.steps.size() + 1, t.log.steps.size());  // the log adds the final pose
  for (size_t i = 0; i < tr.steps.size(); ++i) {
    EXPECT_EQ(tr.steps[i].t, t.log.steps[i].t);
    EXPECT_EQ(tr.steps[i].robot.x, t.log.steps[i].X_WR.x);
    EXPECT_EQ(tr.steps[i].frame >= 0, i % 3 == 0) << i;
    EXPECT_FALSE(tr.steps[i].planned_W.empty());  // the MPC's horizon
  }
  EXPECT_EQ(tr.frames.size(), (tr.steps.size() + 2) / 3);
  EXPECT_EQ(tr.grids.size(), tr.frames.size());
  // the person's skeleton is the truth's: the head above the pelvis
  EXPECT_GT(tr.steps[0].keypoints[sim::kHead].z(), tr.steps[0].keypoints[sim::kPelvis].z() + 0.3);
  // events in time order, the gesture onset among them, the verdict last
  ASSERT_FALSE(tr.events.empty());
  for (size_t i = 1; i < tr.events.size(); ++i) EXPECT_LE(tr.events[i - 1].t, tr.events[i].t);
  EXPECT_EQ(tr.events.back().kind, "verdict");
  EXPECT_TRUE(std::any_of(tr.events.begin(), tr.events.end(),
                          [](const TraceEvent& e) { return e.kind == "onset"; }));
}

TEST(Trace, EventsAreTheSameWhateverIsKept) {
  // phases, contacts and fallbacks are dated to the step they happen on, kept or not
  const ProjectConfig c = DemoConfig();
  sim::World world = sim::World::Create(c.sim);
  const Traced all = RunTraced(c, world, {.frame_stride = 1, .pose_stride = 1});
  const Traced some = RunTraced(c, world, {.frame_stride = 0, .pose_stride = 3});
  ASSERT_EQ(all.trace->events.size(), some.trace->events.size());
  for (size_t i = 0; i < all.trace->events.size(); ++i) {
    EXPECT_EQ(all.trace->events[i].t, some.trace->events[i].t) << i;
    EXPECT_EQ(all.trace->events[i].text, some.trace->events[i].text) << i;
  }
  EXPECT_TRUE(some.trace->frames.empty());
  EXPECT_EQ(some.trace->steps.size(), (all.trace->steps.size() + 2) / 3);
}

TEST(Trace, ReplayJsonAndTheViewer) {
  const ProjectConfig c = DemoConfig();
  sim::World world = sim::World::Create(c.sim);
  Traced t = RunTraced(c, world, {.frame_stride = 5, .pose_stride = 2});
  t.trace->title = "mpc / left";
  t.trace->info = {{"policy", "mpc"}, {"gesture", "left"}, {"participant", 1}, {"index", 4}};
  const auto j = ReplayJson(*t.trace);
  const size_t n = t.trace->steps.size();
  EXPECT_EQ(j["t"].size(), n);
  EXPECT_EQ(j["pose"].size(), 3 * n);
  EXPECT_EQ(j["skeleton"][0].size(), 2 * size_t(sim::kNumKeypoints));
  EXPECT_EQ(j["frames"].size(), t.trace->frames.size());
  EXPECT_EQ(j["policy"], "mpc");
  // kept every 2nd step, and each kept frame's step
  EXPECT_NEAR(j["t"][1].get<double>() - j["t"][0].get<double>(), 2 * c.sim.robot.dt, 1e-9);

  const fs::path dir = fs::temp_directory_path() / "g2p_trace_test";
  fs::remove_all(dir);
  WriteFileAtomic((dir / "replay" / "a.json").string(), j.dump());
  const size_t bytes =
      WriteReplayFromFolder((dir / "replay").string(), (dir / "replay.html").string(), "a </script> title");
  ASSERT_GT(bytes, 0u);
  const std::string html = ReadFile((dir / "replay.html").string());
  EXPECT_EQ(html.find("/*G2P_REPLAY_DATA*/"), std::string::npos);  // the data went in
  // one closing script tag per script element: the data cannot end its own
  size_t closes = 0;
  for (size_t at = html.find("</script>"); at != std::string::npos; at = html.find("</script>", at + 1))
    ++closes;
  EXPECT_EQ(closes, 2u);
  // a folder without trials writes nothing; a file that is not a trial is named
  EXPECT_EQ(WriteReplayFromFolder((dir / "none").string(), (dir / "x.html").string(), ""), 0u);
  EXPECT_FALSE(fs::exists(dir / "x.html"));
  WriteFileAtomic((dir / "replay" / "b.json").string(), "{\"x\": 1}");
  try {
    WriteReplayFromFolder((dir / "replay").string(), (dir / "replay.html").string(), "");
    FAIL() << "accepted a file that is not a trial";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("b.json"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Trace, BystandersAreInTheReplayAndTheMcapScene) {
  ProjectConfig c = DemoConfig();
  c.scenario.bystanders.count = 2;
  sim::World world = sim::World::Create(c.sim);
  Traced t = RunTraced(c, world, {.frame_stride = 0, .pose_stride = 4});
  const auto j = ReplayJson(*t.trace);
  ASSERT_TRUE(j.contains("bystanders"));
  ASSERT_EQ(j["bystanders"].size(), t.trace->steps.size());
  EXPECT_EQ(j["bystanders"][0].size(), 6u);  // x, y, yaw of each
  EXPECT_NEAR(j["bystanders"][0][0].get<double>(), t.log.scenario.bystanders[0].pose.x, 1e-3);
  const fs::path dir = test_support::FreshTempDir("trace", "bystanders");
  const std::string path = (dir / "by.mcap").string();
  WriteMcap(*t.trace, path);
  // the scene updates (JSON) sit in zstd-compressed chunks: decompress every zstd frame
  const std::string bytes = ReadFile(path);
  std::string plain_text;
  const std::string magic("\x28\xb5\x2f\xfd", 4);
  for (size_t at = bytes.find(magic); at != std::string::npos; at = bytes.find(magic, at + 4)) {
    const size_t framed = ZSTD_findFrameCompressedSize(bytes.data() + at, bytes.size() - at);
    if (ZSTD_isError(framed)) continue;
    const unsigned long long n = ZSTD_getFrameContentSize(bytes.data() + at, framed);
    if (n == ZSTD_CONTENTSIZE_ERROR || n == ZSTD_CONTENTSIZE_UNKNOWN) continue;
    std::string out(n, '\0');
    if (!ZSTD_isError(ZSTD_decompress(out.data(), n, bytes.data() + at, framed))) plain_text += out;
  }
  EXPECT_NE(plain_text.find("\"person\""), std::string::npos);  // the decompression worked
  EXPECT_NE(plain_text.find("\"bystanders\""), std::string::npos);
  // without bystanders the replay has no such key
  ProjectConfig plain = DemoConfig();
  sim::World w2 = sim::World::Create(plain.sim);
  EXPECT_FALSE(ReplayJson(*RunTraced(plain, w2, {.frame_stride = 0, .pose_stride = 4}).trace)
                   .contains("bystanders"));
  fs::remove_all(dir);
}

TEST(Trace, McapHasEveryChannelAndSavesAtomically) {
  const ProjectConfig c = DemoConfig();
  sim::World world = sim::World::Create(c.sim);
  Traced t = RunTraced(c, world, {.frame_stride = 2, .pose_stride = 1});
  const fs::path dir = fs::temp_directory_path() / "g2p_trace_mcap_test";
  fs::remove_all(dir);
  const std::string path = (dir / "sub" / "e.mcap").string();
  WriteMcap(*t.trace, path);
  const std::string f = ReadFile(path);
  EXPECT_EQ(f.substr(0, 8), std::string(mcap::kMagic));
  EXPECT_EQ(f.substr(f.size() - 8), std::string(mcap::kMagic));
  for (const char* name : {"foxglove.CompressedImage", "foxglove.Grid", "foxglove.SceneUpdate",
                           "foxglove.PosesInFrame", "foxglove.FrameTransforms", "foxglove.Log",
                           "/camera/image", "/occupancy", "/scene", "/prediction", "/mpc/plan",
                           "/tf", "/status", "/events"})
    EXPECT_NE(f.find(name), std::string::npos) << name;
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir / "sub")) entries += e.is_regular_file();
  EXPECT_EQ(entries, 1u);  // no temporary file beside it
  fs::remove_all(dir);
}

TEST(Trace, AFullDiskIsAnErrorAndLeavesNoFile) {
  test_support::SmallTmpfs tmpfs(5);
  if (!tmpfs.ok()) GTEST_SKIP() << tmpfs.why();
  const ProjectConfig c = DemoConfig();
  sim::World world = sim::World::Create(c.sim);
  Traced t = RunTraced(c, world, {.frame_stride = 1, .pose_stride = 1});
  const std::string path = tmpfs.dir() + "/e.mcap";
  WriteMcap(*t.trace, path);  // fits when the disk is empty
  const auto size = static_cast<long long>(fs::file_size(path));
  fs::remove(path);
  tmpfs.FillLeaving(size / 2);
  try {
    WriteMcap(*t.trace, path);
    FAIL() << "wrote " << size << " bytes into " << size / 2;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(test_support::SmallTmpfs::Temporaries(tmpfs.dir()), std::vector<std::string>{});
}

}  // namespace
}  // namespace g2p::eval
