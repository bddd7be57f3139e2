#pragma once
/// Measured metrics of one study episode, standing in for the paper's four questions
/// (Safe, Clarity, Correct, Trust) plus efficiency. Every metric is a pure function of the robot
/// trajectory, the person's track and the scenario, computed after the episode.
///
/// Definitions (frame P = the person's body frame at gesture onset, person's left = +y of P;
/// "clearance" = robot-disc to person-disc distance, i.e. centre distance minus both radii):
/// - Correct: `correct` = the judge's verdict (judge::Verdict::answered), `score` its graded score.
/// - Safe (toward every person: the gesturing one in these fields, each bystander in
///   `bystanders`): `min_clearance_m`; `time_within_045_s` / `time_within_12_s` = seconds with clearance
///   below 0.45 m (Hall's intimate zone) / 1.2 m (personal zone); `collisions` (judge events).
/// - Clarity: `legibility_s` = seconds from gesture onset until the robot has committed to the
///   right answer and stays committed (left/right: on the correct side of P's x axis by at least
///   `commit_offset_m` from then until its pass; circle: its path tangent has turned
///   counter-clockwise by at least `commit_turn_rad` more than it turned clockwise, measured from
///   onset; follow: behind the walking person within the follow band from then until the walk ends
///   with at most brief exits); NaN when it never commits. `path_irregularity_rad` = total absolute
///   turning of the heading minus the turning a straight start-to-goal path needs.
/// - Trust/attention: `response_latency_s` = seconds from gesture onset to the first sample where
///   the robot is more than `departure_m` away from the straight start-goal line (the path a
///   gesture-blind robot would take in an empty room); NaN if it never departs.
/// - Efficiency: `duration_s` (time to reach the goal; NaN when never reached), `success`
///   (judge::Verdict::passed), `path_length_m`, `jerk_rms` (m/s^3, RMS of the time derivative of
///   the forward acceleration from the executed speeds).

#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "g2p/judge/judge.h"

namespace g2p::eval {

/// Constants of the proxy-to-Likert rules (the `metrics.likert` config section).
struct LikertConfig {
  double safe_full_m = 1.2;       // clearance that earns a full Safe score (Hall's personal zone)
  double clarity_worst_s = 10.0;  // commitment this late (or never) earns Clarity 1
  double trust_worst_s = 10.0;    // departure this late (or never) earns Trust 1
  template <class V>
  void Visit(V& v) {
    v("safe_full_m", safe_full_m, "Q1 Safe: min clearance scored 5 (m); 0 m scores 1");
    v("clarity_worst_s", clarity_worst_s, "Q2 Clarity: commitment this late after onset scores 1 (s)");
    v("trust_worst_s", trust_worst_s, "Q4 Trust: departure this late after onset scores 1 (s)");
  }
  void Validate() const;
};

struct MetricsConfig {
  double commit_offset_m = 0.5;   // left/right: lateral offset that counts as committed
  double commit_turn_rad = 1.57;  // circle: net CCW turn that counts as committed
  double departure_m = 0.5;       // latency: distance from the straight line that counts
  double intimate_m = 0.45;       // Safe: clearance of the intimate zone
  double personal_m = 1.2;        // Safe: clearance of the personal zone
  LikertConfig likert;            // the paper's four questions on 1-5 (g2p/eval/paper_stats.h)

  template <class V>
  void Visit(V& v) {
    v("commit_offset_m", commit_offset_m, "left/right: committed lateral offset (m)");
    v("commit_turn_rad", commit_turn_rad, "circle: committed net CCW turn (rad)");
    v("departure_m", departure_m, "latency: distance from the straight line (m)");
    v("intimate_m", intimate_m, "clearance of the intimate zone (m)");
    v("personal_m", personal_m, "clearance of the personal zone (m)");
    v("likert", likert, "rules mapping the measured proxies to the paper's 1-5 questions");
  }
};

/// The Safe metrics toward one bystander (the same definitions as toward the person).
struct PersonSafety {
  double min_clearance_m = 0.0;
  double time_within_045_s = 0.0;
  double time_within_12_s = 0.0;
  int collisions = 0;
};

struct EpisodeMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Correct
  bool correct = false;
  double score = 0.0;
  // Safe
  double min_clearance_m = kNaN;
  double time_within_045_s = 0.0;
  double time_within_12_s = 0.0;
  int collisions = 0;
  // Clarity
  double legibility_s = kNaN;
  double path_irregularity_rad = 0.0;
  // Trust / attention
  double response_latency_s = kNaN;
  // efficiency
  double duration_s = kNaN;
  bool success = false;
  double path_length_m = 0.0;
  double jerk_rms = 0.0;
  // Safe toward each bystander (JudgeInput::bystanders order; empty without bystanders). The
  // judge's `collisions` above already counts contacts with them.
  std::vector<PersonSafety> bystanders;
};

/// Computes the metrics. `speeds` are the executed forward speeds (m/s) at the trajectory's
/// samples (may be empty: then they are estimated from the poses).
/// `judge_config` supplies the follow band and behind cone (the same thresholds the verdict used).
EpisodeMetrics ComputeMetrics(const judge::JudgeInput& in, const judge::Verdict& verdict,
                              const std::vector<double>& speeds, const MetricsConfig& config = {},
                              const judge::JudgeConfig& judge_config = {});

/// The metric names in report order and their value as a double (bools as 0/1).
const std::vector<std::string>& MetricNames();
double MetricValue(const EpisodeMetrics& m, const std::string& name);
nlohmann::ordered_json ToJson(const EpisodeMetrics& m);

}  // namespace g2p::eval
