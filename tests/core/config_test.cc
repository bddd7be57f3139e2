#include "g2p/core/config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "g2p/core/fileio.h"

namespace g2p {
namespace {

struct TermConfig {
  bool enabled = true;
  double weight = 1.0;
  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "turn the term on or off");
    v("weight", weight, "scale");
  }
  void Validate() const { Require(weight >= 0, "weight must be >= 0, got {}", weight); }
};

struct TestConfig {
  std::string name;
  int horizon = 30;
  double dt = 0.1;
  std::vector<double> limits = {0.8, 1.2};
  std::array<double, 3> origin = {0, 0, 0};
  std::vector<std::string> gestures = {"left", "right"};
  TermConfig goal;
  std::vector<TermConfig> extra;
  uint64_t seed = 1;
  template <class V>
  void Visit(V& v) {
    v.Required("name", name, "run name");
    v("horizon", horizon, "steps");
    v("dt", dt, "s");
    v("limits", limits);
    v("origin", origin);
    v("gestures", gestures);
    v("goal", goal);
    v("extra", extra);
    v("seed", seed);
  }
};

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class ConfigFileTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text, const std::string& suffix = "") {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("g2p_config_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string path = (dir / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + suffix + ".yaml")).string();
    WriteFileAtomic(path, text);
    return path;
  }
};

TEST_F(ConfigFileTest, ReadsValuesAndKeepsDefaults) {
  const auto path = Write("name: demo\nhorizon: 40\ngoal:\n  weight: 2.5\nextra:\n  - {weight: 3}\n");
  const auto c = LoadConfig<TestConfig>(path);
  EXPECT_EQ(c.name, "demo");
  EXPECT_EQ(c.horizon, 40);
  EXPECT_DOUBLE_EQ(c.dt, 0.1);
  EXPECT_DOUBLE_EQ(c.goal.weight, 2.5);
  EXPECT_TRUE(c.goal.enabled);
  ASSERT_EQ(c.extra.size(), 1u);
  EXPECT_DOUBLE_EQ(c.extra[0].weight, 3.0);
}

TEST_F(ConfigFileTest, UnknownKeyNamesKeyFileAndLine) {
  const auto path = Write("name: demo\ngoal:\n  weight: 2\n  wieght: 3\n");
  const std::string e = ErrorOf([&] { LoadConfig<TestConfig>(path); });
  EXPECT_NE(e.find("unknown key 'goal.wieght'"), std::string::npos) << e;
  EXPECT_NE(e.find(path + ":4"), std::string::npos) << e;
}

TEST_F(ConfigFileTest, WrongTypeNamesKeyFileAndLine) {
  const auto path = Write("name: demo\nhorizon: thirty\n");
  const std::string e = ErrorOf([&] { LoadConfig<TestConfig>(path); });
  EXPECT_NE(e.find("key 'horizon' expects an integer, got 'thirty'"), std::string::npos) << e;
  EXPECT_NE(e.find(path + ":2"), std::string::npos) << e;
  const auto path2 = Write("name: demo\nlimits: 3\n");
  EXPECT_NE(ErrorOf([&] { LoadConfig<TestConfig>(path2); }).find("'limits' expects a list"),
            std::string::npos);
  const auto path3 = Write("name: demo\norigin: [1, 2]\n");
  EXPECT_NE(ErrorOf([&] { LoadConfig<TestConfig>(path3); }).find("expects a list of 3 values"),
            std::string::npos);
  const auto path4 = Write("name: demo\nhorizon: 2.5\n");
  EXPECT_NE(ErrorOf([&] { LoadConfig<TestConfig>(path4); }).find("expects an integer"),
            std::string::npos);
}

TEST_F(ConfigFileTest, MissingRequiredKeyIsAnError) {
  const auto path = Write("horizon: 3\n");
  const std::string e = ErrorOf([&] { LoadConfig<TestConfig>(path); });
  EXPECT_NE(e.find("missing required key 'name'"), std::string::npos) << e;
  EXPECT_NE(e.find(path), std::string::npos) << e;
}

TEST_F(ConfigFileTest, ValidateFailureNamesTheSection) {
  const auto path = Write("name: x\ngoal:\n  weight: -1\n");
  const std::string e = ErrorOf([&] { LoadConfig<TestConfig>(path); });
  EXPECT_NE(e.find("invalid 'goal'"), std::string::npos) << e;
  EXPECT_NE(e.find("weight must be >= 0"), std::string::npos) << e;
  EXPECT_NE(e.find(path + ":3"), std::string::npos) << e;
}

