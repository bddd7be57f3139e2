#include "g2p/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace g2p::eval {
namespace {

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

}  // namespace

namespace {

// the Safe metrics toward one person's track (the same for the gesturing person and every
// bystander): minimum clearance, seconds inside the zones, contact events
PersonSafety SafetyToward(const judge::JudgeInput& in, const judge::PersonTrack& track,
                          const MetricsConfig& config) {
  const auto& t = in.robot.t;
  const auto& X = in.robot.X_WR;
  const int n = static_cast<int>(t.size());
  PersonSafety ps;
  ps.min_clearance_m = std::numeric_limits<double>::infinity();
  bool touching = false;
  for (int i = 0; i < n; ++i) {
    const Pose2 X_WB = judge::PersonAt(track, t[i]);
    const double clearance = (X[i].translation() - X_WB.translation()).norm() -
                             in.robot_radius_m - in.person_radius_m;
    ps.min_clearance_m = std::min(ps.min_clearance_m, clearance);
    ps.collisions += clearance < 0 && !touching;
    touching = clearance < 0;
    if (i + 1 == n) break;
    const double dt = t[i + 1] - t[i];
    if (clearance < config.intimate_m) ps.time_within_045_s += dt;
    if (clearance < config.personal_m) ps.time_within_12_s += dt;
  }
  return ps;
}

}  // namespace

EpisodeMetrics ComputeMetrics(const judge::JudgeInput& in, const judge::Verdict& verdict,
                              const std::vector<double>& speeds, const MetricsConfig& config,
                              const judge::JudgeConfig& jc) {
  EpisodeMetrics m;
  const auto& t = in.robot.t;
  const auto& X = in.robot.X_WR;
  const int n = static_cast<int>(t.size());
  m.correct = verdict.answered;
  m.score = verdict.score;
  m.collisions = verdict.collisions;
  m.success = verdict.passed;
  m.path_length_m = verdict.path_length_m;
  m.duration_s = verdict.goal_reached ? verdict.time_to_goal_s : EpisodeMetrics::kNaN;
  if (n < 2) return m;
  const double onset = in.gesture_start_s;
  int first_after_onset = n;
  for (int i = 0; i < n; ++i)
    if (t[i] >= onset) {
      first_after_onset = i;
      break;
    }

  // safety: clearance to the person along the episode, time inside the zones; the same toward
  // each bystander
  m.min_clearance_m = verdict.min_person_clearance_m;
  const PersonSafety person = SafetyToward(in, in.person, config);
  m.time_within_045_s = person.time_within_045_s;
  m.time_within_12_s = person.time_within_12_s;
  for (const judge::PersonTrack& b : in.bystanders)
    m.bystanders.push_back(SafetyToward(in, b, config));

  // path irregularity: heading turned beyond the initial turn a straight path needs
  double turned = 0;
  for (int i = 0; i + 1 < n; ++i) turned += std::abs(WrapAngle(X[i + 1].theta - X[i].theta));
  const Eigen::Vector2d to_goal = in.goal - in.start.translation();
  const double needed = std::abs(WrapAngle(std::atan2(to_goal.y(), to_goal.x()) - in.start.theta));
  m.path_irregularity_rad = std::max(0.0, turned - needed);

  // response latency: first departure from the straight start-goal line after onset
  for (int i = first_after_onset; i < n; ++i) {
    if (SegmentDistance(X[i].translation(), in.start.translation(), in.goal) > config.departure_m) {
      m.response_latency_s = t[i] - onset;
      break;
    }
  }

  // legibility: onset until the robot commits to the right answer and stays committed
  m.legibility_s =
      judge::CommitTime(in, verdict, jc, {config.commit_offset_m, config.commit_turn_rad});

  // jerk from the executed forward speeds (estimated from poses when not given)
  std::vector<double> v = speeds;
  if (static_cast<int>(v.size()) != n) {
    v.assign(n, 0.0);
    for (int i = 1; i < n; ++i)
      v[i] = (X[i].translation() - X[i - 1].translation()).norm() / std::max(1e-9, t[i] - t[i - 1]);
    v[0] = v[1];  // no speed before the first sample: assume it matched the second
  }
  int end = n;
  if (verdict.goal_reached)
    for (int i = 0; i < n; ++i)
      if (t[i] > verdict.time_to_goal_s) {
        end = i;
        break;
      }
  double sum = 0;
  int count = 0;
  for (int i = 0; i + 2 < end; ++i) {
    const double dt0 = t[i + 1] - t[i], dt1 = t[i + 2] - t[i + 1];
    const double a0 = (v[i + 1] - v[i]) / dt0, a1 = (v[i + 2] - v[i + 1]) / dt1;
    const double j = (a1 - a0) / (0.5 * (dt0 + dt1));
    sum += j * j;
    ++count;
  }
  m.jerk_rms = count ? std::sqrt(sum / count) : 0.0;
  return m;
}

const std::vector<std::string>& MetricNames() {
  static const std::vector<std::string> names = {
      "correct", "score", "min_clearance_m", "time_within_045_s", "time_within_12_s",
      "collisions", "legibility_s", "path_irregularity_rad", "response_latency_s", "duration_s",
      "success", "path_length_m", "jerk_rms"};
  return names;
}

double MetricValue(const EpisodeMetrics& m, const std::string& name) {
  if (name == "correct") return m.correct ? 1.0 : 0.0;
  if (name == "score") return m.score;
  if (name == "min_clearance_m") return m.min_clearance_m;
  if (name == "time_within_045_s") return m.time_within_045_s;
  if (name == "time_within_12_s") return m.time_within_12_s;
  if (name == "collisions") return m.collisions;
  if (name == "legibility_s") return m.legibility_s;
  if (name == "path_irregularity_rad") return m.path_irregularity_rad;
  if (name == "response_latency_s") return m.response_latency_s;
  if (name == "duration_s") return m.duration_s;
  if (name == "success") return m.success ? 1.0 : 0.0;
  if (name == "path_length_m") return m.path_length_m;
  if (name == "jerk_rms") return m.jerk_rms;
  Fail("unknown metric '{}'", name);
}

nlohmann::ordered_json ToJson(const EpisodeMetrics& m) {
  nlohmann::ordered_json j;
  for (const auto& name : MetricNames()) {
    const double v = MetricValue(m, name);
    j[name] = std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  }
  if (!m.bystanders.empty()) {  // only with bystanders: metrics without them read as before
    auto& people = j["bystanders"] = nlohmann::ordered_json::array();
    for (const PersonSafety& ps : m.bystanders)
      people.push_back({{"min_clearance_m", ps.min_clearance_m},
                        {"time_within_045_s", ps.time_within_045_s},
                        {"time_within_12_s", ps.time_within_12_s},
                        {"collisions", ps.collisions}});
  }
  return j;
}

}  // namespace g2p::eval
