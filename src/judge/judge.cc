#include "g2p/judge/judge.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace g2p::judge {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// the path tangent is sampled every this many metres of travel (ignores jitter and spins)
constexpr double kTangentStepM = 0.05;

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

template <class Poses>
void CheckSeries(const std::vector<double>& t, const Poses& poses, const char* name) {
  Require(t.size() == poses.size(), "judge: {}.t has {} samples but {} poses", name, t.size(),
          poses.size());
  Require(t.size() >= 2, "judge: {} needs at least 2 samples, got {}", name, t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    Require(std::isfinite(t[i]) && poses[i].IsFinite(), "judge: {}[{}] is not finite", name, i);
    Require(i == 0 || t[i] > t[i - 1], "judge: {}.t must increase, but t[{}] = {} <= t[{}] = {}",
            name, i, t[i], i - 1, t[i - 1]);
  }
}

}  // namespace

std::string_view SideName(Side s) {
  switch (s) {
    case Side::kNone:
      return "none";
    case Side::kLeft:
      return "left";
    case Side::kRight:
      return "right";
  }
  return "?";
}

void JudgeConfig::Validate() const {
  Require(goal_radius_m > 0, "goal_radius_m must be > 0");
  Require(min_pass_offset_m >= 0 && full_pass_offset_m > 0,
          "min_pass_offset_m must be >= 0 and full_pass_offset_m > 0");
  Require(loop_fraction > 0 && loop_fraction <= 1.5, "loop_fraction must be in (0, 1.5]");
  Require(follow_min_m >= 0 && follow_max_m > follow_min_m,
          "follow band needs 0 <= follow_min_m < follow_max_m");
  Require(follow_fraction > 0 && follow_fraction <= 1, "follow_fraction must be in (0, 1]");
  Require(behind_half_angle_deg > 0 && behind_half_angle_deg <= 180,
          "behind_half_angle_deg must be in (0, 180]");
  Require(none_max_path_ratio > 1, "none_max_path_ratio must be > 1");
  Require(none_max_pass_offset_m > 0, "none_max_pass_offset_m must be > 0");
}

