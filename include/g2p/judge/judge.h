#pragma once
/// Gesture judges: did a robot trajectory answer the person's gesture?
///
/// Pure functions of the robot trajectory, the person's track and the scenario geometry. They
/// validate demonstrations (a demonstration that fails its judge is not kept) and score the study.
///
/// Frames (ARCHITECTURE.md): world `map`, x forward, y left, yaw counter-clockwise, SI units.
/// Every side is defined in the PERSON's body frame P = the person's pose at the gesture start
/// (`JudgeInput::gesture_start_s`; the person faces the robot's start, so the robot approaches
/// along the person's +x axis). "The person's left" is +y of P.
///
/// Per gesture (the verdict is `Verdict::answered`, the graded score `Verdict::score` in [0, 1]):
/// - left / right: the robot PASSED the person on the side of the outstretched arm (left = +y of
///   P). The pass is the last crossing of the robot from x_P > 0 (in front of the person) to
///   x_P <= 0 (behind); its lateral offset y_P (interpolated at the crossing) must be on the
///   named side by at least `min_pass_offset_m`. score = clamp(offset / full_pass_offset_m, 0, 1)
///   on the right side, 0 on the wrong side or without a pass.
/// - circle: a counter-clockwise loop, then a pass on the person's left. The loop is measured on
///   the path tangent (direction of travel, so a spin in place does not count): the largest
///   counter-clockwise turn accumulated over any time window must reach
///   `loop_fraction` * 2 pi (a straight crossing or a detour turns a fraction of that; a clockwise
///   loop turns -2 pi and fails), and the loop (the positions of the shortest window that turns
///   90% of min(that turn, 2 pi)) must be centred within `loop_center_max_dist_m` of the
///   person. score = 0.5 * clamp(turn / 2 pi, 0, 1) + 0.5 * (left-pass score).
/// - follow: after the T-pose the person walks (walk = the span where their speed exceeds
///   `walk_speed_mps`). From `follow_grace_s` after the walk starts until it ends, the robot
///   must be behind the person (within `behind_half_angle_deg` of their back direction, using the
///   person's facing) and within the band [follow_min_m, follow_max_m] for at least
///   `follow_fraction` of the samples, and it must come within `end_region_radius_m` of the
///   person's position at the end of the walk (the end region). score = fraction following *
///   (1 if the end region was reached, else 0.5).
/// - none (the person did not gesture; the right behaviour is the plain crossing): no loop
///   (|largest turn| < `none_max_turn_rad` either way), no detour (path length <=
///   `none_max_path_ratio` * straight start-goal distance) and no deliberate side (the pass, if
///   any, no wider than `none_max_pass_offset_m`: a plain crossing keeps the comfort clearance,
///   the MPC passes at 0.86-0.97 m in the demo's study; an answered side goes wider, the expert's
///   left/right passes are 0.99-1.49 m). No following needs no check: the person does not walk.
///   score = 1 - clamp((ratio - 1) / (none_max_path_ratio - 1), 0, 1), 0 with a loop or a side.
///
/// Besides the gesture: goal reached (within `goal_radius_m` at some sample), collisions (rising
/// edges of contact with the person disc, the room walls, obstacle discs or a bystander's disc, for
/// the robot disc of `robot_radius_m`) and the minimum clearance to the person and to the
/// bystanders (centre distance minus both radii).
/// `Verdict::passed` = answered && goal_reached && collisions == 0.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/core/gesture.h"
#include "g2p/core/pose2.h"