TEST_F(ConfigFileTest, MalformedYamlAndMissingFile) {
  const auto path = Write("name: [unclosed\n");
  EXPECT_NE(ErrorOf([&] { LoadConfig<TestConfig>(path); }).find("malformed YAML"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadConfig<TestConfig>("/nonexistent/x.yaml"); })
                .find("'/nonexistent/x.yaml' does not exist"),
            std::string::npos);
}

TEST_F(ConfigFileTest, OverridesApplyAndAreNamedInErrors) {
  const auto path = Write("name: demo\ngoal:\n  weight: 2\n");
  const auto c = LoadConfig<TestConfig>(
      path, {"goal.weight=7", "horizon=12", "limits=[1, 2, 3]", "goal.enabled=false"});
  EXPECT_DOUBLE_EQ(c.goal.weight, 7.0);
  EXPECT_FALSE(c.goal.enabled);
  EXPECT_EQ(c.horizon, 12);
  EXPECT_EQ(c.limits, (std::vector<double>{1, 2, 3}));
  std::string e = ErrorOf([&] { LoadConfig<TestConfig>(path, {"goal.wieght=1"}); });
  EXPECT_NE(e.find("command-line override 'goal.wieght=1'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'goal.wieght'"), std::string::npos) << e;
  e = ErrorOf([&] { LoadConfig<TestConfig>(path, {"horizon=abc"}); });
  EXPECT_NE(e.find("command-line override 'horizon=abc'"), std::string::npos) << e;
  e = ErrorOf([&] { LoadConfig<TestConfig>(path, {"horizon"}); });
  EXPECT_NE(e.find("expected key.sub=value"), std::string::npos) << e;
  // defaults only, plus overrides
  EXPECT_EQ(LoadConfig<TestConfig>("", {"name=x"}).name, "x");
  // a --set that makes an unknown section is named, not the file it was applied to
  e = ErrorOf([&] { LoadConfig<TestConfig>(path, {"sim.sensors=[odometry]"}); });
  EXPECT_NE(e.find("command-line override 'sim.sensors=[odometry]': unknown key 'sim'"),
            std::string::npos) << e;
}

TEST_F(ConfigFileTest, AFileThatSetsNothingIsWarnedAbout) {
  const auto path = Write("# only a comment\n");
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const auto c = LoadConfig<TestConfig>(std::vector<std::string>{path, Write("name: y\n", "_2")});
  const std::string out = ::testing::internal::GetCapturedStdout() +
                          ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(c.name, "y");
  EXPECT_NE(out.find("config file '" + path + "' sets nothing"), std::string::npos) << out;
}

