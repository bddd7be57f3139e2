// The project config's own sections (trial counts, policy, study): defaults, validation messages
// that name the field, and parsing as one file (configs/paper.yaml: paper_config_test.cc).
#include "g2p/eval/project_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "eval_test_support.h"
#include "g2p/core/config.h"
#include "g2p_test_support.h"

namespace g2p::eval {
namespace {

using test_support::ErrorOf;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(TrialCounts, PerGestureAndValidation) {
  const TrialCounts c = Trials(1, 2, 3, 4);
  EXPECT_EQ(c[sim::Gesture::kCircle], 1);
  EXPECT_EQ(c[sim::Gesture::kFollow], 2);
  EXPECT_EQ(c[sim::Gesture::kLeft], 3);
  EXPECT_EQ(c[sim::Gesture::kRight], 4);
  EXPECT_EQ(c[sim::Gesture::kNone], 0) << "not part of the study";
  EXPECT_EQ(ErrorOf([&] { c.Validate(); }), "<no error>");
  TrialCounts bad = c;
  bad[sim::Gesture::kRight] = -1;
  EXPECT_TRUE(Contains(ErrorOf([&] { bad.Validate(); }), "counts must be >= 0, got right: -1"));
}

TEST(StudySection, DefaultsAreThePapersCountsAndPoolMapsToTheParticipants) {
  const StudySection s;
  EXPECT_EQ(s.mpc_trials[sim::Gesture::kLeft], 5);
  EXPECT_EQ(s.mpc_trials[sim::Gesture::kCircle], 10);
  EXPECT_EQ(s.g2p_trials[sim::Gesture::kRight], 10);
  EXPECT_EQ(s.Pool(), sim::Pool::kEval);
  StudySection train = s;
  train.pool = "train";
  EXPECT_EQ(train.Pool(), sim::Pool::kTrain);
  EXPECT_EQ(ErrorOf([&] { s.Validate(); }), "<no error>");
}

TEST(StudySection, ValidateNamesTheField) {
  auto error = [](auto edit) {
    StudySection s;
    edit(s);
    return ErrorOf([&] { s.Validate(); });
  };
  EXPECT_TRUE(Contains(error([](StudySection& s) { s.participants = 1; }),
                       "participants must be >= 2 (paired tests), got 1"));
  EXPECT_TRUE(Contains(error([](StudySection& s) { s.workers = 0; }), "workers must be in 1..64"));
  EXPECT_TRUE(Contains(error([](StudySection& s) { s.workers = 65; }), "got 65"));
  EXPECT_TRUE(Contains(error([](StudySection& s) { s.checkpoint = "epoch_3.pt"; }),
                       "checkpoint must be best.pt or last.pt, got 'epoch_3.pt'"));
  EXPECT_TRUE(Contains(error([](StudySection& s) { s.pool = "test"; }),
                       "pool must be eval, hard or train, got 'test'"));
}

TEST(PolicySection, BaselineCruiseMustBeFiniteAndNonNegative) {
  PolicySection p;
  EXPECT_EQ(ErrorOf([&] { p.Validate(); }), "<no error>");
  p.baseline_cruise_mps = -0.1;
  EXPECT_TRUE(Contains(ErrorOf([&] { p.Validate(); }), "baseline_cruise_mps must be finite"));
  p.baseline_cruise_mps = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(Contains(ErrorOf([&] { p.Validate(); }), "got inf"));
}

TEST(ProjectConfig, ParsesAsOneFileAndErrorsNameTheSectionAndKey) {
  const std::string demo = std::string(G2P_SOURCE_DIR) + "/configs/demo.yaml";
  const ProjectConfig c = LoadConfig<ProjectConfig>(demo, {"study.workers=3", "train.epochs=4"});
  EXPECT_EQ(c.study.workers, 3);
  EXPECT_EQ(c.train.epochs, 4);
  EXPECT_EQ(static_cast<const void*>(&c.Collect()), static_cast<const void*>(&c))
      << "the collect stage's view is the same object";
  std::string e = ErrorOf([&] { LoadConfig<ProjectConfig>(demo, {"study.workers=0"}); });
  EXPECT_TRUE(Contains(e, "invalid 'study'")) << e;
  EXPECT_TRUE(Contains(e, "workers must be in 1..64, got 0")) << e;
  e = ErrorOf([&] { LoadConfig<ProjectConfig>(demo, {"policy.baseline_cruise_mps=-1"}); });
  EXPECT_TRUE(Contains(e, "baseline_cruise_mps must be finite and >= 0")) << e;
  e = ErrorOf([&] { LoadConfig<ProjectConfig>(demo, {"study.wokers=2"}); });
  EXPECT_TRUE(Contains(e, "unknown key 'study.wokers'")) << e;
  e = ErrorOf([&] { LoadConfig<ProjectConfig>(demo, {"study.g2p_trials.left=-2"}); });
  EXPECT_TRUE(Contains(e, "study.g2p_trials")) << e;
  EXPECT_TRUE(Contains(e, "counts must be >= 0, got left: -2")) << e;
}

}  // namespace
}  // namespace g2p::eval
