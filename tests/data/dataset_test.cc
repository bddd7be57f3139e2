#include "g2p/data/dataset.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <thread>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/data/sampler.h"
#include "data_test_support.h"
#include "g2p_test_support.h"

namespace g2p::data {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  // per process: ctest runs the tests of this file in parallel processes, and two suites'
  // SetUpTestSuite must not clear each other's files
  const fs::path dir = fs::path(G2P_BINARY_DIR) / "test_tmp" / "data" /
                       (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string RunShell(const std::string& cmd, int* rc) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  *rc = pclose(p);
  return out;
}

using test_support::ErrorOf;

TEST(DatasetTest, RoundTripWithAttributesAndMasks) {
  const std::string dir = TempDir("roundtrip");
  const std::string path = dir + "/demos.h5";
  std::vector<Episode> eps = {MakeEpisode(0, 20, "left", "train"),
                              MakeEpisode(1, 25, "circle", "valid"),
                              MakeEpisode(2, 30, "follow", "train")};
  WriteDataset(path, eps, R"({"collect": {"seed": 7}})");
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(TempPathFor(path)));

  const auto demos = ListDemos({path});
  ASSERT_EQ(demos.size(), 3u);
  EXPECT_EQ(demos[1].name, "demo_1");
  EXPECT_EQ(demos[1].gesture, "circle");
  EXPECT_EQ(demos[1].split, "valid");
  EXPECT_EQ(demos[0].split, "train");
  EXPECT_EQ(demos[1].length, 25);
  EXPECT_EQ(demos[1].seed, 0xF000000000000001ull);
  EXPECT_EQ(demos[1].retries, 1);
  EXPECT_NEAR(demos[1].duration_s, 2.4, 1e-12);
  EXPECT_EQ(demos[2].image_size, 8);
  EXPECT_EQ(demos[2].grid_size, 6);
  EXPECT_EQ(ReadConfigJson(path), R"({"collect": {"seed": 7}})");

  const Episode back = ReadEpisode(path, "demo_2");
  EXPECT_EQ(back.rgb, eps[2].rgb);
  EXPECT_EQ(back.occupancy, eps[2].occupancy);
  EXPECT_EQ(back.pose, eps[2].pose);
  EXPECT_EQ(back.goal, eps[2].goal);
  EXPECT_EQ(back.actions, eps[2].actions);
  EXPECT_EQ(back.person, eps[2].person);
  EXPECT_EQ(back.gesture, "follow");
  EXPECT_EQ(back.verdict_json, eps[2].verdict_json);
  EXPECT_EQ(back.scenario_json, eps[2].scenario_json);
  const Episode light = ReadEpisode(path, "demo_2", false);
  EXPECT_TRUE(light.rgb.empty());
  EXPECT_EQ(light.pose, eps[2].pose);
}

TEST(DatasetTest, OpensInH5pyWithShapesAndAttributes) {
  const std::string dir = TempDir("h5py");
  const std::string path = dir + "/demos.h5";
  WriteDataset(
      path,
      {MakeEpisode(0, 20, "left", "train", 16, 12), MakeEpisode(3, 11, "right", "valid", 16, 12)},
      R"({"k": 10})");
  const std::string script = R"(
import h5py, json, sys
f = h5py.File(sys.argv[1], 'r')
d = f['data']
assert d.attrs['total'] == 31, d.attrs['total']
assert json.loads(d.attrs['config'])['k'] == 10
assert sorted(d.keys()) == ['demo_0', 'demo_3'], list(d.keys())
g = d['demo_3']
assert g['obs/rgb'].shape == (11, 16, 16, 3) and g['obs/rgb'].dtype == 'uint8'
assert g['obs/occupancy'].shape == (11, 12, 12) and g['obs/occupancy'].dtype == 'int8'
assert g['obs/pose'].shape == (11, 3) and g['obs/goal'].shape == (11, 2)
assert g['actions'].shape == (11, 2)
assert g['obs/rgb'].compression == 'gzip' and g['obs/rgb'].shuffle
assert g['obs/rgb'].chunks == (4, 16, 16, 3), g['obs/rgb'].chunks
assert g.attrs['gesture'] == 'right' and g.attrs['num_samples'] == 11
assert g.attrs['seed'] == 0xF000000000000003
assert abs(g.attrs['duration'] - 1.0) < 1e-12
assert json.loads(g.attrs['verdict'])['passed'] is True
assert int(g['obs/rgb'][5, 0, 0, 0]) == 8
assert [m.decode() for m in f['mask/train'][:]] == ['demo_0']
assert [m.decode() for m in f['mask/valid'][:]] == ['demo_3']
print('h5py ok')
)";
  const std::string py = dir + "/check.py";
  WriteFileAtomic(py, script);
  int rc = 0;
  const std::string out = RunShell("/usr/bin/python3 " + py + " " + path, &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("h5py ok"), std::string::npos) << out;
}