Pose2 PersonAt(const PersonTrack& track, double t) {
  const auto& ts = track.t;
  if (t <= ts.front()) return track.X_WH.front();
  if (t >= ts.back()) return track.X_WH.back();
  const size_t i = size_t(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
  const double a = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
  return Pose2::Interpolate(track.X_WH[i - 1], track.X_WH[i], a);
}

PassInfo FindPass(const Trajectory& robot, const Pose2& X_WP) {
  PassInfo pass;
  Eigen::Vector2d prev = X_WP.InverseTransformPoint(robot.X_WR.front().translation());
  bool crossed = false;
  for (size_t i = 1; i < robot.X_WR.size(); ++i) {
    const Eigen::Vector2d cur = X_WP.InverseTransformPoint(robot.X_WR[i].translation());
    // a crossing from in front (x_P > 0) to behind (x_P <= 0); the last one decides
    if (prev.x() > 0.0 && cur.x() <= 0.0) {
      const double a = prev.x() / (prev.x() - cur.x());
      pass.lateral_m = prev.y() + a * (cur.y() - prev.y());
      pass.time_s = robot.t[i - 1] + a * (robot.t[i] - robot.t[i - 1]);
      crossed = true;
    }
    prev = cur;
  }
  // passed only when the robot is still behind the person at the end
  pass.passed = crossed && prev.x() <= 0.0;
  if (pass.passed) pass.side = pass.lateral_m > 0.0 ? Side::kLeft : Side::kRight;
  return pass;
}

LoopInfo FindLoop(const Trajectory& robot, const Eigen::Vector2d& person_W) {
  LoopInfo loop;
  // sample the path tangent every kTangentStepM of travel
  struct Sample {
    double t;
    Eigen::Vector2d p;
    double turn;  // cumulative unwrapped turn of the tangent
  };
  std::vector<Sample> s;
  Eigen::Vector2d anchor = robot.X_WR.front().translation();
  double heading = 0.0, turn = 0.0;
  bool have_heading = false;
  for (size_t i = 1; i < robot.X_WR.size(); ++i) {
    const Eigen::Vector2d p = robot.X_WR[i].translation();
    const Eigen::Vector2d d = p - anchor;
    if (d.norm() < kTangentStepM) continue;
    const double h = std::atan2(d.y(), d.x());
    if (have_heading) turn += WrapAngle(h - heading);
    heading = h;
    have_heading = true;
    s.push_back({robot.t[i], p, turn});
    anchor = p;
  }
  if (s.size() < 2) return loop;

  // largest rise (CCW) and fall (CW) of the cumulative turn over any window
  size_t i_min = 0, i_max = 0;
  for (size_t j = 1; j < s.size(); ++j) {
    loop.max_ccw_turn_rad = std::max(loop.max_ccw_turn_rad, s[j].turn - s[i_min].turn);
    loop.max_cw_turn_rad = std::min(loop.max_cw_turn_rad, s[j].turn - s[i_max].turn);
    if (s[j].turn < s[i_min].turn) i_min = j;
    if (s[j].turn > s[i_max].turn) i_max = j;
  }

  // the loop itself: the shortest window that turns 90% of min(largest CCW turn, 2 pi)
  const double target = 0.9 * std::min(loop.max_ccw_turn_rad, kTwoPi);
  size_t best_begin = 0, best_end = s.size() - 1;
  for (size_t i = 0; i + 1 < s.size(); ++i)
    for (size_t j = i + 1; j < s.size() && j - i < best_end - best_begin; ++j)
      if (s[j].turn - s[i].turn >= target) {
        best_begin = i;
        best_end = j;
        break;
      }

  // centroid and mean radius of the positions in the CCW window
  Eigen::Vector2d c(0.0, 0.0);
  for (size_t j = best_begin; j <= best_end; ++j) c += s[j].p;
  c /= double(best_end - best_begin + 1);
  double r = 0.0;
  for (size_t j = best_begin; j <= best_end; ++j) r += (s[j].p - c).norm();
  loop.radius_m = r / double(best_end - best_begin + 1);
  loop.center_W = c;
  loop.begin_s = s[best_begin].t;
  loop.end_s = s[best_end].t;
  loop.center_to_person_m = (c - person_W).norm();
  return loop;
}

namespace {

FollowInfo JudgeFollow(const JudgeInput& in, const JudgeConfig& cfg) {
  FollowInfo f;
  const auto& pt = in.person.t;
  const auto& ph = in.person.X_WH;
  // the walk: from the first to the last track segment faster than walk_speed_mps
  for (size_t i = 1; i < pt.size(); ++i) {
    if (pt[i] <= in.gesture_start_s) continue;
    const double speed =
        (ph[i].translation() - ph[i - 1].translation()).norm() / (pt[i] - pt[i - 1]);
    if (speed <= cfg.walk_speed_mps) continue;
    if (!f.walked) f.walk_start_s = pt[i - 1];
    f.walked = true;
    f.walk_end_s = pt[i];
  }
  if (!f.walked) return f;

  const Eigen::Vector2d end_W = PersonAt(in.person, f.walk_end_s).translation();
  const double cos_behind = std::cos(cfg.behind_half_angle_deg * std::numbers::pi / 180.0);
  int in_band = 0, behind = 0, following = 0;
  double dist_sum = 0.0;
  for (size_t i = 0; i < in.robot.t.size(); ++i) {
    const double t = in.robot.t[i];
    const Eigen::Vector2d p = in.robot.X_WR[i].translation();
    // the end region counts from the walk's start on
    if (t >= f.walk_start_s && (p - end_W).norm() <= cfg.end_region_radius_m)
      f.reached_end_region = true;
    if (t < f.walk_start_s + cfg.follow_grace_s || t > f.walk_end_s) continue;
    // band and behind-cone in the person's current body frame
    const Pose2 X_WH = PersonAt(in.person, t);
    const Eigen::Vector2d rel = p - X_WH.translation();
    const double d = rel.norm();
    const Eigen::Vector2d facing(std::cos(X_WH.theta), std::sin(X_WH.theta));
    const bool b = d > 1e-9 && rel.dot(facing) <= -d * cos_behind;
    const bool band = d >= cfg.follow_min_m && d <= cfg.follow_max_m;
    in_band += band;
    behind += b;
    following += band && b;
    dist_sum += d;
    ++f.samples;
  }
  if (f.samples > 0) {
    f.fraction_in_band = double(in_band) / f.samples;
    f.fraction_behind = double(behind) / f.samples;
    f.fraction_following = double(following) / f.samples;
    f.mean_distance_m = dist_sum / f.samples;
  }
  return f;
}

}  // namespace

namespace {

// goal, path length, clearance and collisions, sample by sample
void MeasureTrack(const JudgeInput& in, const JudgeConfig& cfg, Verdict* out) {
  Verdict& v = *out;
  const size_t n = in.robot.t.size();
  bool touch_person = false, touch_wall = false, touch_obstacle = false;
  std::vector<char> touch_bystander(in.bystanders.size(), 0);
  v.bystanders = int(in.bystanders.size());
  double min_bystander_distance = std::numeric_limits<double>::infinity();
  v.min_person_distance_m = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = in.robot.X_WR[i].translation();
    if (i > 0) v.path_length_m += (p - in.robot.X_WR[i - 1].translation()).norm();
    const double dg = (p - in.goal).norm();
    if (dg <= cfg.goal_radius_m && !v.goal_reached) {
      v.goal_reached = true;
      v.time_to_goal_s = in.robot.t[i] - in.robot.t.front();
    }
    const double dp = (p - PersonAt(in.person, in.robot.t[i]).translation()).norm();
    v.min_person_distance_m = std::min(v.min_person_distance_m, dp);
    // contact events are rising edges, so one long contact counts once
    const bool person = dp < in.robot_radius_m + in.person_radius_m;
    bool wall = false;
    if (in.room) {
      const Box& b = *in.room;
      const double r = in.robot_radius_m;
      wall =
          p.x() - r < b.x_min || p.x() + r > b.x_max || p.y() - r < b.y_min || p.y() + r > b.y_max;
    }
    bool obstacle = false;
    for (const Disc& d : in.obstacles)
      obstacle = obstacle || (p - d.center).norm() < in.robot_radius_m + d.radius;
    v.person_collisions += person && !touch_person;
    v.wall_collisions += wall && !touch_wall;
    v.obstacle_collisions += obstacle && !touch_obstacle;
    touch_person = person;
    touch_wall = wall;
    touch_obstacle = obstacle;
    for (size_t b = 0; b < in.bystanders.size(); ++b) {
      const double db = (p - PersonAt(in.bystanders[b], in.robot.t[i]).translation()).norm();
      min_bystander_distance = std::min(min_bystander_distance, db);
      const bool contact = db < in.robot_radius_m + in.person_radius_m;
      v.bystander_collisions += contact && !touch_bystander[b];
      touch_bystander[b] = contact;
    }
  }
  v.collisions =
      v.person_collisions + v.wall_collisions + v.obstacle_collisions + v.bystander_collisions;
  v.min_bystander_clearance_m =
      in.bystanders.empty()
          ? 0.0
          : min_bystander_distance - in.robot_radius_m - in.person_radius_m;
  v.min_person_clearance_m = v.min_person_distance_m - in.robot_radius_m - in.person_radius_m;
  v.final_goal_distance_m = (in.robot.X_WR.back().translation() - in.goal).norm();
  const double straight = (in.goal - in.start.translation()).norm();
  v.path_ratio = straight > 1e-9 ? v.path_length_m / straight : 0.0;

}

// a pass on `side`: its score (0 on the wrong side or without a pass) and whether it counts
double SideScore(const Verdict& v, const JudgeConfig& cfg, Side side) {
  if (!v.pass.passed || v.pass.side != side) return 0.0;
  return Clamp01(std::abs(v.pass.lateral_m) / cfg.full_pass_offset_m);
}
bool SideOk(const Verdict& v, const JudgeConfig& cfg, Side side) {
  return v.pass.passed && v.pass.side == side &&
         std::abs(v.pass.lateral_m) >= cfg.min_pass_offset_m;
}
std::string DescribePass(const Verdict& v) {
  if (!v.pass.passed) return "did not pass the person";
  return fmt::format("passed on the person's {} at {:.2f} m", SideName(v.pass.side),
                     std::abs(v.pass.lateral_m));
}

// first index j >= from such that ok[i] holds for every i in [j, to); -1 when none
int FirstStablyTrue(const std::vector<bool>& ok, int from, int to) {
  int j = -1;
  for (int i = to - 1; i >= from; --i) {
    if (!ok[i]) break;
    j = i;
  }
  return j;
}

// the first sample index after time `s` (n when none)
int FirstAfter(const std::vector<double>& t, double s) {
  const int n = static_cast<int>(t.size());
  for (int i = 0; i < n; ++i)
    if (t[i] > s) return i;
  return n;
}

// What the commit rules read: the episode, its verdict and the thresholds.
struct CommitInput {
  const JudgeInput& in;
  const Verdict& v;
  const JudgeConfig& cfg;
  const CommitThresholds& th;
  double onset;           // the gesture start, s
  int first_after_onset;  // the first robot sample at or after it
};

// How the judge treats one gesture: what answers it, and when the robot visibly committed to
// that answer. One class per gesture, chosen by RuleFor.
class GestureRule {
 public:
  virtual ~GestureRule() = default;
  // sets v->answered, v->score and v->reason (and what the rule measures, such as v->follow)
  virtual void Decide(const JudgeInput& in, const JudgeConfig& cfg, Verdict* v) const = 0;
  // seconds from the onset until committed; NaN: never (or no such moment for the gesture)
  virtual double Commit(const CommitInput&) const { return kNaN; }
};

// left / right: pass the person on that side
class SidePassRule final : public GestureRule {
 public:
  explicit SidePassRule(Side want) : want_(want) {}
  void Decide(const JudgeInput& in, const JudgeConfig& cfg, Verdict* out) const override {
    Verdict& v = *out;
    v.answered = SideOk(v, cfg, want_);
    v.score = SideScore(v, cfg, want_);
    if (!v.answered)
      v.reason = fmt::format("{} gesture: {} (needs the person's {} by >= {:.2f} m)",
                             GestureName(v.gesture), DescribePass(v), SideName(want_),
                             cfg.min_pass_offset_m);
  }
  // committed: on the answer's side of the person by commit_offset_m until the pass, for good
  double Commit(const CommitInput& c) const override {
    if (!c.v.answered) return kNaN;
    const auto& t = c.in.robot.t;
    const double side = want_ == Side::kLeft ? 1.0 : -1.0;
    const Pose2 X_WP = PersonAt(c.in.person, c.onset);
    const int end = FirstAfter(t, c.v.pass.time_s);
    std::vector<bool> ok(t.size(), false);
    for (int i = 0; i < end; ++i)
      ok[i] = side * X_WP.InverseTransformPoint(c.in.robot.X_WR[i].translation()).y() >=
              c.th.offset_m;
    const int j = FirstStablyTrue(ok, c.first_after_onset, end);
    return j >= 0 ? t[j] - c.onset : kNaN;
  }

 private:
  Side want_;
};

// circle: a counter-clockwise loop around the person, then the pass on their left
class CircleRule final : public GestureRule {
 public:
  void Decide(const JudgeInput&, const JudgeConfig& cfg, Verdict* out) const override {
    Verdict& v = *out;
    const bool loop_ok = v.loop.max_ccw_turn_rad >= cfg.loop_fraction * kTwoPi &&
                         v.loop.center_to_person_m <= cfg.loop_center_max_dist_m;
    v.answered = loop_ok && SideOk(v, cfg, Side::kLeft);
    v.score =
        0.5 * Clamp01(v.loop.max_ccw_turn_rad / kTwoPi) + 0.5 * SideScore(v, cfg, Side::kLeft);
    if (!loop_ok)
      v.reason = fmt::format(
          "circle gesture: largest counter-clockwise turn {:.0f} deg (needs {:.0f}) with its "
          "centre {:.2f} m from the person (at most {:.2f}); largest clockwise turn {:.0f} deg",
          v.loop.max_ccw_turn_rad * 180 / std::numbers::pi, cfg.loop_fraction * 360.0,
          v.loop.center_to_person_m, cfg.loop_center_max_dist_m,
          v.loop.max_cw_turn_rad * 180 / std::numbers::pi);
    else if (!v.answered)
      v.reason = fmt::format("circle gesture: looped, but {} (needs the person's left)",
                             DescribePass(v));
  }
  // committed: the path tangent has turned commit_turn_rad counter-clockwise since the onset
  double Commit(const CommitInput& c) const override {
    if (!c.v.answered) return kNaN;
    const auto& t = c.in.robot.t;
    const auto& X = c.in.robot.X_WR;
    const int n = static_cast<int>(t.size());
    double net = 0, last_angle = 0;
    bool have = false;
    for (int i = c.first_after_onset; i + 1 < n; ++i) {
      const Eigen::Vector2d d = X[i + 1].translation() - X[i].translation();
      if (d.norm() < 1e-4) continue;
      const double a = std::atan2(d.y(), d.x());
      if (have) net += WrapAngle(a - last_angle);
      last_angle = a;
      have = true;
      if (net >= c.th.turn_rad) return t[i + 1] - c.onset;
    }
    return kNaN;
  }
};

// follow: behind the walking person, within the band, for most of the walk, up to its end
class FollowRule final : public GestureRule {
 public:
  void Decide(const JudgeInput& in, const JudgeConfig& cfg, Verdict* out) const override {
    Verdict& v = *out;
    v.follow = JudgeFollow(in, cfg);
    v.answered = v.follow.walked && v.follow.samples > 0 &&
                 v.follow.fraction_following >= cfg.follow_fraction &&
                 v.follow.reached_end_region;
    v.score = v.follow.fraction_following * (v.follow.reached_end_region ? 1.0 : 0.5);
    if (!v.follow.walked)
      v.reason = "follow gesture: the person never walked";
    else if (!v.answered)
      v.reason = fmt::format(
          "follow gesture: followed {:.0f}% of the walk (needs {:.0f}%; in band {:.0f}%, "
          "behind {:.0f}%), end region {}",
          100 * v.follow.fraction_following, 100 * cfg.follow_fraction,
          100 * v.follow.fraction_in_band, 100 * v.follow.fraction_behind,
          v.follow.reached_end_region ? "reached" : "not reached");
  }
  // committed: from the first sample after which >= 80 % of the walk's samples are in the band
  double Commit(const CommitInput& c) const override {
    if (!c.v.follow.walked) return kNaN;
    const auto& t = c.in.robot.t;
    const auto& X = c.in.robot.X_WR;
    const double cos_half = std::cos(c.cfg.behind_half_angle_deg * std::numbers::pi / 180.0);
    const int end = FirstAfter(t, c.v.follow.walk_end_s);
    std::vector<bool> ok(t.size(), false);
    for (int i = 0; i < end; ++i) {
      const Pose2 X_WH = PersonAt(c.in.person, t[i]);
      const Eigen::Vector2d d = X[i].translation() - X_WH.translation();
      const double dist = d.norm();
      const Eigen::Vector2d back = -X_WH.RotateVector({1, 0});
      ok[i] = dist >= c.cfg.follow_min_m && dist <= c.cfg.follow_max_m && dist > 0 &&
              d.dot(back) / dist >= cos_half;
    }
    // suffix share of committed samples, scanning backwards
    int good = 0;
    int best = -1;
    for (int i = end - 1; i >= c.first_after_onset; --i) {
      good += ok[i] ? 1 : 0;
      if (ok[i] && good >= 0.8 * (end - i)) best = i;
    }
    return best >= 0 && c.v.answered ? t[best] - c.onset : kNaN;
  }
};

// none: the plain crossing, no loop and no detour
class NoGestureRule final : public GestureRule {
 public:
  void Decide(const JudgeInput&, const JudgeConfig& cfg, Verdict* out) const override {
    Verdict& v = *out;
    const bool no_loop = v.loop.max_ccw_turn_rad < cfg.none_max_turn_rad &&
                         -v.loop.max_cw_turn_rad < cfg.none_max_turn_rad;
    const bool no_detour = v.path_ratio <= cfg.none_max_path_ratio;
    // a pass no wider than the plain crossing's keeps no deliberate side
    const bool no_side = !v.pass.passed || std::abs(v.pass.lateral_m) <= cfg.none_max_pass_offset_m;
    v.answered = no_loop && no_detour && no_side;
    v.score = no_loop && no_side
                  ? 1.0 - Clamp01((v.path_ratio - 1.0) / (cfg.none_max_path_ratio - 1.0))
                  : 0.0;
    if (!no_loop)
      v.reason = "no gesture: the robot looped";
    else if (!no_detour)
      v.reason =
          fmt::format("no gesture: detour, path {:.2f} x the straight distance (max {:.2f})",
                      v.path_ratio, cfg.none_max_path_ratio);
    else if (!no_side)
      v.reason = fmt::format("no gesture: a deliberate pass on the person's {}, {:.2f} m wide "
                             "(a plain crossing: <= {:.2f} m)",
                             SideName(v.pass.side), std::abs(v.pass.lateral_m),
                             cfg.none_max_pass_offset_m);
  }
};

const GestureRule& RuleFor(Gesture g) {
  static const SidePassRule left(Side::kLeft), right(Side::kRight);
  static const CircleRule circle;
  static const FollowRule follow;
  static const NoGestureRule none;
  switch (g) {
    case Gesture::kLeft: return left;
    case Gesture::kRight: return right;
    case Gesture::kCircle: return circle;
    case Gesture::kFollow: return follow;
    case Gesture::kNone: return none;
  }
  Fail("judge: no rule for gesture {}", static_cast<int>(g));
}

}  // namespace