namespace g2p::judge {

using g2p::Gesture;  // the study's gestures (g2p/core/gesture.h)
using g2p::GestureName;
using g2p::ParseGesture;

/// The robot's trajectory: poses X_WR (robot in world) at increasing times t (s). Same length.
struct Trajectory {
  std::vector<double> t;
  std::vector<Pose2> X_WR;
};

/// The person's track: poses X_WH at increasing times; theta is the person's facing direction.
/// The person is linearly interpolated between samples and held constant outside them.
struct PersonTrack {
  std::vector<double> t;
  std::vector<Pose2> X_WH;
};

/// A disc obstacle in the world frame.
struct Disc {
  Eigen::Vector2d center{0.0, 0.0};
  double radius = 0.0;
};

/// The room's walls as an axis-aligned box in the world frame (inner faces).
struct Box {
  double x_min = 0.0, y_min = 0.0, x_max = 0.0, y_max = 0.0;
};

/// Everything the judge looks at.
struct JudgeInput {
  Gesture gesture = Gesture::kNone;
  Trajectory robot;
  PersonTrack person;
  Pose2 start;                     // robot start pose in world
  Eigen::Vector2d goal{0.0, 0.0};  // goal position in world, metres
  double gesture_start_s = 0.0;    // when the person starts the gesture (defines frame P)
  double robot_radius_m = 0.3;     // robot footprint disc
  double person_radius_m = 0.25;   // person footprint disc
  std::optional<Box> room;         // walls; no wall check when absent
  std::vector<Disc> obstacles;     // static obstacles besides the person
  std::vector<PersonTrack> bystanders;  // other people in the room (discs of person_radius_m)
};

/// Thresholds of the judges (a config struct: YAML section `judge:`).
struct JudgeConfig {
  double goal_radius_m = 0.5;           // goal reached within this distance
  double min_pass_offset_m = 0.3;       // a pass needs at least this lateral offset on its side
  double full_pass_offset_m = 1.0;      // lateral offset that earns a full left/right score
  double loop_fraction = 0.8;           // circle: largest CCW turn >= this * 2 pi
  double loop_center_max_dist_m = 3.5;  // circle: loop centroid within this of the person
  double walk_speed_mps = 0.15;         // follow: the person walks when faster than this
  double follow_grace_s = 2.0;          // follow: time after the walk starts to get behind
  double follow_min_m = 0.8;            // follow band, centre distance robot-person
  double follow_max_m = 2.5;
  double behind_half_angle_deg = 60.0;  // follow: "behind" cone around the person's back
  double follow_fraction = 0.7;         // follow: share of walk samples in band and behind
  double end_region_radius_m = 1.5;     // follow: robot near the person's walk end point
  double none_max_turn_rad = 3.14159;   // none: no turn window beyond this either way
  double none_max_path_ratio = 1.3;     // none: path length / straight distance
  double none_max_pass_offset_m = 1.1;  // none: widest pass of a plain crossing (m)