TEST(DatasetTest, SameDemosGiveByteIdenticalFiles) {
  const std::string dir = TempDir("determinism");
  std::vector<Episode> eps = {MakeEpisode(0, 20, "left", "train"),
                              MakeEpisode(1, 12, "circle", "valid")};
  WriteDataset(dir + "/a.h5", eps, "{}");
  // a second later, so any embedded timestamp would differ
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  WriteDataset(dir + "/b.h5", eps, "{}");
  EXPECT_EQ(ReadFile(dir + "/a.h5"), ReadFile(dir + "/b.h5"));
}

TEST(DatasetTest, UnfinishedWriterLeavesNothing) {
  const std::string dir = TempDir("unfinished");
  const std::string path = dir + "/demos.h5";
  {
    DatasetWriter w(path);
    w.Add(MakeEpisode(0, 10, "left", "train"));
    EXPECT_TRUE(fs::exists(TempPathFor(path)));
    EXPECT_FALSE(fs::exists(path));
    EXPECT_NE(ErrorOf([&] { w.Add(MakeEpisode(0, 10, "left", "train")); }).find("duplicate demo"),
              std::string::npos);
    Episode bad = MakeEpisode(1, 10, "left", "train");
    bad.occupancy.pop_back();
    EXPECT_NE(ErrorOf([&] { w.Add(bad); }).find("obs/occupancy has 359 values"), std::string::npos)
        << ErrorOf([&] { w.Add(bad); });
  }
  EXPECT_FALSE(fs::exists(TempPathFor(path)));
  EXPECT_FALSE(fs::exists(path));
}

TEST(DatasetTest, MergeCopiesDemosInEpisodeOrder) {
  const std::string dir = TempDir("merge");
  WriteDataset(dir + "/p2.h5", {MakeEpisode(2, 9, "left", "train")});
  WriteDataset(dir + "/p0.h5",
               {MakeEpisode(10, 7, "right", "valid"), MakeEpisode(0, 5, "left", "train")});
  DatasetWriter w(dir + "/all.h5");
  w.CopyDemosFrom(dir + "/p0.h5");
  w.CopyDemosFrom(dir + "/p2.h5");
  EXPECT_EQ(w.total_samples(), 21);
  w.Finish("{}");
  const auto demos = ListDemos({dir + "/all.h5"});
  ASSERT_EQ(demos.size(), 3u);
  EXPECT_EQ(demos[0].name, "demo_0");
  EXPECT_EQ(demos[1].name, "demo_2");
  EXPECT_EQ(demos[2].name, "demo_10");
  EXPECT_EQ(demos[2].split, "valid");
  EXPECT_EQ(ReadEpisode(dir + "/all.h5", "demo_10").rgb, MakeEpisode(10, 7, "right", "valid").rgb);
}

class WindowsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TempDir("windows");
    WriteDataset(dir_ + "/a.h5",
                 {MakeEpisode(0, 20, "left", "train"), MakeEpisode(1, 15, "circle", "valid")});
    WriteDataset(dir_ + "/b.h5", {MakeEpisode(2, 12, "right", "train")});
  }
  std::string dir_;
};

