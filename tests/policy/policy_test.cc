#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "g2p/model/synthetic.h"
#include "g2p/model/train.h"
#include "g2p/policy/episode.h"
#include "g2p/policy/expert_policy.h"
#include "g2p/policy/gesture2path_policy.h"
#include "g2p/policy/mpc_policy.h"
#include "g2p_test_support.h"

namespace g2p::policy {
namespace {

sim::SimConfig TestSim() {
  sim::SimConfig c;
  c.occupancy.size = 128;
  c.occupancy.resolution = 0.1;
  return c;
}

sim::Scenario ScenarioFor(sim::Gesture g, int participant = 1, uint64_t seed = 5) {
  sim::ScenarioConfig sc;
  sc.distractor_probability = 0.0;
  return sim::MakeScenario(sc, sim::RoomConfig{}, g, participant, sim::Pool::kEval, seed);
}

void ExpectCommandsWithinLimits(const EpisodeLog& log, const RobotDescription& robot) {
  for (const auto& s : log.steps) {
    ASSERT_TRUE(s.command.IsFinite()) << "t=" << s.t;
    EXPECT_LE(s.command.v, robot.v_max + 1e-9);
    EXPECT_GE(s.command.v, robot.v_min - 1e-9);
    EXPECT_LE(std::abs(s.command.w), robot.w_max + 1e-9);
  }
}

class PolicyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { world_ = new sim::World(sim::World::Create(TestSim())); }
  static void TearDownTestSuite() {
    delete world_;
    world_ = nullptr;
  }
  static sim::World* world_;
};
sim::World* PolicyTest::world_ = nullptr;

TEST_F(PolicyTest, BaselineReachesTheGoalWithoutCollision) {
  MpcPolicy mpc;
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  const auto log = RunEpisode(*world_, mpc, scenario, 5);
  const auto verdict = judge::Judge(JudgeInputOf(log, *world_));
  EXPECT_TRUE(verdict.goal_reached) << verdict.reason;
  EXPECT_EQ(verdict.collisions, 0);
  EXPECT_FALSE(log.timed_out);
  EXPECT_GT(verdict.min_person_clearance_m, 0.05);  // the MPC keeps a 0.1 m margin
  ExpectCommandsWithinLimits(log, RobotDescription{});
}

// The baseline's nominal speed: the same controller and limits, its forward speed held to the
// cruise speed (the demonstrators'), so it still reaches the goal, only later.
TEST_F(PolicyTest, BaselineCruisesAtItsNominalSpeed) {
  mpc::MpcConfig mpc;
  RobotDescription robot;
  robot.v_max = 1.4;
  MpcPolicy racing(mpc, std::numeric_limits<double>::infinity(), robot), cruising(mpc, 0.35, robot);
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  const auto fast = RunEpisode(*world_, racing, scenario, 5);
  const auto slow = RunEpisode(*world_, cruising, scenario, 5);
  double fast_max = 0, slow_max = 0;
  for (const auto& s : fast.steps) fast_max = std::max(fast_max, s.command.v);
  for (const auto& s : slow.steps) slow_max = std::max(slow_max, s.command.v);
  EXPECT_GT(fast_max, 0.8);
  EXPECT_LE(slow_max, 0.35 + 1e-6);
  EXPECT_GT(slow_max, 0.3);
  const auto fv = judge::Judge(JudgeInputOf(fast, *world_));
  const auto sv = judge::Judge(JudgeInputOf(slow, *world_));
  ASSERT_TRUE(fv.goal_reached && sv.goal_reached) << fv.reason << " / " << sv.reason;
  EXPECT_GT(sv.time_to_goal_s, 2.0 * fv.time_to_goal_s);
}

TEST_F(PolicyTest, ExpertPassesItsJudgeForEveryGesture) {
  ExpertPolicy expert;
  for (auto g : {sim::Gesture::kLeft, sim::Gesture::kRight, sim::Gesture::kCircle,
                 sim::Gesture::kFollow}) {
    const auto scenario = ScenarioFor(g, 2, 11);
    const auto log = RunEpisode(*world_, expert, scenario, 11);
    const auto verdict = judge::Judge(JudgeInputOf(log, *world_));
    EXPECT_TRUE(verdict.passed) << sim::GestureName(g) << ": " << verdict.reason;
  }
}

// A network that always answers NaN: the policy must fall back to the plain MPC.
class NanNet : public DeltaPredictor {
 public:
  data::WindowShape shape() const override { return {10, 10, 64, 128}; }
  void Predict(const uint8_t* const*, const int8_t* const*, std::array<float, 2>,
               float* deltas) override {
    for (int i = 0; i < 20; ++i) deltas[i] = std::numeric_limits<float>::quiet_NaN();
    ++calls;
  }
  int calls = 0;
};

TEST_F(PolicyTest, NonFinitePredictionFallsBackToTheMpc) {
  auto net = std::make_unique<NanNet>();
  NanNet* raw = net.get();
  Gesture2PathPolicy g2p(std::move(net), {}, mpc::MpcConfig{});
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  EpisodeOptions options;
  options.max_time_s = 4.0;
  const auto log = RunEpisode(*world_, g2p, scenario, 5, options);
  EXPECT_EQ(raw->calls, 4);  // one prediction per k = 10 steps in 40 steps
  for (const auto& s : log.steps)
    if (&s != &log.steps.back()) {
      EXPECT_TRUE(s.fallback);
    }
  ASSERT_EQ(log.fallback_reasons.size(), 1u);
  EXPECT_EQ(log.fallback_reasons[0], "non-finite prediction");
  // it drives to the goal like the baseline: moving forward, finite commands
  ExpectCommandsWithinLimits(log, RobotDescription{});
  EXPECT_GT(log.steps.back().X_WR.translation().x() - log.steps.front().X_WR.translation().x(), 0.5);
}

// A network that always predicts straight-ahead motion at 0.8 m/s (0.08 m per 0.1 s step).
class StraightNet : public DeltaPredictor {
 public:
  data::WindowShape shape() const override { return {10, 10, 64, 128}; }
  void Predict(const uint8_t* const*, const int8_t* const*, std::array<float, 2>,
               float* deltas) override {
    for (int i = 0; i < 10; ++i) {
      deltas[2 * i] = 0.08f;
      deltas[2 * i + 1] = 0.0f;
    }
  }
};

// The MPC stops at its target, so towards p_n + R_n sum(delta) it drives slower than predicted;
// lead_steps moves the target along the last delta and brings the speed up to the prediction.
TEST_F(PolicyTest, LeadStepsMoveTheTargetAlongThePredictedMotion) {
  auto mean_speed = [&](double lead, double* target_ahead) {
    Gesture2PathConfig config;
    config.period = 1;
    config.lead_steps = lead;
    Gesture2PathPolicy g2p(std::make_unique<StraightNet>(), config, mpc::MpcConfig{});
    EpisodeOptions options;
    options.max_time_s = 6.0;
    const auto log = RunEpisode(*world_, g2p, ScenarioFor(sim::Gesture::kNone), 5, options);
    const auto& s = log.steps[30];
    *target_ahead = s.X_WR.InverseTransformPoint(s.target_W).x();
    EXPECT_NEAR(s.X_WR.InverseTransformPoint(s.target_W).y(), 0.0, 1e-9);
    const double metres =
        (log.steps[50].X_WR.translation() - log.steps[20].X_WR.translation()).norm();
    return metres / (log.steps[50].t - log.steps[20].t);
  };
  double ahead0 = 0, ahead2 = 0;
  const double v0 = mean_speed(0.0, &ahead0);
  const double v2 = mean_speed(2.0, &ahead2);
  EXPECT_NEAR(ahead0, 0.8, 1e-6);
  EXPECT_NEAR(ahead2, 0.96, 1e-6);
  EXPECT_LT(v0, 0.75) << "towards a target to stop at, the robot lags the predicted 0.8 m/s";
  EXPECT_GT(v2, v0 + 0.05);
  EXPECT_LT(std::abs(v2 - 0.8), std::abs(v0 - 0.8)) << "v0 " << v0 << ", v2 " << v2;
}

// speed_cap_factor caps the MPC's speed at that share of the predicted speed (0.8 m/s here)
TEST_F(PolicyTest, SpeedCapHoldsTheRobotToThePredictedSpeed) {
  auto run = [&](double factor) {
    Gesture2PathConfig config;
    config.period = 1;
    config.lead_steps = 4;
    config.speed_cap_factor = factor;
    Gesture2PathPolicy g2p(std::make_unique<StraightNet>(), config, mpc::MpcConfig{});
    EpisodeOptions options;
    options.max_time_s = 6.0;
    return RunEpisode(*world_, g2p, ScenarioFor(sim::Gesture::kNone), 5, options);
  };
  const auto free = run(0.0), capped = run(0.5);
  double free_max = 0, capped_max = 0;
  for (size_t i = 0; i + 1 < capped.steps.size(); ++i) {
    capped_max = std::max(capped_max, capped.steps[i].command.v);
    free_max = std::max(free_max, free.steps[i].command.v);
  }
  EXPECT_LE(capped_max, 0.5 * 0.8 + 1e-6);
  EXPECT_GT(capped_max, 0.35);
  EXPECT_GT(free_max, 0.6);
  Gesture2PathConfig bad;
  bad.speed_cap_factor = -1;
  EXPECT_NE(test_support::ErrorOf([&] { bad.Validate(); }).find("speed_cap_factor must be >= 0"),
            std::string::npos);
}

// The camera strip spans the gesture (kStripFromOnsetS around the onset), else the episode.
TEST(CameraStripTest, SpansTheGestureWhenTheOnsetIsKnown) {
  EpisodeLog log;
  for (int i = 0; i < 300; ++i) {  // 30 s at 10 Hz; frame i has grey level i / 2
    log.frames.emplace_back(2, 2, 3, uint8_t(i / 2));
    log.frame_t.push_back(0.1 * i);
  }
  auto tile = [](const Image& strip, int i) { return int(*strip.at(4 + i * (2 + 4), 4)); };
  Image whole = CameraStrip(log, 3, 1);
  ASSERT_EQ(whole.width, 3 * 2 + 4 * 4);
  EXPECT_EQ(tile(whole, 0), 0);
  EXPECT_EQ(tile(whole, 2), 299 / 2) << "no onset: first to last frame";
  log.gesture_onset_t = 10.0;
  const Image gesture = CameraStrip(log, 3, 1);
  const int from = int(std::lround(10 * (10.0 + kStripFromOnsetS[0])));
  const int to = int(std::lround(10 * (10.0 + kStripFromOnsetS[1])));
  EXPECT_NEAR(tile(gesture, 0), from / 2, 1);
  EXPECT_NEAR(tile(gesture, 1), (from + to) / 4, 1);
  EXPECT_NEAR(tile(gesture, 2), to / 2, 1);
  log.gesture_onset_t = 29.5;  // near the end: clamped to the last frame
  EXPECT_EQ(tile(CameraStrip(log, 3, 1), 2), 299 / 2);
}

TEST_F(PolicyTest, WrongObservationSizeIsAClearError) {
  struct SmallNet : NanNet {
    data::WindowShape shape() const override { return {10, 10, 32, 128}; }
  };
  Gesture2PathPolicy g2p(std::make_unique<SmallNet>(), {}, mpc::MpcConfig{});
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  try {
    RunEpisode(*world_, g2p, scenario, 5);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the network expects 32x32"), std::string::npos) << e.what();
  }
}

TEST_F(PolicyTest, TrainedCheckpointRunsAFullEpisode) {
  // a tiny checkpoint trained for two epochs on synthetic windows of the sim's shapes
  const data::WindowShape shape{10, 10, 64, 128};
  const auto train = model::MakeSyntheticWindows(shape, 32, 1);
  const auto val = model::MakeSyntheticWindows(shape, 8, 2);
  model::TrainConfig tc;
  tc.net.k = 10;
  tc.net.l = 10;
  tc.net.image_size = 64;
  tc.net.grid_size = 128;
  tc.epochs = 2;
  tc.batch_size = 8;
  tc.threads = 1;
  model::TrainRun run;
  run.out_dir = (std::filesystem::temp_directory_path() / "g2p_policy_test_run").string();
  std::filesystem::remove_all(run.out_dir);
  run.show_progress = false;
  run.handle_sigint = false;
  const auto result = model::Train(tc, train, val, run);
  ASSERT_TRUE(std::filesystem::exists(result.best_path));

  Gesture2PathPolicy g2p(LoadDeltaPredictor(result.best_path), {}, mpc::MpcConfig{});
  const auto scenario = ScenarioFor(sim::Gesture::kLeft);
  const auto log = RunEpisode(*world_, g2p, scenario, 5);
  ExpectCommandsWithinLimits(log, RobotDescription{});
  EXPECT_GT(log.predictions.size(), 5u);
  int predicted = 0;
  for (const auto& s : log.steps) predicted += s.predicted ? 1 : 0;
  EXPECT_EQ(predicted, static_cast<int>(log.predictions.size()));
  for (const auto& p : log.predictions) {
    ASSERT_EQ(p.path_W.size(), 10u);
    for (const auto& q : p.path_W) EXPECT_TRUE(q.allFinite());
  }
}

}  // namespace
}  // namespace g2p::policy
