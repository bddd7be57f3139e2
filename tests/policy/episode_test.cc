#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "g2p/policy/episode.h"
#include "policy_test_support.h"

namespace g2p::policy {
namespace {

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


// person at the origin facing the robot, which starts at (start_x, 0) looking at the person
sim::Scenario StraightScenario(double start_x, Eigen::Vector2d goal = {4.5, 0.0}) {
  sim::Scenario sc;
  sc.start = Pose2(start_x, 0, 0);
  sc.goal = goal;
  sc.person = Pose2(0, 0, std::numbers::pi);
  sc.gesture = sim::Gesture::kNone;
  sc.participant_id = 3;
  sc.style = sim::DrawParticipant(3, sim::Pool::kTrain);
  sc.follow_end = {3.0, 1.0};
  return sc;
}

TEST_F(PolicyTest, RecorderStopsAtTheTimeLimitAndFinishAppendsTheFinalPose) {
  EpisodeOptions options;
  options.max_time_s = 1.0;
  options.stop.at_goal = StopRule::AtGoal::kNever;
  options.frame_stride = 3;
  EpisodeRecorder run(*world_, StraightScenario(-4.5), 9, options, "still");
  EXPECT_FALSE(run.done());
  while (!run.done()) run.Step({0.0, 0.0}, nullptr);
  EXPECT_EQ(run.steps(), 10u);  // ceil(1.0 s / 0.1 s)
  EXPECT_EQ(run.end(), EpisodeEnd::kTimeLimit);
  EXPECT_TRUE(run.timed_out());
  EXPECT_EQ(run.log().steps.size(), 10u);
  EXPECT_NE(test_support::ErrorOf([&] { run.Step({0.0, 0.0}, nullptr); })
                .find("Step after the episode ended"),
            std::string::npos);
  // frames at steps 0, 3, 6, 9
  ASSERT_EQ(run.log().frames.size(), 4u);
  EXPECT_NEAR(run.log().frame_t[1] - run.log().frame_t[0], 0.3, 1e-9);
  const EpisodeLog log = run.Finish();
  ASSERT_EQ(log.steps.size(), 11u);
  EXPECT_EQ(log.steps.back().command.v, 0.0);
  EXPECT_NEAR(log.steps.back().t, 1.0, 1e-9);
  EXPECT_NEAR(log.steps.back().X_WR.translation().x(), -4.5, 1e-9) << "a zero command stays put";
  EXPECT_TRUE(log.timed_out);
  EXPECT_EQ(log.policy, "still");
  EXPECT_EQ(log.seed, 9u);
  EXPECT_EQ(log.truth.size(), 11);  // the reset and every step
  const auto j = ToJson(log);
  EXPECT_EQ(j["policy"], "still");
  EXPECT_EQ(j["timed_out"], true);
  EXPECT_EQ(j["steps"].size(), 11u);
  EXPECT_EQ(j["gesture"], "none");
}

TEST_F(PolicyTest, DemonstrationRuleEndsAtTheFirstContactEvaluationDrivesOn) {
  auto drive = [&](StopRule stop) {
    EpisodeOptions options;
    options.max_time_s = 4.0;
    options.stop = stop;
    EpisodeRecorder run(*world_, StraightScenario(-2.0), 1, options, "ram");
    while (!run.done()) run.Step({0.8, 0.0}, nullptr);
    return std::make_pair(run.end(), run.steps());
  };
  const auto [demo_end, demo_steps] = drive(StopRule::Demonstration());
  EXPECT_EQ(demo_end, EpisodeEnd::kCollision);
  EXPECT_LT(demo_steps, 40u);
  const auto [eval_end, eval_steps] = drive(StopRule::Evaluation());
  EXPECT_EQ(eval_end, EpisodeEnd::kTimeLimit) << "collisions do not end an evaluation";
  EXPECT_EQ(eval_steps, 40u);
}

TEST_F(PolicyTest, FirstReachEndsAtResetWhenTheRobotStartsAtTheGoal) {
  EpisodeOptions options;
  options.stop = StopRule::Demonstration();
  EpisodeRecorder at_goal(*world_, StraightScenario(4.4, {4.5, 0.0}), 1, options, "x");
  EXPECT_TRUE(at_goal.done());
  EXPECT_EQ(at_goal.end(), EpisodeEnd::kGoal);
  EXPECT_EQ(at_goal.steps(), 0u);
  EXPECT_EQ(at_goal.Finish().steps.size(), 1u);
  options.stop = StopRule::Evaluation();  // the gesture-free scenario: at the goal ends it too,
  EpisodeRecorder eval(*world_, StraightScenario(4.4, {4.5, 0.0}), 1, options, "x");
  EXPECT_FALSE(eval.done()) << "the evaluation rule only checks after a step";
  eval.Step({0.0, 0.0}, nullptr);
  EXPECT_EQ(eval.end(), EpisodeEnd::kGoal);
}

TEST_F(PolicyTest, EpisodePngIsWritten) {
  EpisodeOptions options;
  options.max_time_s = 0.5;
  EpisodeRecorder run(*world_, StraightScenario(-4.5), 1, options, "x");
  while (!run.done()) run.Step({0.5, 0.0}, nullptr);
  const EpisodeLog log = run.Finish();
  const std::string path =
      (std::filesystem::temp_directory_path() / "g2p_episode_test_episode.png").string();
  std::filesystem::remove(path);
  WriteEpisodePng(path, log, world_->layout(), "title");
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
}

}  // namespace
}  // namespace g2p::policy