TEST_F(WindowsTest, SplitAndGestureFilters) {
  WindowOptions o;
  o.k = 4;
  o.l = 3;
  auto train = Hdf5Windows::Open({dir_ + "/a.h5", dir_ + "/b.h5"}, o);
  EXPECT_EQ(train->size(), 20 + 12);  // every step of both training demos
  EXPECT_EQ(train->shape(), (WindowShape{4, 3, 8, 6}));
  ASSERT_EQ(train->demos().size(), 2u);
  EXPECT_EQ(train->Locate(25), (std::pair<int, int64_t>{1, 5}));
  o.split = "valid";
  EXPECT_EQ(Hdf5Windows::Open({dir_ + "/a.h5", dir_ + "/b.h5"}, o)->size(), 15);
  o.split = "all";
  o.gestures = {"right", "circle"};
  EXPECT_EQ(Hdf5Windows::Open({dir_ + "/a.h5", dir_ + "/b.h5"}, o)->size(), 15 + 12);
  o.pad_end = false;
  EXPECT_EQ(Hdf5Windows::Open({dir_ + "/a.h5", dir_ + "/b.h5"}, o)->size(), 12 + 9);
  o.gestures = {"follow"};
  EXPECT_NE(ErrorOf([&] { Hdf5Windows::Open({dir_ + "/a.h5"}, o); }).find("no demos"),
            std::string::npos);
  o.split = "test";
  EXPECT_NE(ErrorOf([&] { Hdf5Windows::Open({dir_ + "/a.h5"}, o); }).find("split must be"),
            std::string::npos);
}

TEST_F(WindowsTest, WindowContentAndPadding) {
  WindowOptions o;
  o.k = 4;
  o.l = 3;
  auto w = Hdf5Windows::Open({dir_ + "/a.h5", dir_ + "/b.h5"}, o);
  const Episode e = MakeEpisode(0, 20, "left", "train");
  Window win;
  // n = 1: frames 0, 0, 0, 1 (the first repeats)
  w->Get(1, &win);
  ASSERT_EQ(win.rgb.size(), 4u * 8 * 8 * 3);
  ASSERT_EQ(win.occupancy.size(), 4u * 6 * 6);
  const size_t fr = 8 * 8 * 3, fo = 6 * 6;
  EXPECT_EQ(win.rgb[0 * fr], 0);
  EXPECT_EQ(win.rgb[2 * fr + 5], 0);
  EXPECT_EQ(win.rgb[3 * fr], 1);
  EXPECT_EQ(win.occupancy[3 * fo + 7], 1);
  EXPECT_EQ(win.gesture, "left");
  std::array<float, 2> tau{};
  std::vector<float> deltas;
  WindowTargets(e.pose, e.goal, 1, 3, &tau, &deltas);
  EXPECT_EQ(win.tau, tau);
  EXPECT_EQ(win.deltas, deltas);
  // n = 10: frames 7..10
  w->Get(10, &win);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(win.rgb[j * fr + 3], 7 + j);
  // last window of demo_0: zero deltas past the end
  w->Get(19, &win);
  EXPECT_EQ(win.deltas, std::vector<float>(6, 0.0f));
  // the second file's demo (index 2): rgb value = t + 2
  w->Get(20 + 5, &win);
  EXPECT_EQ(win.rgb[3 * fr], 5 + 2);
  EXPECT_EQ(win.gesture, "right");
  EXPECT_THROW(w->Get(w->size(), &win), Error);
}