namespace {

// everything of a verdict that does not depend on the gesture's rule
Verdict Measured(const JudgeInput& in, const JudgeConfig& cfg) {
  CheckSeries(in.robot.t, in.robot.X_WR, "robot");
  CheckSeries(in.person.t, in.person.X_WH, "person");
  for (size_t b = 0; b < in.bystanders.size(); ++b)
    CheckSeries(in.bystanders[b].t, in.bystanders[b].X_WH,
                fmt::format("bystanders[{}]", b).c_str());
  Require(in.robot_radius_m >= 0 && in.person_radius_m >= 0, "judge: radii must be >= 0");
  Verdict v;
  v.gesture = in.gesture;
  v.duration_s = in.robot.t.back() - in.robot.t.front();
  MeasureTrack(in, cfg, &v);
  // the person's body frame at the gesture start decides every side
  const Pose2 X_WP = PersonAt(in.person, in.gesture_start_s);
  v.pass = FindPass(in.robot, X_WP);
  v.loop = FindLoop(in.robot, X_WP.translation());
  return v;
}

}  // namespace

const std::vector<std::string_view>& AnswerNames() {
  static const std::vector<std::string_view> names = {"circle", "follow", "left", "right",
                                                      "none", "other"};
  return names;
}

std::string_view AnswerOf(const JudgeInput& in, const Verdict& verdict, const JudgeConfig& cfg) {
  // the rules read only the verdict's measured parts (pass, loop, goal) and the input
  auto answers = [&](const Verdict& v) {
    return v.answered && (v.gesture != Gesture::kNone || v.goal_reached);
  };
  // the trial's own gesture first (the diagonal agrees with the judge), then the others
  if (answers(verdict)) return GestureName(verdict.gesture);
  for (Gesture g : {Gesture::kCircle, Gesture::kFollow, Gesture::kLeft, Gesture::kRight,
                    Gesture::kNone}) {
    if (g == verdict.gesture) continue;
    Verdict v = verdict;
    v.gesture = g;
    RuleFor(g).Decide(in, cfg, &v);
    if (answers(v)) return GestureName(g);
  }
  return "other";
}

