#pragma once
/// The paper's own statistics (Sec. V, Fig. 7 and 8, Table I), run exactly as the paper ran them,
/// on the four questionnaire items answered by measured proxies.
///
/// The questions (paper Sec. IV-C) and their proxies, each mapped to the paper's 1-5 Likert scale
/// by a monotone rule (`LikertConfig` holds the constants):
///   Q1 Safe    "The robot maintained a safe distance at all times."
///              1 + 4 clamp(min clearance / safe_full_m, 0, 1); 1 when the robot collided.
///   Q2 Clarity "It was clear what the robot wanted to do."
///              5 - 4 clamp(legibility_s / clarity_worst_s, 0, 1); 1 when it never committed.
///   Q3 Correct "The robot responded correctly to my gesture."
///              1 + 4 x the judge's graded score (in [0, 1]).
///   Q4 Trust   "The robot paid attention to what I was doing."
///              5 - 4 clamp(response_latency_s / trust_worst_s, 0, 1); 1 when it never departed
///              from the straight start-goal line.
///
/// The tests, per the paper's text:
/// - Fig. 7: per gesture, Q1-Q4 grouped: each participant's mean over the four questions (each
///   question first averaged over that participant's trials), Gesture2Path vs MPC by a paired
///   t-test over participants.
/// - Fig. 8 / per-question effect: a one-way repeated-measures ANOVA per question, one factor
///   (policy: Gesture2Path, MPC), a participant's cell = the mean over the four gestures of their
///   per-gesture means; reported as F(df_num, df_den) and p.
/// - Table I: per gesture, mean durations of both policies, their ratio (the paper's: circle
///   56/35, follow 45/38, left 45/38, right 46/33 s) and a paired t-test on the participants'
///   mean durations (a goal not reached counts as the episode limit).

#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "g2p/eval/metrics.h"
#include "g2p/eval/stats.h"

namespace g2p::eval {

inline constexpr int kQuestions = 4;
/// "Safe", "Clarity", "Correct", "Trust" (the paper's order, Q1-Q4).
const std::array<std::string, kQuestions>& QuestionNames();

/// Q1-Q4 on 1-5 from a trial's metrics object (as eval::ToJson(EpisodeMetrics) writes it: NaN as
/// null). Throws g2p::Error when a needed metric is missing.
std::array<double, kQuestions> QuestionScores(const nlohmann::json& metrics,
                                              const LikertConfig& config);

/// The paper's table I durations (s, mean of each policy) per gesture.
inline const std::map<std::string, std::array<double, 2>>& PaperTableIDurations() {
  static const std::map<std::string, std::array<double, 2>> d = {
      {"circle", {56, 35}}, {"follow", {45, 38}}, {"left", {45, 38}}, {"right", {46, 33}}};
  return d;
}

/// One policy's finished trials of one gesture (trial JSON lines as the study writes them).
using TrialList = std::vector<const nlohmann::json*>;

/// participant -> the mean of value(trial) over that participant's trials (NaN values skipped):
/// the paper's unit of analysis, a participant's mean rating.
std::map<int, double> ParticipantMeans(const TrialList& trials,
                                       const std::function<double(const nlohmann::json&)>& value);

struct PaperComparison {
  std::string policy, baseline;  // e.g. "g2p" vs "mpc"
  struct Gesture {
    std::string name;
    Summary pooled_policy, pooled_baseline;  // over participants, Q1-4 pooled (Fig. 7)
    std::array<Summary, kQuestions> q_policy, q_baseline;  // over participants (Fig. 8)
    bool has_pooled_test = false;
    TTestResult pooled_test;  // policy - baseline
    double duration_policy = 0, duration_baseline = 0;  // mean over reached-goal trials, s
    double ratio = 0;                                   // policy / baseline (NaN if undefined)
    bool has_duration_test = false;
    TTestResult duration_test;
  };
  std::vector<Gesture> gestures;
  std::array<bool, kQuestions> has_anova{};
  std::array<AnovaEffect, kQuestions> anova;  // per question, factor policy
  int anova_subjects = 0;
};

/// The paper's statistics of `policy` against `baseline`. `trials[family][gesture]`;
/// `gestures` in report order; `limit_s` is the episode limit (a goal not reached counts as it in
/// the duration test). Gestures that either family lacks are skipped.
PaperComparison ComparePaperStyle(
    const std::map<std::string, std::map<std::string, TrialList>>& trials,
    const std::string& policy, const std::string& baseline, const std::vector<std::string>& gestures,
    const LikertConfig& likert, double limit_s);

nlohmann::ordered_json ToJson(const PaperComparison& c);

}  // namespace g2p::eval