// Overlays: later files override earlier ones key by key (maps merge, scalars and lists
// replace, an empty section keeps the base's), --set wins over every file, and an error names the
// file and line that set the offending key.
TEST_F(ConfigFileTest, OverlaysMergeKeyByKeyAndNameTheirFileInErrors) {
  const auto base = Write("name: base\nhorizon: 40\nlimits: [1, 2, 3]\ngoal:\n  weight: 2\n  enabled: false\n");
  const auto over = Write("horizon: 50\nlimits: [9]\ngoal:\n  weight: 3\n", "_over");
  const auto empty = Write("goal:\n", "_empty");
  const auto c = LoadConfig<TestConfig>(std::vector<std::string>{base, over, empty});
  EXPECT_EQ(c.name, "base");
  EXPECT_EQ(c.horizon, 50);
  EXPECT_EQ(c.limits, (std::vector<double>{9}));
  EXPECT_DOUBLE_EQ(c.goal.weight, 3.0);
  EXPECT_FALSE(c.goal.enabled) << "the base's key of a merged map survives";
  EXPECT_EQ(LoadConfig<TestConfig>(std::vector<std::string>{base, over}, {"horizon=7"}).horizon, 7);
  // the order matters: the last file wins
  EXPECT_EQ(LoadConfig<TestConfig>(std::vector<std::string>{over, base}).horizon, 40);

  const auto bad = Write("goal:\n  weight: -1\n", "_bad");
  // a section's check fails where the section is, naming what the overlay set inside it
  std::string e = ErrorOf([&] { LoadConfig<TestConfig>(std::vector<std::string>{base, bad}); });
  EXPECT_NE(e.find("goal.weight from " + bad + ":2"), std::string::npos) << e;
  EXPECT_NE(e.find("weight must be >= 0"), std::string::npos) << e;
  e = ErrorOf([&] { LoadConfig<TestConfig>(std::vector<std::string>{base}, {"goal.weight=-2"}); });
  EXPECT_NE(e.find("goal.weight from --set 'goal.weight=-2'"), std::string::npos) << e;
  const auto typo = Write("horizon: 5\ngoal:\n  wieght: 1\n", "_typo");
  e = ErrorOf([&] { LoadConfig<TestConfig>(std::vector<std::string>{base, typo}); });
  EXPECT_NE(e.find(typo + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'goal.wieght'"), std::string::npos) << e;
  // a bad key the base set is still blamed on the base
  const auto base_typo = Write("name: b\nhorizn: 3\n", "_base_typo");
  e = ErrorOf([&] { LoadConfig<TestConfig>(std::vector<std::string>{base_typo, over}); });
  EXPECT_NE(e.find(base_typo + ":2"), std::string::npos) << e;
  // a missing overlay names itself
  e = ErrorOf([&] { LoadConfig<TestConfig>(std::vector<std::string>{base, "/nonexistent/o.yaml"}); });
  EXPECT_NE(e.find("'/nonexistent/o.yaml' does not exist"), std::string::npos) << e;
}

// A repeated key is an error (yaml-cpp would keep the first and ignore the second silently).
TEST_F(ConfigFileTest, RepeatedKeyIsAnError) {
  const auto top = Write("name: a\nhorizon: 3\nname: b\n");
  std::string e = ErrorOf([&] { LoadConfig<TestConfig>(top); });
  EXPECT_NE(e.find(top + ":3: duplicate key 'name' (first set on line 1)"), std::string::npos) << e;
  const auto nested = Write("name: a\ngoal:\n  weight: 1\n  weight: 2\n", "_nested");
  e = ErrorOf([&] { LoadConfig<TestConfig>(nested); });
  EXPECT_NE(e.find(nested + ":4: duplicate key 'goal.weight'"), std::string::npos) << e;
  e = ErrorOf([&] { ParseConfigString<TestConfig>("name: a\nextra:\n  - {weight: 1, weight: 2}\n", "s.yaml"); });
  EXPECT_NE(e.find("duplicate key 'extra[0].weight'"), std::string::npos) << e;
  // a key that is a list (YAML's complex key) is named, not a yaml-cpp bad conversion (fuzzed)
  const auto complex = Write("name: a\n? [x, y]\n: 3\n", "_complex");
  e = ErrorOf([&] { LoadConfig<TestConfig>(complex); });
  EXPECT_NE(e.find(complex + ":2: a key must be a plain name, got a list"), std::string::npos) << e;
}

TEST_F(ConfigFileTest, ResolvedYamlRoundTrips) {
  TestConfig c;
  c.name = "round";
  c.horizon = 17;
  c.dt = 0.123456789012345;
  c.goal.weight = 1e-7;
  c.extra = {TermConfig{false, 4.0}};
  c.seed = 123456789012345ull;
  const std::string yaml = ToYaml(c);
  const auto d = ParseConfigString<TestConfig>(yaml);
  EXPECT_EQ(ToYaml(d), yaml);
  EXPECT_EQ(d.dt, c.dt);
  EXPECT_EQ(d.seed, c.seed);
  EXPECT_EQ(d.extra.size(), 1u);
  EXPECT_FALSE(d.extra[0].enabled);
  const auto path = Write("");
  WriteConfig(c, path);
  EXPECT_EQ(LoadConfig<TestConfig>(path).horizon, 17);
  const auto j = ToJson(c);
  EXPECT_EQ(j["goal"]["weight"].get<double>(), 1e-7);
  EXPECT_EQ(j["gestures"][1].get<std::string>(), "right");
}


// A negative value of a signed int key parses (it was once rejected as "out of range", so
// Validate messages such as "counts must be >= 0" were never reached); an unsigned key refuses it.
TEST_F(ConfigFileTest, NegativeIntKeysParse) {
  EXPECT_EQ(ParseConfigString<TestConfig>("name: x\nhorizon: -3\n").horizon, -3);
  EXPECT_EQ(LoadConfig<TestConfig>(Write("name: x\n"), {"horizon=-4"}).horizon, -4);
  EXPECT_NE(ErrorOf([] { ParseConfigString<TestConfig>("name: x\nseed: -1\n"); })
                .find("out of range"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p