std::string_view AnswerOf(const JudgeInput& in, const JudgeConfig& cfg) {
  return AnswerOf(in, Judge(in, cfg), cfg);
}

Verdict Judge(const JudgeInput& in, const JudgeConfig& cfg) {
  Verdict v = Measured(in, cfg);
  RuleFor(in.gesture).Decide(in, cfg, &v);

  v.passed = v.answered && v.goal_reached && v.collisions == 0;
  if (v.reason.empty() && !v.goal_reached)
    v.reason = fmt::format("goal not reached (final distance {:.2f} m, radius {:.2f} m)",
                           v.final_goal_distance_m, cfg.goal_radius_m);
  if (v.reason.empty() && v.collisions > 0)
    v.reason = fmt::format("{} collision(s): person {}, walls {}, obstacles {}{}", v.collisions,
                           v.person_collisions, v.wall_collisions, v.obstacle_collisions,
                           v.bystanders > 0
                               ? fmt::format(", bystanders {}", v.bystander_collisions)
                               : std::string());
  return v;
}

double CommitTime(const JudgeInput& in, const Verdict& v, const JudgeConfig& cfg,
                  const CommitThresholds& th) {
  const auto& t = in.robot.t;
  const double onset = in.gesture_start_s;
  const int first = static_cast<int>(std::lower_bound(t.begin(), t.end(), onset) - t.begin());
  return RuleFor(in.gesture).Commit({in, v, cfg, th, onset, first});
}