TEST_F(WindowsTest, GetIsThreadSafe) {
  WindowOptions o;
  o.k = 5;
  o.l = 4;
  o.cache_demos = 1;  // force handle churn across threads
  auto w = Hdf5Windows::Open({dir_ + "/a.h5", dir_ + "/b.h5"}, o);
  std::atomic<int> bad{0};
  std::vector<std::thread> threads;
  for (int th = 0; th < 4; ++th)
    threads.emplace_back([&, th] {
      Window win;
      for (int it = 0; it < 200; ++it) {
        const int64_t i = (it * 7 + th * 13) % w->size();
        w->Get(i, &win);
        const auto [d, n] = w->Locate(i);
        const int64_t index = w->demos()[size_t(d)].index;
        if (win.rgb[4 * 8 * 8 * 3] != uint8_t((n + index) % 256)) ++bad;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(bad.load(), 0);
}

// every window's frames, for chunked+deflated, chunked-only and contiguous (h5py) layouts
TEST(WindowLayoutsTest, EveryWindowHasTheRightFrames) {
  const std::string dir = TempDir("layouts");
  const std::vector<Episode> eps = {MakeEpisode(0, 23, "left", "train"),
                                    MakeEpisode(1, 9, "right", "train")};
  WriteDataset(dir + "/deflate.h5", eps, "{}", {4, 4, true});
  WriteDataset(dir + "/plain.h5", eps, "{}", {0, 3, false});
  WriteDataset(dir + "/contiguous.h5", eps, "{}", {4, 4, true});
  int rc = 0;
  const std::string out =
      RunShell("/usr/bin/python3 -c \"import h5py; f = h5py.File('" + dir +
                   "/contiguous.h5', 'r+')\n"
                   "for d in ['demo_0', 'demo_1']:\n"
                   "  for k in ['obs/rgb', 'obs/occupancy']:\n"
                   "    a = f['data/' + d + '/' + k][:]; del f['data/' + d + '/' + k]\n"
                   "    f['data/' + d + '/' + k] = a\n"
                   "f.close()\"",
               &rc);
  ASSERT_EQ(rc, 0) << out;
  for (const char* name : {"deflate.h5", "plain.h5", "contiguous.h5"}) {
    WindowOptions o;
    o.k = 6;
    o.l = 2;
    auto w = Hdf5Windows::Open({dir + "/" + name}, o);
    ASSERT_EQ(w->size(), 23 + 9);
    Window win;
    int bad = 0;
    for (int64_t i = 0; i < w->size(); ++i) {
      w->Get(i, &win);
      const auto [d, n] = w->Locate(i);
      const int64_t index = w->demos()[size_t(d)].index;
      for (int j = 0; j < 6; ++j) {
        const int64_t t = std::max<int64_t>(0, n - 5 + j);
        bad += win.rgb[size_t(j) * 8 * 8 * 3 + 17] != uint8_t((t + index) % 256);
        bad += win.occupancy[size_t(j) * 6 * 6 + 5] != int8_t(t % 100);
      }
    }
    EXPECT_EQ(bad, 0) << name;
  }
}

TEST(ChannelsTest, ChannelsRoundTripAndOpenInH5py) {
  const std::string dir = TempDir("channels");
  const std::string path = dir + "/demos.h5";
  WriteDataset(path, {WithChannels(MakeEpisode(0, 5, "left", "train")),
                      WithChannels(MakeEpisode(1, 4, "right", "valid"))});
  const std::vector<DemoInfo> demos = ListDemos({path});
  ASSERT_EQ(demos.size(), 2u);
  EXPECT_EQ(demos[0].channels, (std::vector<std::string>{"bump", "speed"}));  // name order
  const Episode e = ReadEpisode(path, "demo_1", false);
  ASSERT_EQ(e.channels.size(), 2u);
  EXPECT_EQ(e.channels[1].name, "speed");
  EXPECT_EQ(e.channels[1].mirror, (std::vector<float>{1.f, -1.f}));
  EXPECT_EQ(e.channels[1].values, (std::vector<float>{0, 0, 1, -1, 2, -2, 3, -3}));
  EXPECT_EQ(e.channels[0].values, (std::vector<float>{10, 11, 12, 13}));
  // a demo without channels reads as before, and h5py sees obs/<name> (T, dim) float32
  WriteDataset(dir + "/plain.h5", {MakeEpisode(0, 3, "left", "train")});
  EXPECT_TRUE(ReadEpisode(dir + "/plain.h5", "demo_0", false).channels.empty());
  const std::string py = dir + "/check.py";
  WriteFileAtomic(py, R"(
import h5py, sys
g = h5py.File(sys.argv[1], 'r')['data/demo_1/obs']
assert g['speed'].shape == (4, 2) and g['speed'].dtype == 'float32', g['speed']
assert list(g['speed'].attrs['mirror']) == [1.0, -1.0]
assert float(g['bump'][3, 0]) == 13.0
print('channels ok')
)");
  int rc = 0;
  const std::string out = RunShell("/usr/bin/python3 " + py + " " + path, &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("channels ok"), std::string::npos) << out;
}

TEST(ChannelsTest, WindowsCarryTheNamedChannelsOldestFirst) {
  const std::string dir = TempDir("channel_windows");
  WriteDataset(dir + "/a.h5", {WithChannels(MakeEpisode(0, 6, "left", "train")),
                               WithChannels(MakeEpisode(2, 4, "right", "train"))});
  WindowOptions o;
  o.k = 3;
  o.l = 2;
  o.inputs = {"speed", "bump"};
  auto w = Hdf5Windows::Open({dir + "/a.h5"}, o);
  EXPECT_EQ(w->shape().inputs, o.inputs);
  EXPECT_EQ(w->shape().input_mirror, (std::vector<float>{1.f, -1.f, 1.f}));
  Window win;
  w->Get(1, &win);  // steps 0, 0, 1 (the first repeats), per step (t, -t, 10 * index + t)
  EXPECT_EQ(win.inputs, (std::vector<float>{0, 0, 0, 0, 0, 0, 1, -1, 1}));
  w->Get(6 + 3, &win);  // the second demo's last step: 1, 2, 3
  EXPECT_EQ(win.inputs, (std::vector<float>{1, -1, 21, 2, -2, 22, 3, -3, 23}));
  // without inputs the windows carry none, as before
  o.inputs.clear();
  auto plain = Hdf5Windows::Open({dir + "/a.h5"}, o);
  plain->Get(1, &win);
  EXPECT_TRUE(win.inputs.empty());
  EXPECT_EQ(plain->shape().input_dim(), 0);
}

TEST(ChannelsTest, AMissingOrDifferentChannelIsAnErrorNamingTheDemo) {
  const std::string dir = TempDir("channel_errors");
  WriteDataset(dir + "/a.h5", {WithChannels(MakeEpisode(0, 4, "left", "train"))});
  WriteDataset(dir + "/plain.h5", {MakeEpisode(5, 4, "left", "train")});
  Episode flipped = WithChannels(MakeEpisode(7, 4, "left", "train"));
  flipped.channels[0].mirror = {-1.f, -1.f};
  WriteDataset(dir + "/flipped.h5", {flipped});
  WindowOptions o;
  o.k = 2;
  o.l = 2;
  o.inputs = {"speed"};
  const std::string missing = ErrorOf([&] { Hdf5Windows::Open({dir + "/a.h5", dir + "/plain.h5"}, o); });
  EXPECT_NE(missing.find("plain.h5: /data/demo_5 has no observation channel 'speed'"),
            std::string::npos) << missing;
  const std::string other =
      ErrorOf([&] { Hdf5Windows::Open({dir + "/a.h5", dir + "/flipped.h5"}, o); });
  EXPECT_NE(other.find("/data/demo_7: the input channels speed have other sizes or mirror signs"),
            std::string::npos) << other;
  o.inputs = {"speed", "speed"};
  EXPECT_NE(ErrorOf([&] { Hdf5Windows::Open({dir + "/a.h5"}, o); }).find("named twice"),
            std::string::npos);
  o.inputs = {"rgb"};
  EXPECT_NE(ErrorOf([&] { Hdf5Windows::Open({dir + "/a.h5"}, o); }).find("reserved"),
            std::string::npos);
}

// NaN or inf in a demonstration is an error where it enters, naming the demo, field and sample
TEST(DatasetErrorsTest, NonFiniteValuesNameTheDemoFieldAndSample) {
  const std::string dir = TempDir("nonfinite");
  Episode e = MakeEpisode(3, 6, "left", "train");
  e.pose[3 * 4 + 1] = std::nan("");
  WriteDataset(dir + "/pose.h5", {e});
  WindowOptions o;
  o.k = 2;
  o.l = 2;
  const std::string w = ErrorOf([&] { Hdf5Windows::Open({dir + "/pose.h5"}, o); });
  EXPECT_NE(w.find("pose.h5: /data/demo_3/obs/pose has a non-finite value (nan) at sample 4"),
            std::string::npos) << w;
  EXPECT_NE(ErrorOf([&] { ReadEpisode(dir + "/pose.h5", "demo_3", false); }).find("obs/pose"),
            std::string::npos);
  Episode a = MakeEpisode(1, 4, "left", "train");
  a.actions[5] = std::numeric_limits<double>::infinity();
  WriteDataset(dir + "/actions.h5", {a});
  EXPECT_NE(ErrorOf([&] { ReadEpisode(dir + "/actions.h5", "demo_1", false); })
                .find("/data/demo_1/actions has a non-finite value (inf) at sample 2"),
            std::string::npos);
  Episode c = WithChannels(MakeEpisode(2, 4, "left", "train"));
  c.channels[0].values[1] = std::nanf("");  // "speed", sample 0
  WriteDataset(dir + "/channel.h5", {c});
  o.inputs = {"speed"};
  EXPECT_NE(ErrorOf([&] { Hdf5Windows::Open({dir + "/channel.h5"}, o); })
                .find("/data/demo_2/obs/speed has a non-finite value (nan) at sample 0"),
            std::string::npos);
}

TEST(DatasetErrorsTest, CorruptAndTruncatedFilesNameTheFile) {
  const std::string dir = TempDir("corrupt");
  const std::string path = dir + "/demos.h5";
  WriteDataset(path, {MakeEpisode(0, 40, "left", "train", 32, 32)});
  // truncated to half
  const std::string half = dir + "/half.h5";
  fs::copy_file(path, half);
  fs::resize_file(half, fs::file_size(path) / 2);
  std::string msg = ErrorOf([&] { ListDemos({half}); });
  EXPECT_NE(msg.find(half), std::string::npos) << msg;
  EXPECT_NE(msg.find("corrupt or truncated"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated file"), std::string::npos) << msg;  // HDF5's own reason
  // not HDF5 at all
  const std::string junk = dir + "/junk.h5";
  WriteFileAtomic(junk, std::string(4096, 'x'));
  msg = ErrorOf([&] { ListDemos({junk}); });
  EXPECT_NE(msg.find(junk), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a readable HDF5"), std::string::npos) << msg;
  // absent
  msg = ErrorOf([&] { Hdf5Windows::Open({dir + "/nope.h5"}, {}); });
  EXPECT_NE(msg.find("nope.h5: no such dataset file"), std::string::npos) << msg;
}

TEST(DatasetErrorsTest, MissingFieldsNameFileAndField) {
  const std::string dir = TempDir("missing");
  struct Case {
    const char* edit;
    const char* expect;
  } cases[] = {
      {"del f['data/demo_0/obs/occupancy']", "/data/demo_0: missing dataset 'obs/occupancy'"},
      {"del f['data/demo_0/actions']", "/data/demo_0: missing dataset 'actions'"},
      {"del f['data/demo_0'].attrs['gesture']", "/data/demo_0: missing attribute 'gesture'"},
      {"del f['mask/valid']", "missing dataset 'mask/valid'"},
      {"del f['data/demo_0/obs/goal']; f['data/demo_0/obs/goal'] = [[0.0, 0.0, 0.0]]",
       "/data/demo_0/obs/goal: shape (1, 3) but expected (10, 2)"},
      {"del f['data']", "missing group '/data'"},
      // fuzzed: HDF5 wrote all three values into the reader's one double (a stack overflow)
      {"f['data/demo_0'].attrs['dt'] = [0.1, 0.1, 0.1]",
       "/data/demo_0: attribute 'dt' has 3 values, expected one"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = dir + "/case" + std::to_string(i++) + ".h5";
    WriteDataset(path, {MakeEpisode(0, 10, "left", "train")});
    int rc = 0;
    const std::string out = RunShell("/usr/bin/python3 -c \"import h5py; f = h5py.File('" + path +
                                         "', 'r+'); " + c.edit + "; f.close()\"",
                                     &rc);
    ASSERT_EQ(rc, 0) << out;
    const std::string msg = ErrorOf([&] { ListDemos({path}); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
  }
  // fuzzed: a person track of another length overran the buffer it was read into
  const std::string path = dir + "/person.h5";
  WriteDataset(path, {MakeEpisode(0, 10, "left", "train")});
  int rc = 0;
  const std::string out = RunShell("/usr/bin/python3 -c \"import h5py; f = h5py.File('" + path +
                                       "', 'r+'); del f['data/demo_0/person']; "
                                       "f['data/demo_0/person'] = [[0.0, 0.0, 0.0]] * 50\"",
                                   &rc);
  ASSERT_EQ(rc, 0) << out;
  const std::string msg = ErrorOf([&] { ReadEpisode(path, "demo_0", false); });
  EXPECT_NE(msg.find("/data/demo_0/person has 150 values, expected 30"), std::string::npos) << msg;
}

}  // namespace
}  // namespace g2p::data

namespace g2p::data {
namespace {

// a DAgger rollout's label_start: written only when set, read back, its windows start there, and
// a value outside the demo is an error naming it
TEST(DatasetTest, LabelStartMovesTheFirstWindow) {
  const std::string dir = TempDir("label_start");
  const std::string path = dir + "/rollouts.h5";
  Episode plain = MakeEpisode(0, 30, "left", "train");
  Episode rollout = MakeEpisode(1, 30, "left", "train");
  rollout.label_start = 12;
  WriteDataset(path, {plain, rollout});
  const auto demos = ListDemos({path});
  ASSERT_EQ(demos.size(), 2u);
  EXPECT_EQ(demos[0].label_start, 0);
  EXPECT_EQ(demos[1].label_start, 12);
  EXPECT_EQ(ReadEpisode(path, "demo_1", false).label_start, 12);
  WindowOptions o;
  o.split = "all";
  o.l = 10;
  const auto w = Hdf5Windows::Open({path}, o);
  const int64_t n = WindowCount(30, o.l, o.pad_end);
  EXPECT_EQ(w->size(), n + (n - 12));
  EXPECT_EQ(w->Locate(n), std::make_pair(1, int64_t(12)));  // the rollout's first window
  EXPECT_EQ(w->Locate(n - 1), std::make_pair(0, n - 1));
  Window a;
  w->Get(n, &a);
  EXPECT_EQ(a.deltas.size(), size_t(2 * o.l));
  // out of range: one error naming the file and the demo
  rollout.label_start = 30;
  const std::string bad = dir + "/bad.h5";
  WriteDataset(bad, {rollout});
  const std::string err = test_support::ErrorOf([&] { ListDemos({bad}); });
  EXPECT_NE(err.find("label_start = 30"), std::string::npos) << err;
  EXPECT_NE(err.find("demo_1"), std::string::npos) << err;
}

// train --head-data: the demos of a head-only file give a window at every step, label_start
// ignored, each marked head_only; the other files' windows are as before; a head-only file that
// is not one of the files is an error naming it
TEST(DatasetTest, HeadOnlyFilesGiveEveryStepWithoutDeltaTargets) {
  const std::string dir = TempDir("head_only");
  const std::string demos = dir + "/demos.h5", rollouts = dir + "/rollouts.h5";
  WriteDataset(demos, {MakeEpisode(0, 30, "left", "train")});
  Episode rollout = MakeEpisode(1, 30, "right", "train");
  rollout.label_start = 12;
  WriteDataset(rollouts, {rollout});
  WindowOptions o;
  o.split = "all";
  o.l = 10;
  const int64_t n = WindowCount(30, o.l, o.pad_end);
  EXPECT_EQ(Hdf5Windows::Open({demos, rollouts}, o)->size(), n + (n - 12));
  o.head_only = {rollouts};
  const auto w = Hdf5Windows::Open({demos, rollouts}, o);
  ASSERT_EQ(w->size(), 2 * n);
  EXPECT_EQ(w->Locate(n), std::make_pair(1, int64_t(0)));  // the rollout's learner part too
  EXPECT_FALSE(w->demos()[0].head_only);
  EXPECT_TRUE(w->demos()[1].head_only);
  Window a, b;
  w->Get(n - 1, &a);
  w->Get(n, &b);
  EXPECT_FALSE(a.head_only);
  EXPECT_TRUE(b.head_only);
  EXPECT_EQ(b.gesture, "right");
  EXPECT_EQ(b.deltas.size(), size_t(2 * o.l));
  o.head_only = {dir + "/other.h5"};
  const std::string err = test_support::ErrorOf([&] { Hdf5Windows::Open({demos, rollouts}, o); });
  EXPECT_NE(err.find("other.h5"), std::string::npos) << err;
}

}  // namespace
}  // namespace g2p::data
