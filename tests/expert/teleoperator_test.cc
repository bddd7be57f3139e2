#include <gtest/gtest.h>

#include "g2p/core/config.h"
#include "g2p/expert/teleoperator.h"
#include "g2p/expert/truth.h"
#include "g2p/judge/judge.h"
#include "g2p/sim/world.h"

namespace g2p::expert {
namespace {

// the demo config's sim settings, without the camera (the expert does not look at images)
sim::SimConfig FastSim() {
  sim::SimConfig c;
  c.camera.enabled = false;
  c.robot.v_max = 1.4;
  c.occupancy.size = 64;
  c.occupancy.resolution = 0.2;
  return c;
}

sim::ScenarioConfig FollowFriendlyScenarios() {
  sim::ScenarioConfig s;
  s.follow_end_fraction = 0.5;
  s.follow_end_lateral = 3.2;
  return s;
}

struct DriveResult {
  judge::Verdict verdict;
  int steps = 0;
  bool collided = false;
  std::vector<ExpertPhase> phases;
  double first_reaction_t = -1, onset_t = -1;
};

// drives one episode of `sc` with the expert until the goal (or 60 s) and judges it
DriveResult DriveScenario(sim::World& world, const sim::Scenario& sc, uint64_t seed,
                          ExpertConfig cfg = {}) {
  cfg.follow_speed_mps = 1.4;
  const sim::Observation* obs = &world.Reset(sc, seed);
  sim::StepInfo info = world.info();
  Teleoperator op(cfg, sc, seed);
  TruthRecorder truth;
  truth.Add(info);
  DriveResult r;
  for (int step = 0; step < 600 && !info.at_goal; ++step) {
    const Twist cmd = op.Act(*obs, info);
    EXPECT_TRUE(cmd.IsFinite());
    if (r.phases.empty() || r.phases.back() != op.phase()) r.phases.push_back(op.phase());
    if (r.first_reaction_t < 0 && op.phase() != ExpertPhase::kApproach) {
      r.first_reaction_t = obs->t;
      r.onset_t = info.gesture_onset_t;
    }
    obs = &world.Step(cmd, &info);
    truth.Add(info);
    r.collided = r.collided || info.collision;
    ++r.steps;
  }
  r.verdict = judge::Judge(truth.JudgeInputFor(sc, world.layout(), world.config().robot));
  return r;
}

DriveResult Drive(sim::World& world, sim::Gesture g, uint64_t seed, ExpertConfig cfg = {},
                  sim::ScenarioConfig scenarios = FollowFriendlyScenarios()) {
  const sim::Scenario sc =
      sim::MakeScenario(scenarios, world.config().room, g, 1, sim::Pool::kTrain, seed);
  return DriveScenario(world, sc, seed, cfg);
}

TEST(ExpertTest, OperatorDrawsAreSeededAndInRange) {
  const ExpertConfig c;
  const OperatorDraw a = DrawOperator(c, 7), b = DrawOperator(c, 7), d = DrawOperator(c, 8);
  EXPECT_EQ(a.reaction_delay_s, b.reaction_delay_s);
  EXPECT_EQ(a.clearance_m, b.clearance_m);
  EXPECT_NE(a.clearance_m, d.clearance_m);
  for (uint64_t s = 0; s < 50; ++s) {
    const OperatorDraw o = DrawOperator(c, s);
    EXPECT_GE(o.clearance_m, 1.0);
    EXPECT_LE(o.clearance_m, 1.5 + 1e-9);
    EXPECT_GE(o.reaction_delay_s, c.reaction_delay_s[0]);
    EXPECT_LE(o.circle_radius_m, c.circle_radius_m[1] + 1e-9);
  }
}

TEST(ExpertTest, ConfigValidates) {
  ExpertConfig c;
  c.pass_clearance_m = {1.5, 1.0};
  EXPECT_THROW(c.Validate(), Error);
  EXPECT_THROW(ParseConfigString<ExpertConfig>("speed_mps: [0.3]\n"), Error);
  EXPECT_THROW(ParseConfigString<ExpertConfig>("pass_clearence_m: [1, 2]\n"), Error);
}

class ExpertDrivesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { world_ = new sim::World(sim::World::Create(FastSim())); }
  static void TearDownTestSuite() {
    delete world_;
    world_ = nullptr;
  }
  static sim::World* world_;
};
sim::World* ExpertDrivesTest::world_ = nullptr;

TEST_F(ExpertDrivesTest, EachGestureIsAnsweredAndJudgedRight) {
  for (sim::Gesture g : {sim::Gesture::kLeft, sim::Gesture::kRight, sim::Gesture::kCircle,
                         sim::Gesture::kFollow, sim::Gesture::kNone}) {
    const DriveResult r = Drive(*world_, g, 11);
    const std::string name(sim::GestureName(g));
    EXPECT_TRUE(r.verdict.passed) << name << ": " << r.verdict.reason;
    EXPECT_FALSE(r.collided) << name;
    EXPECT_TRUE(r.verdict.goal_reached) << name;
    if (g == sim::Gesture::kLeft) {
      EXPECT_EQ(r.verdict.pass.side, judge::Side::kLeft);
    }
    if (g == sim::Gesture::kRight) {
      EXPECT_EQ(r.verdict.pass.side, judge::Side::kRight);
    }
    if (g == sim::Gesture::kLeft || g == sim::Gesture::kRight) {
      // the pass clearance is the operator's 1-1.5 m (centre distance), give or take tracking
      EXPECT_GT(std::abs(r.verdict.pass.lateral_m), 0.8) << name;
      EXPECT_LT(std::abs(r.verdict.pass.lateral_m), 1.8) << name;
    }
    if (g == sim::Gesture::kCircle) {
      EXPECT_GT(r.verdict.loop.max_ccw_turn_rad, 2 * 3.14159 * 0.9);
      EXPECT_EQ(r.verdict.pass.side, judge::Side::kLeft);
    }
    if (g == sim::Gesture::kFollow) {
      EXPECT_GT(r.verdict.follow.fraction_following, 0.7);
      EXPECT_NE(std::find(r.phases.begin(), r.phases.end(), ExpertPhase::kFollowTrail),
                r.phases.end());
    }
    // the operator reacts only after the gesture starts, by at least the smallest delay
    if (g != sim::Gesture::kNone) {
      ASSERT_GE(r.first_reaction_t, 0.0) << name;
      EXPECT_GE(r.first_reaction_t, r.onset_t + ExpertConfig{}.reaction_delay_s[0] - 1e-9);
    }
  }
}

TEST_F(ExpertDrivesTest, AnswersEveryGestureAmongWalkingBystandersWithoutTouchingAnyone) {
  sim::ScenarioConfig crowded = FollowFriendlyScenarios();
  crowded.bystanders.count = 2;
  int passed = 0, runs = 0;
  for (sim::Gesture g : {sim::Gesture::kLeft, sim::Gesture::kRight, sim::Gesture::kCircle,
                         sim::Gesture::kFollow, sim::Gesture::kNone})
    for (uint64_t seed : {3, 4}) {
      const DriveResult r = Drive(*world_, g, seed, {}, crowded);
      ++runs;
      passed += r.verdict.passed;
      EXPECT_EQ(r.verdict.bystanders, 2);
      EXPECT_EQ(r.verdict.bystander_collisions, 0) << sim::GestureName(g) << " seed " << seed;
      EXPECT_GT(r.verdict.min_bystander_clearance_m, 0.1) << sim::GestureName(g) << " " << seed;
    }
  EXPECT_GE(passed, runs - 1) << "the expert should still answer (nearly) every gesture";
}

TEST_F(ExpertDrivesTest, KeepsOutOfABystandersPersonalZone) {
  // a bystander stands just beside the straight way to the goal; the person gestures nothing
  sim::Scenario sc = sim::MakeScenario(FollowFriendlyScenarios(), world_->config().room,
                                       sim::Gesture::kNone, 1, sim::Pool::kTrain, 2);
  const Eigen::Vector2d s = sc.start.translation(), d = (sc.goal - s).normalized();
  sim::Bystander b;
  b.kind = sim::BystanderKind::kStanding;
  b.style = sim::DrawParticipant(1000002, sim::Pool::kEval);
  const Eigen::Vector2d at = s + 2.5 * d + 0.75 * Eigen::Vector2d(-d.y(), d.x());
  b.pose = Pose2(at, 0.0);
  b.a = b.b = at;
  sc.bystanders = {b};
  ExpertConfig blind;
  blind.bystander_weight = 0.0;  // the grid only
  const DriveResult grid_only = DriveScenario(*world_, sc, 2, blind);
  const DriveResult social = DriveScenario(*world_, sc, 2);
  EXPECT_TRUE(social.verdict.goal_reached);
  EXPECT_EQ(social.verdict.collisions, 0);
  EXPECT_GT(social.verdict.min_bystander_clearance_m,
            grid_only.verdict.min_bystander_clearance_m + 0.2);
  // centre distance: at least most of the 1.2 m zone
  EXPECT_GT(social.verdict.min_bystander_clearance_m + 0.55, 1.0);
}

TEST_F(ExpertDrivesTest, WrongGestureAnswerFailsItsJudge) {
  // the expert answering "right" is judged against a "left" gesture: it must fail
  const sim::Scenario sc = sim::MakeScenario(FollowFriendlyScenarios(), world_->config().room,
                                             sim::Gesture::kRight, 2, sim::Pool::kTrain, 5);
  const sim::Observation* obs = &world_->Reset(sc, 5);
  sim::StepInfo info = world_->info();
  ExpertConfig cfg;
  Teleoperator op(cfg, sc, 5);
  TruthRecorder truth;
  truth.Add(info);
  for (int step = 0; step < 600 && !info.at_goal; ++step) {
    obs = &world_->Step(op.Act(*obs, info), &info);
    truth.Add(info);
  }
  judge::JudgeInput in = truth.JudgeInputFor(sc, world_->layout(), world_->config().robot);
  EXPECT_TRUE(judge::Judge(in).passed);
  in.gesture = judge::Gesture::kLeft;
  const judge::Verdict wrong = judge::Judge(in);
  EXPECT_FALSE(wrong.passed);
  EXPECT_EQ(wrong.pass.side, judge::Side::kRight);
}

TEST_F(ExpertDrivesTest, SameSeedSameDrive) {
  const DriveResult a = Drive(*world_, sim::Gesture::kCircle, 3);
  const DriveResult b = Drive(*world_, sim::Gesture::kCircle, 3);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.verdict.path_length_m, b.verdict.path_length_m);
}

}  // namespace
}  // namespace g2p::expert