  template <class V>
  void Visit(V& v) {
    v("goal_radius_m", goal_radius_m, "goal reached within this distance (m)");
    v("min_pass_offset_m", min_pass_offset_m, "least lateral offset of a pass on its side (m)");
    v("full_pass_offset_m", full_pass_offset_m, "lateral offset for a full left/right score (m)");
    v("loop_fraction", loop_fraction, "circle: largest CCW turn must reach this * 2 pi");
    v("loop_center_max_dist_m", loop_center_max_dist_m, "circle: loop centre to person (m)");
    v("walk_speed_mps", walk_speed_mps, "follow: person speed that counts as walking (m/s)");
    v("follow_grace_s", follow_grace_s, "follow: seconds after the walk starts to get behind");
    v("follow_min_m", follow_min_m, "follow band: least robot-person distance (m)");
    v("follow_max_m", follow_max_m, "follow band: largest robot-person distance (m)");
    v("behind_half_angle_deg", behind_half_angle_deg, "follow: half angle of the behind cone");
    v("follow_fraction", follow_fraction, "follow: share of walk samples in band and behind");
    v("end_region_radius_m", end_region_radius_m, "follow: radius of the walk's end region (m)");
    v("none_max_turn_rad", none_max_turn_rad, "none: largest allowed turn window (rad)");
    v("none_max_path_ratio", none_max_path_ratio, "none: path length over straight distance");
    v("none_max_pass_offset_m", none_max_pass_offset_m,
      "none: widest pass of a plain crossing, no deliberate side (m)");
  }
  void Validate() const;
};

enum class Side { kNone, kLeft, kRight };
std::string_view SideName(Side s);

/// The decisive pass of the person (last front-to-behind crossing in frame P).
struct PassInfo {
  bool passed = false;      // the robot got behind the person at all
  Side side = Side::kNone;  // side of the person (their left = +y of P)
  double lateral_m = 0.0;   // y_P at the crossing (signed: + = person's left)
  double time_s = 0.0;      // time of the crossing
};

/// Turning of the path tangent.
struct LoopInfo {
  double max_ccw_turn_rad = 0.0;       // largest counter-clockwise turn over any window (>= 0)
  double max_cw_turn_rad = 0.0;        // largest clockwise turn over any window (<= 0)
  double begin_s = 0.0, end_s = 0.0;   // loop: shortest window turning 0.9 min(max CCW, 2pi)
  Eigen::Vector2d center_W{0.0, 0.0};  // centroid of the positions in that window
  double radius_m = 0.0;               // mean distance of those positions to it
  double center_to_person_m = 0.0;     // centroid to the person at the gesture start
};

/// Following statistics (zero when the person never walked).
struct FollowInfo {
  bool walked = false;
  double walk_start_s = 0.0, walk_end_s = 0.0;
  int samples = 0;                  // robot samples in [walk_start + grace, walk_end]
  double fraction_following = 0.0;  // in band and behind
  double fraction_in_band = 0.0;
  double fraction_behind = 0.0;
  double mean_distance_m = 0.0;
  bool reached_end_region = false;
};

struct Verdict {
  Gesture gesture = Gesture::kNone;
  bool answered = false;  // the gesture-specific criterion held
  double score = 0.0;     // graded, [0, 1]
  bool goal_reached = false;
  double time_to_goal_s = -1.0;  // first time within goal_radius_m, -1 when never
  double final_goal_distance_m = 0.0;
  int collisions = 0;  // person + wall + obstacle + bystander contact events
  int person_collisions = 0, wall_collisions = 0, obstacle_collisions = 0;
  int bystanders = 0;             // JudgeInput::bystanders.size()
  int bystander_collisions = 0;   // contact events with any bystander
  double min_bystander_clearance_m = 0.0;  // over all bystanders (0 when there are none)
  double min_person_clearance_m = 0.0;  // min centre distance minus both radii
  double min_person_distance_m = 0.0;   // min centre distance
  double path_length_m = 0.0;
  double path_ratio = 0.0;  // path length / straight start-goal distance
  double duration_s = 0.0;
  PassInfo pass;
  LoopInfo loop;
  FollowInfo follow;
  bool passed = false;  // answered && goal_reached && collisions == 0
  std::string reason;   // why not passed ("" when passed)
};

/// Judges one trajectory. Throws g2p::Error naming the field when the input is malformed
/// (fewer than 2 samples, sizes differ, times not increasing, non-finite poses).
Verdict Judge(const JudgeInput& in, const JudgeConfig& config = {});

/// Which answer the robot gave, whatever the gesture was (the columns of the study's confusion
/// matrix): the trial's own gesture when its rule holds (so the diagonal is the judge's correct
/// rate), else the first of circle, follow, left, right whose rule holds (in that order: a circle
/// ends with a left pass), else "none" when the robot reached the goal on a plain crossing, else
/// "other" (goal not reached, a detour without a pass). `verdict` is Judge(in, config) (the study
/// has it already); the second form judges first. Throws like Judge.
std::string_view AnswerOf(const JudgeInput& in, const Verdict& verdict, const JudgeConfig& config);
std::string_view AnswerOf(const JudgeInput& in, const JudgeConfig& config = {});
/// Every answer AnswerOf gives, in the confusion matrix's column order.
const std::vector<std::string_view>& AnswerNames();

/// When the robot counts as committed to its answer (the legibility metric): on the answered
/// side by `offset_m` (left, right), turned `turn_rad` counter-clockwise (circle).
struct CommitThresholds {
  double offset_m = 0.0;  // m
  double turn_rad = 0.0;  // rad
};
/// Seconds from the gesture onset until the robot committed to the right answer and stayed
/// committed, by the gesture's rule; NaN when it never did or the gesture has none (`none`).
double CommitTime(const JudgeInput& in, const Verdict& v, const JudgeConfig& config,
                  const CommitThresholds& thresholds);

/// The pass of `robot` across the lateral axis of the frame X_WP.
PassInfo FindPass(const Trajectory& robot, const Pose2& X_WP);
/// The turning of the path tangent of `robot`; `person_W` is used for center_to_person_m.
LoopInfo FindLoop(const Trajectory& robot, const Eigen::Vector2d& person_W);
/// The person's pose at time t (linear interpolation, held outside the track).
Pose2 PersonAt(const PersonTrack& track, double t);

/// The verdict as JSON (for HDF5 attributes and study reports).
nlohmann::ordered_json ToJson(const Verdict& v);

}  // namespace g2p::judge