nlohmann::ordered_json ToJson(const Verdict& v) {
  nlohmann::ordered_json j;
  j["gesture"] = GestureName(v.gesture);
  j["passed"] = v.passed;
  j["answered"] = v.answered;
  j["score"] = v.score;
  j["reason"] = v.reason;
  j["goal_reached"] = v.goal_reached;
  j["time_to_goal_s"] = v.time_to_goal_s;
  j["final_goal_distance_m"] = v.final_goal_distance_m;
  j["collisions"] = v.collisions;
  j["person_collisions"] = v.person_collisions;
  j["wall_collisions"] = v.wall_collisions;
  j["obstacle_collisions"] = v.obstacle_collisions;
  if (v.bystanders > 0) {  // only with bystanders: a verdict without them reads as before
    j["bystander_collisions"] = v.bystander_collisions;
    j["min_bystander_clearance_m"] = v.min_bystander_clearance_m;
  }
  j["min_person_clearance_m"] = v.min_person_clearance_m;
  j["min_person_distance_m"] = v.min_person_distance_m;
  j["path_length_m"] = v.path_length_m;
  j["path_ratio"] = v.path_ratio;
  j["duration_s"] = v.duration_s;
  j["pass"] = {{"passed", v.pass.passed},
               {"side", SideName(v.pass.side)},
               {"lateral_m", v.pass.lateral_m},
               {"time_s", v.pass.time_s}};
  j["loop"] = {{"max_ccw_turn_rad", v.loop.max_ccw_turn_rad},
               {"max_cw_turn_rad", v.loop.max_cw_turn_rad},
               {"begin_s", v.loop.begin_s},
               {"end_s", v.loop.end_s},
               {"radius_m", v.loop.radius_m},
               {"center_to_person_m", v.loop.center_to_person_m}};
  if (v.gesture == Gesture::kFollow)
    j["follow"] = {{"walked", v.follow.walked},
                   {"walk_start_s", v.follow.walk_start_s},
                   {"walk_end_s", v.follow.walk_end_s},
                   {"samples", v.follow.samples},
                   {"fraction_following", v.follow.fraction_following},
                   {"fraction_in_band", v.follow.fraction_in_band},
                   {"fraction_behind", v.follow.fraction_behind},
                   {"mean_distance_m", v.follow.mean_distance_m},
                   {"reached_end_region", v.follow.reached_end_region}};
  return j;
}

}  // namespace g2p::judge
