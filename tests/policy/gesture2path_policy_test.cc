#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "g2p/model/predictor.h"
#include "g2p/model/synthetic.h"
#include "g2p/model/train.h"
#include "g2p/policy/gesture2path_policy.h"
#include "policy_test_support.h"

namespace g2p::policy {
namespace {

// A network that always answers NaN: the policy must fall back to the plain MPC.
class NanNet : public DeltaPredictor {
 public:
  data::WindowShape shape() const override { return {10, 10, 64, 128}; }
  void Predict(const uint8_t* const*, const int8_t* const*, std::array<float, 2>,
               float* deltas, const float* const*) override {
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
               float* deltas, const float* const*) override {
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

// StraightNet that counts its predictions
class CountingNet : public StraightNet {
 public:
  void Predict(const uint8_t* const* rgb, const int8_t* const* grids, std::array<float, 2> tau,
               float* deltas, const float* const* inputs) override {
    StraightNet::Predict(rgb, grids, tau, deltas, inputs);
    ++calls;
  }
  int calls = 0;
};

// runs Gesture2Path (period 1) for 8 s in a world with `sim`'s faults
EpisodeLog RunWithFaults(const sim::SimConfig& sim, const Gesture2PathConfig& config,
                         int* predictions = nullptr) {
  sim::World world = sim::World::Create(sim);
  auto net = std::make_unique<CountingNet>();
  CountingNet* raw = net.get();
  Gesture2PathPolicy g2p(std::move(net), config, mpc::MpcConfig{});
  EpisodeOptions options;
  options.max_time_s = 8.0;
  auto log = RunEpisode(world, g2p, ScenarioFor(sim::Gesture::kNone), 5, options);
  if (predictions) *predictions = raw->calls;
  return log;
}

bool HasReason(const EpisodeLog& log, const std::string& reason) {
  return std::find(log.fallback_reasons.begin(), log.fallback_reasons.end(), reason) !=
         log.fallback_reasons.end();
}

// dropped, frozen or black frames: no prediction is made or used while one is among the k frames
// the network reads; the MPC drives to the last good target (held for hold_target_s, then the
// goal) at no more than safety.slow_mps, and says why
TEST_F(PolicyTest, CameraFaultsMakeItHoldAndSlowDown) {
  Gesture2PathConfig config;
  config.period = 1;
  const std::pair<const char*, const char*> kinds[] = {{"drop", "camera: frames dropped"},
                                                       {"freeze", "camera: frozen frames"},
                                                       {"black", "camera: black frames"}};
  for (const auto& [kind, reason] : kinds) {
    sim::SimConfig sim = TestSim();
    sim.camera.faults.rate_hz = 0.5;
    sim.camera.faults.duration_s = {0.5, 1.0};
    sim.camera.faults.kinds = {kind};
    int predictions = 0;
    const EpisodeLog log = RunWithFaults(sim, config, &predictions);
    EXPECT_TRUE(HasReason(log, reason)) << kind;
    int faulty = 0, holding = 0;
    for (size_t i = 0; i + 1 < log.steps.size(); ++i) {
      const EpisodeStep& s = log.steps[i];
      if (s.predicted) continue;  // with period 1 a step without a prediction is a faulty one
      ++faulty;
      holding += !s.fallback;
      EXPECT_LE(s.command.v, config.safety.slow_mps + 1e-9) << kind << " t " << s.t;
    }
    EXPECT_EQ(predictions + faulty, int(log.steps.size()) - 1) << kind;
    EXPECT_GT(faulty, 10) << kind;
    EXPECT_GT(holding, 5) << kind << ": the last good target is held first";
    EXPECT_GT(log.steps.back().X_WR.translation().x() - log.steps.front().X_WR.translation().x(), 1.0)
        << kind << ": it still makes progress";
    ExpectCommandsWithinLimits(log, RobotDescription{});
  }
  // without holding, a fault hands the robot to the MPC towards the goal at once
  sim::SimConfig sim = TestSim();
  sim.camera.faults.rate_hz = 0.5;
  sim.camera.faults.kinds = {"black"};
  config.hold_target_s = 0;
  const EpisodeLog at_once = RunWithFaults(sim, config);
  for (size_t i = 0; i + 1 < at_once.steps.size(); ++i)
    EXPECT_EQ(at_once.steps[i].fallback, !at_once.steps[i].predicted) << at_once.steps[i].t;
  // with the checks off the faults go unnoticed (what the checks are for)
  config.safety.enabled = false;
  EXPECT_TRUE(RunWithFaults(sim, config).fallback_reasons.empty());
}

// a LiDAR scan with too few valid beams caps the speed; the network still steers
TEST_F(PolicyTest, DegradedLidarSlowsTheRobot) {
  sim::SimConfig sim = TestSim();
  sim.lidar.dropout = 0.3;
  Gesture2PathConfig config;
  config.period = 1;
  int predictions = 0;
  const EpisodeLog log = RunWithFaults(sim, config, &predictions);
  EXPECT_TRUE(HasReason(log, "lidar: degraded scan"));
  double v_max = 0;
  for (size_t i = 0; i + 1 < log.steps.size(); ++i) v_max = std::max(v_max, log.steps[i].command.v);
  EXPECT_LE(v_max, config.safety.slow_mps + 1e-9);
  EXPECT_GT(v_max, 0.2);
  EXPECT_EQ(predictions, int(log.steps.size()) - 1);
}

// policy.g2p.inject.late_probability: late answers are discarded; the last good target is held
// for hold_target_s, and without one the MPC drives to the goal
TEST_F(PolicyTest, LatePredictionsAreDiscarded) {
  Gesture2PathConfig config;
  config.inject.late_probability = 1.0;
  const EpisodeLog log = RunWithFaults(TestSim(), config);
  ASSERT_EQ(log.fallback_reasons.size(), 1u);
  EXPECT_EQ(log.fallback_reasons[0], "late prediction");
  for (size_t i = 0; i + 1 < log.steps.size(); ++i) EXPECT_TRUE(log.steps[i].fallback);
  config.period = 1;
  config.inject.late_probability = 0.3;
  int held = 0, fallback = 0;
  const EpisodeLog some = RunWithFaults(TestSim(), config);
  for (size_t i = 0; i + 1 < some.steps.size(); ++i) {
    const bool late = some.steps[i].net_ms > config.max_net_ms;  // the injected delay is in it
    held += late && !some.steps[i].fallback;
    fallback += some.steps[i].fallback;
  }
  EXPECT_GT(held, 10) << "a late answer keeps the previous target";
  EXPECT_LE(fallback, 1) << "only before the first good prediction";
  Gesture2PathConfig bad;
  bad.inject.late_probability = 2;
  EXPECT_NE(test_support::ErrorOf([&] { bad.Validate(); }).find("late_probability must be in [0, 1]"),
            std::string::npos);
  bad = {};
  bad.safety.slow_mps = std::numeric_limits<double>::infinity();
  EXPECT_NE(test_support::ErrorOf([&] { bad.Validate(); }).find("slow_mps must be finite"),
            std::string::npos);
}

// A network with answer heads: head c predicts 0.05 m ahead and 0.01 c m to the left per step, so
// the class that drove shows in the target's lateral offset (0.1 c m); the gesture head's logits
// follow a script of classes, one per prediction (-1: nobody is sure).
class AnswerNet : public DeltaPredictor {
 public:
  // sure_logit: the scripted class's logit against 0 for the other four (6: p 0.99, 2.5: 0.75)
  explicit AnswerNet(std::vector<int> script, float sure_logit = 6.f)
      : script_(std::move(script)), sure_logit_(sure_logit) {}
  data::WindowShape shape() const override { return {10, 10, 64, 128}; }
  void Predict(const uint8_t* const*, const int8_t* const*, std::array<float, 2>, float*,
               const float* const*) override {
    ADD_FAILURE() << "a policy with answer heads reads PredictAnswers";
  }
  int answer_classes() const override { return 5; }
  void PredictAnswers(const uint8_t* const*, const int8_t* const*, std::array<float, 2>,
                      float* answers, float* logits, const float* const*) override {
    for (int c = 0; c < 5; ++c)
      for (int i = 0; i < 10; ++i) {
        answers[(c * 10 + i) * 2] = 0.05f;
        answers[(c * 10 + i) * 2 + 1] = 0.01f * float(c);
      }
    const int sure = calls_ < int(script_.size()) ? script_[size_t(calls_)] : 0;
    for (int c = 0; c < 5; ++c) logits[c] = sure < 0 ? 0.f : (c == sure ? sure_logit_ : 0.f);
    ++calls_;
  }

 private:
  std::vector<int> script_;
  float sure_logit_;
  int calls_ = 0;
};

// the class whose deltas drove each prediction, from the target's lateral offset
std::vector<int> DrivenClasses(const EpisodeLog& log) {
  std::vector<int> out;
  for (const auto& s : log.steps)
    if (s.predicted)
      out.push_back(int(std::lround(s.X_WR.InverseTransformPoint(s.target_W).y() / 0.1)));
  return out;
}

// Answer heads: none's deltas drive until one class is sure in latch_predictions predictions in
// a row; that answer then drives to the end, also once the gesture head no longer sees it
TEST_F(PolicyTest, AnswerHeadsLatchTheAnswerTheGestureHeadIsSureOf) {
  // none sure, circle once (broken by left), then circle twice, then none sure again
  const std::vector<int> script = {0, 0, -1, 1, 3, 1, 1, 0, 0, 0, -1, 3, 3, 3};
  Gesture2PathConfig config;
  config.period = 1;
  config.latch_probability = 0.9;
  config.latch_predictions = 2;
  EpisodeOptions options;
  options.max_time_s = 2.0;
  Gesture2PathPolicy latched(std::make_unique<AnswerNet>(script), config, mpc::MpcConfig{});
  const auto log = RunEpisode(*world_, latched, ScenarioFor(sim::Gesture::kNone), 5, options);
  const std::vector<int> drove = DrivenClasses(log);
  ASSERT_GE(drove.size(), script.size());
  const std::vector<int> expected = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1};
  EXPECT_EQ(std::vector<int>(drove.begin(), drove.begin() + long(expected.size())), expected);
  EXPECT_EQ(latched.answer(), 1);
  EXPECT_EQ(log.latched_answer, 1) << "the log names the latched answer ...";
  EXPECT_DOUBLE_EQ(log.latched_s, log.steps[6].t) << "... and when (the 7th prediction)";
  EXPECT_EQ(log.first_latched_answer, 1);
  // each prediction keeps the gesture head's probabilities: the scripted class at 0.99
  ASSERT_GE(log.predictions.size(), script.size());
  for (size_t i = 0; i < script.size(); ++i) {
    const auto& p = log.predictions[i].answer_probs;
    ASSERT_EQ(p.size(), 5u);
    if (script[i] >= 0) EXPECT_NEAR(p[size_t(script[i])], 0.99, 0.01) << "prediction " << i;
    if (script[i] < 0) EXPECT_NEAR(p[0], 0.2, 1e-6) << "equal logits: 1/5 each";
  }
  // a new episode starts from none again
  latched.Reset({5, 0}, 1);
  EXPECT_EQ(latched.answer(), 0);
  // latch_probability > 1 never latches: the class the gesture head names drives each step
  config.latch_probability = 2;
  Gesture2PathPolicy named(std::make_unique<AnswerNet>(script), config, mpc::MpcConfig{});
  const auto free_log = RunEpisode(*world_, named, ScenarioFor(sim::Gesture::kNone), 5, options);
  const std::vector<int> free_drove = DrivenClasses(free_log);
  ASSERT_GE(free_drove.size(), script.size());
  for (size_t i = 0; i < script.size(); ++i)
    EXPECT_EQ(free_drove[i], std::max(0, script[i])) << "prediction " << i;
  // without answer heads answer() says so; a bad latch setting is an error naming the field
  Gesture2PathPolicy plain(std::make_unique<StraightNet>(), {}, mpc::MpcConfig{});
  EXPECT_EQ(plain.answer(), -1);
  options.max_time_s = 0.5;
  EXPECT_EQ(RunEpisode(*world_, plain, ScenarioFor(sim::Gesture::kNone), 5, options).latched_answer,
            -1);
  Gesture2PathConfig bad;
  bad.latch_predictions = 0;
  EXPECT_NE(test_support::ErrorOf([&] { bad.Validate(); }).find("latch_predictions must be >= 1"),
            std::string::npos);
  bad.latch_predictions = 2;
  bad.relatch_predictions = -1;
  EXPECT_NE(test_support::ErrorOf([&] { bad.Validate(); }).find("relatch_predictions must be >= 0"),
            std::string::npos);
  StraightNet straight;
  float out[1];
  EXPECT_NE(test_support::ErrorOf([&] {
              straight.PredictAnswers(nullptr, nullptr, {0, 0}, out, out, nullptr);
            }).find("no answer heads"),
            std::string::npos);
}

// plain_until_latched: until an answer latches the MPC drives to the final goal itself (none's
// deltas do not set the target, and it is no fallback); from the latch on the answer's set drives
TEST_F(PolicyTest, PlainUntilLatchedDrivesToTheGoalUntilAnAnswerLatches) {
  const std::vector<int> script = {0, 0, -1, 1, 3, 1, 1, 0, 0, 0};
  Gesture2PathConfig config;
  config.period = 1;
  config.plain_until_latched = true;
  EpisodeOptions options;
  options.max_time_s = 1.5;
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  Gesture2PathPolicy policy(std::make_unique<AnswerNet>(script), config, mpc::MpcConfig{});
  const auto log = RunEpisode(*world_, policy, scenario, 5, options);
  ASSERT_GE(log.steps.size(), script.size() + 2);
  for (size_t i = 0; i + 1 < log.steps.size(); ++i) {  // the last sample has no command
    const auto& s = log.steps[i];
    EXPECT_FALSE(s.fallback) << "step " << i;
    const double ahead = (s.target_W - s.X_WR.translation()).norm();
    if (i < 6) {  // before the latch (the 7th prediction): the goal, metres away
      EXPECT_LT((s.target_W - log.steps[0].target_W).norm(), 1e-12) << "step " << i;
      EXPECT_GT(ahead, 3.0) << "step " << i;
    } else {  // the circle set: 0.5 m ahead, 0.1 m to the left
      EXPECT_NEAR(s.X_WR.InverseTransformPoint(s.target_W).y(), 0.1, 1e-4) << "step " << i;
      EXPECT_LT(ahead, 1.0) << "step " << i;
    }
  }
  EXPECT_EQ(log.latched_answer, 1);
  // nobody sure of anything: the plain crossing drives the whole episode
  Gesture2PathPolicy never(std::make_unique<AnswerNet>(std::vector<int>(40, 0)), config,
                           mpc::MpcConfig{});
  const auto plain_log = RunEpisode(*world_, never, scenario, 5, options);
  for (size_t i = 0; i + 1 < plain_log.steps.size(); ++i)
    EXPECT_LT((plain_log.steps[i].target_W - plain_log.steps[0].target_W).norm(), 1e-12);
  EXPECT_EQ(plain_log.latched_answer, 0);
}

// relatch_predictions: a later answer, sure long enough, replaces a latched one
TEST_F(PolicyTest, AnswerHeadsRelatchALaterSureAnswer) {
  // circle latches at the 7th prediction; left is sure in the 12th to 14th
  const std::vector<int> script = {0, 0, -1, 1, 3, 1, 1, 0, 0, 0, -1, 3, 3, 3};
  Gesture2PathConfig relatch_config;
  relatch_config.period = 1;
  relatch_config.relatch_predictions = 3;
  EpisodeOptions options;
  options.max_time_s = 2.0;
  Gesture2PathPolicy relatched(std::make_unique<AnswerNet>(script), relatch_config,
                               mpc::MpcConfig{});
  const auto re_log = RunEpisode(*world_, relatched, ScenarioFor(sim::Gesture::kNone), 5, options);
  const std::vector<int> re_drove = DrivenClasses(re_log);
  ASSERT_GE(re_drove.size(), script.size());
  const std::vector<int> re_expected = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 3};
  EXPECT_EQ(std::vector<int>(re_drove.begin(), re_drove.begin() + long(re_expected.size())),
            re_expected);
  EXPECT_EQ(re_log.latched_answer, 3) << "the log names the answer that replaced the first ...";
  EXPECT_EQ(re_log.first_latched_answer, 1) << "... and the first";
  EXPECT_DOUBLE_EQ(re_log.latched_s, re_log.steps[13].t);
  // three in a row are not enough for 4
  relatch_config.relatch_predictions = 4;
  Gesture2PathPolicy kept(std::make_unique<AnswerNet>(script), relatch_config, mpc::MpcConfig{});
  const auto kept_log = RunEpisode(*world_, kept, ScenarioFor(sim::Gesture::kNone), 5, options);
  EXPECT_EQ(kept_log.latched_answer, 1);
  EXPECT_EQ(kept_log.first_latched_answer, 1);
}

// sustained_predictions: steady evidence below latch_probability latches the first answer too
TEST_F(PolicyTest, AnswerHeadsLatchSteadyEvidenceWhenSustained) {
  // circle the most likely at p 0.75 in 4 predictions, none, then left at 0.75 in 5
  const std::vector<int> script = {0, 1, 1, 1, 1, 0, 3, 3, 3, 3, 3, 0, 0, 0};
  Gesture2PathConfig config;
  config.period = 1;  // latch_probability 0.9 x 2: never sure enough
  EpisodeOptions options;
  options.max_time_s = 2.0;
  const auto scenario = ScenarioFor(sim::Gesture::kNone);
  auto run = [&](const Gesture2PathConfig& c) {
    Gesture2PathPolicy policy(std::make_unique<AnswerNet>(script, 2.5f), c, mpc::MpcConfig{});
    return RunEpisode(*world_, policy, scenario, 5, options);
  };
  const auto off = run(config);
  EXPECT_EQ(off.latched_answer, 0) << "sustained_predictions 0: only the 0.9 latch";
  config.sustained_probability = 0.7;
  config.sustained_predictions = 5;
  const auto steady = run(config);
  const std::vector<int> drove = DrivenClasses(steady);
  ASSERT_GE(drove.size(), script.size());
  const std::vector<int> expected = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 3, 3, 3, 3};
  EXPECT_EQ(std::vector<int>(drove.begin(), drove.begin() + long(expected.size())), expected)
      << "four steady circles are not enough, the fifth steady left latches";
  EXPECT_EQ(steady.latched_answer, 3);
  EXPECT_DOUBLE_EQ(steady.latched_s, steady.steps[10].t);
  config.sustained_predictions = 4;
  EXPECT_EQ(run(config).latched_answer, 1) << "four are enough for 4";
  config.sustained_probability = 0.8;
  EXPECT_EQ(run(config).latched_answer, 0) << "0.75 is not steady at 0.8";
  Gesture2PathConfig bad;
  bad.sustained_probability = 1.5;
  EXPECT_NE(test_support::ErrorOf([&] { bad.Validate(); })
                .find("sustained_probability must be in (0, 1]"),
            std::string::npos);
  bad = {};
  bad.sustained_predictions = -1;
  EXPECT_NE(test_support::ErrorOf([&] { bad.Validate(); }).find("sustained_predictions must be >= 0"),
            std::string::npos);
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

// a network that reads the "odometry" channel gets its k newest values, oldest first
TEST_F(PolicyTest, TheNetworkGetsItsInputChannels) {
  struct OdometryNet : StraightNet {
    data::WindowShape shape() const override {
      data::WindowShape s{10, 10, 64, 128};
      s.inputs = {"odometry"};
      s.input_mirror = {1.f, -1.f};
      return s;
    }
    void Predict(const uint8_t* const* rgb, const int8_t* const* grids, std::array<float, 2> tau,
                 float* deltas, const float* const* inputs) override {
      StraightNet::Predict(rgb, grids, tau, deltas, inputs);
      ASSERT_NE(inputs, nullptr);
      newest_v.push_back(inputs[9][0]);
      oldest_v.push_back(inputs[0][0]);
    }
    std::vector<float> newest_v, oldest_v;
  };
  Gesture2PathConfig config;
  config.period = 1;
  auto net = std::make_unique<OdometryNet>();
  OdometryNet* seen = net.get();
  Gesture2PathPolicy g2p(std::move(net), config, mpc::MpcConfig{});
  // the default world has no odometry: one clear error naming the channel and the fix
  const std::string error = test_support::ErrorOf(
      [&] { RunEpisode(*world_, g2p, ScenarioFor(sim::Gesture::kNone), 5); });
  EXPECT_NE(error.find("reads the observation channel 'odometry'"), std::string::npos) << error;
  EXPECT_NE(error.find("sim.sensors"), std::string::npos) << error;
  sim::SimConfig sc = TestSim();
  sc.sensors = {"odometry"};
  sim::World world = sim::World::Create(sc);
  EpisodeOptions options;
  options.max_time_s = 3.0;
  const auto log = RunEpisode(world, g2p, ScenarioFor(sim::Gesture::kNone), 5, options);
  ASSERT_GT(seen->newest_v.size(), 20u);
  // step i's newest value is the speed measured at step i; the oldest lags by k - 1 = 9 steps
  for (size_t i = 10; i < 20; ++i) {
    EXPECT_FLOAT_EQ(seen->newest_v[i], float(log.steps[i].velocity.v)) << i;
    EXPECT_FLOAT_EQ(seen->oldest_v[i], seen->newest_v[i - 9]) << i;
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

// a fixed answer-head net: every class's deltas are (x, y), its gesture head gives `probs`
class FixedAnswers : public DeltaPredictor {
 public:
  FixedAnswers(float x, float y, std::vector<double> probs, int l = 10)
      : x_(x), y_(y), probs_(std::move(probs)), l_(l) {}
  data::WindowShape shape() const override { return {10, l_, 64, 128}; }
  void Predict(const uint8_t* const*, const int8_t* const*, std::array<float, 2>, float* deltas,
               const float* const*) override {
    for (int i = 0; i < l_; ++i) deltas[2 * i] = x_, deltas[2 * i + 1] = y_;
  }
  int answer_classes() const override { return int(probs_.size()); }
  void PredictAnswers(const uint8_t* const* rgb, const int8_t* const* grids,
                      std::array<float, 2> tau, float* answers, float* logits,
                      const float* const* inputs) override {
    for (size_t c = 0; c < probs_.size(); ++c) {
      Predict(rgb, grids, tau, answers + c * size_t(l_) * 2, inputs);
      logits[c] = float(std::log(probs_[c])) + 3.f;  // a softmax ignores the shift
    }
  }

 private:
  float x_, y_;
  std::vector<double> probs_;
  int l_;
};

// an ensemble averages its members' deltas and their gesture heads' probabilities
TEST(Ensemble, AveragesDeltasAndProbabilities) {
  std::vector<std::unique_ptr<DeltaPredictor>> members;
  members.push_back(std::make_unique<FixedAnswers>(0.1f, 0.02f, std::vector<double>{0.9, 0.1}));
  members.push_back(std::make_unique<FixedAnswers>(0.3f, -0.04f, std::vector<double>{0.2, 0.8}));
  auto ensemble = MakeEnsemble(std::move(members));
  EXPECT_EQ(ensemble->answer_classes(), 2);
  EXPECT_EQ(ensemble->shape().l, 10);
  std::vector<float> deltas(20), answers(40), logits(2);
  ensemble->Predict(nullptr, nullptr, {1.f, 0.f}, deltas.data(), nullptr);
  EXPECT_FLOAT_EQ(deltas[0], 0.2f);
  EXPECT_FLOAT_EQ(deltas[19], -0.01f);
  ensemble->PredictAnswers(nullptr, nullptr, {1.f, 0.f}, answers.data(), logits.data(), nullptr);
  EXPECT_FLOAT_EQ(answers[38], 0.2f);
  EXPECT_FLOAT_EQ(answers[39], -0.01f);
  EXPECT_NEAR(std::exp(logits[0]), 0.55, 1e-6);  // (0.9 + 0.2) / 2
  EXPECT_NEAR(std::exp(logits[1]), 0.45, 1e-6);

  std::vector<std::unique_ptr<DeltaPredictor>> mixed;
  mixed.push_back(std::make_unique<FixedAnswers>(0.1f, 0.f, std::vector<double>{0.5, 0.5}));
  mixed.push_back(std::make_unique<FixedAnswers>(0.1f, 0.f, std::vector<double>{0.5, 0.5}, 5));
  EXPECT_NE(test_support::ErrorOf([&] {
              MakeEnsemble(std::move(mixed));
            }).find("member 1 reads or predicts"),
            std::string::npos);
  std::vector<std::unique_ptr<DeltaPredictor>> classes;
  classes.push_back(std::make_unique<FixedAnswers>(0.1f, 0.f, std::vector<double>{0.5, 0.5}));
  classes.push_back(std::make_unique<FixedAnswers>(0.1f, 0.f, std::vector<double>{1.0}));
  EXPECT_NE(
      test_support::ErrorOf([&] { MakeEnsemble(std::move(classes)); }).find("1 answer classes"),
      std::string::npos);
  EXPECT_NE(test_support::ErrorOf([] { MakeEnsemble({}); }).find("at least one network"),
            std::string::npos);
}

// a run folder's member_<i>/ checkpoints of the same name join the one named as an ensemble
TEST(Ensemble, MemberFoldersBesideACheckpointAreLoaded) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("g2p_ensemble_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "member_1");
  fs::create_directories(dir / "member_3");  // not a member: member_2 is missing
  model::NetConfig net;
  net.image_size = 64;
  net.grid_size = 128;
  net.gesture_classes = 5;
  net.answer_heads = true;
  model::WriteRandomCheckpoint((dir / "last.pt").string(), net, 1);
  model::WriteRandomCheckpoint((dir / "member_1" / "last.pt").string(), net, 2);
  model::WriteRandomCheckpoint((dir / "member_3" / "last.pt").string(), net, 3);
  // each network alone: copied to folders with no member folders beside them
  auto alone = [&](const fs::path& file, const char* name) {
    fs::create_directories(dir / "alone" / name);
    fs::copy_file(file, dir / "alone" / name / "last.pt");
    return LoadDeltaPredictor((dir / "alone" / name / "last.pt").string());
  };
  auto one = alone(dir / "last.pt", "first");
  auto other = alone(dir / "member_1" / "last.pt", "second");
  auto ensemble = LoadDeltaPredictor((dir / "last.pt").string());
  // the same inputs to each: grey frames, free grids
  const data::WindowShape shape = ensemble->shape();
  std::vector<uint8_t> rgb(size_t(shape.image_size) * shape.image_size * 3, 128);
  std::vector<int8_t> grid(size_t(shape.grid_size) * shape.grid_size, 0);
  std::vector<const uint8_t*> rgbs(size_t(shape.k), rgb.data());
  std::vector<const int8_t*> grids(size_t(shape.k), grid.data());
  const size_t n = size_t(5 * shape.l * 2);
  auto answers = [&](DeltaPredictor& p) {
    std::vector<float> a(n), logits(5);
    p.PredictAnswers(rgbs.data(), grids.data(), {2.f, 0.5f}, a.data(), logits.data(), nullptr);
    return std::make_pair(a, logits);
  };
  // member_3 is not counted: member_2 is missing
  const auto [a1, l1] = answers(*one);
  const auto [a2, l2] = answers(*other);
  const auto [ae, le] = answers(*ensemble);
  for (size_t j = 0; j < n; ++j) EXPECT_NEAR(ae[j], 0.5f * (a1[j] + a2[j]), 1e-6) << j;
  auto probs = [](const std::vector<float>& z) {
    std::vector<double> p(z.size());
    double sum = 0;
    for (size_t c = 0; c < z.size(); ++c) sum += p[c] = std::exp(double(z[c]));
    for (double& x : p) x /= sum;
    return p;
  };
  const auto p1 = probs(l1), p2 = probs(l2), pe = probs(le);
  for (size_t c = 0; c < 5; ++c) EXPECT_NEAR(pe[c], 0.5 * (p1[c] + p2[c]), 1e-5) << c;
  EXPECT_NE(a1, a2) << "two random networks differ";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace g2p::policy
