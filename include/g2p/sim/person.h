#pragma once
/// The gesturing person: participant style, a joint-angle pose, forward kinematics of a capsule
/// skeleton, and the gesture animation (paper section IV-A).
///
/// Person body frame H (REP-103): origin on the floor between the feet, x forward (the way the
/// person faces), y to the person's own LEFT, z up. "The person's left" is always +y_H.
/// The animation is kinematic and deterministic: PersonAnimator::Pose(t) depends only on the
/// style, the gesture, the onset time and the idle seed.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "g2p/core/gesture.h"
#include "g2p/core/pose2.h"
#include "g2p/sim/config.h"

namespace g2p::sim {

using g2p::Gesture;  // the study's gestures (g2p/core/gesture.h)
using g2p::GestureName;
using g2p::ParseGesture;
/// Motions that are not gestures (played in `none` scenarios) so that moving != gesturing.
enum class Distractor { kNone = 0, kTouchFace, kCrossArms, kShift, kWaveAway };
enum class GesturePhase { kNotStarted = 0, kRising, kHold, kReturn, kDone, kWalking };
// Pool (the participants' pools) is in g2p/sim/config.h beside their ranges

std::string_view DistractorName(Distractor d);
/// "none" | "touch_face" | "cross_arms" | "shift" | "wave_away"; throws g2p::Error otherwise.
Distractor ParseDistractor(std::string_view name);
/// The same names; std::nullopt for any other.
std::optional<Distractor> FindDistractor(std::string_view name);
std::string_view PhaseName(GesturePhase p);
std::string_view PoolName(Pool p);
/// "train" | "eval" | "hard"; throws g2p::Error on anything else.
Pool ParsePool(std::string_view name);

/// How one participant looks and moves. Drawn by DrawParticipant; all fields may be edited.
struct ParticipantStyle {
  int id = 0;
  Pool pool = Pool::kTrain;
  // body
  double height = 1.75;          // m, floor to top of head
  double leg_ratio = 1.0;        // leg length relative to the average proportion
  double arm_ratio = 1.0;        // arm length relative to the average proportion
  double shoulder_ratio = 1.0;   // shoulder width relative to the average
  double girth = 1.0;            // limb and torso thickness factor
  // colours (linear RGB in [0, 1])
  std::array<double, 3> skin = {0.80, 0.62, 0.50};
  std::array<double, 3> shirt = {0.80, 0.15, 0.15};
  std::array<double, 3> pants = {0.15, 0.18, 0.30};
  std::array<double, 3> hair = {0.12, 0.08, 0.05};
  std::array<double, 3> shoes = {0.08, 0.08, 0.08};
  bool long_sleeves = true;      // forearms in shirt colour (else skin)
  // timing and motion
  double onset_delay = 0.8;      // s after the robot starts moving
  double duration = 2.5;         // s, rise + hold + return of left/right/circle (2-3 s)
  double follow_hold = 2.0;      // s the T is held before turning (follow)
  double amplitude = 1.0;        // scale of arm elevation (1 = the textbook pose)
  double reach = 1.0;            // share of the way the arms go to a pose (0.5: halfway)
  double speed = 1.0;            // rise/return speed factor (>1 faster)
  double lean_deg = 9.0;         // sideways lean of left/right
  double walk_speed = 1.1;       // m/s (follow)
  double arc_radius = 4.5;       // m, radius of the follow walk's arc
  double idle_phase = 0.0;       // rad, phase of idle sway
};

/// The participant with this id from this pool, drawn from `ranges` (the config's
/// scenario.participants.<pool>): the same (id, pool, ranges) gives the same person every time;
/// ids in different pools are different people. Throws g2p::Error when id < 0 or the ranges are
/// invalid.
ParticipantStyle DrawParticipant(int id, Pool pool, const ParticipantRanges& ranges);
/// ... from the pool's default ranges (ParticipantPools{}).
ParticipantStyle DrawParticipant(int id, Pool pool);
/// Participants 0..count-1 of `pool` drawn from `ranges` as CSV: a header, then one row per
/// person with every drawn field (body, colours as r g b, timing and motion), so that a study's
/// people can be read next to its trials (`gesture2path sim --pool-sheet N` writes it beside the
/// picture). Throws g2p::Error when count < 1 or the ranges are invalid.
std::string ParticipantsCsv(Pool pool, const ParticipantRanges& ranges, int count);

/// Joint angles of the skeleton (radians) plus the root. Shoulder: abduction in the frontal
/// plane (0 = arm down, pi/2 = out to the side, pi = straight up), flexion forward, internal
/// rotation about the upper arm; elbow flexion folds the forearm forward. Hip: flexion forward,
/// abduction outward; knee flexion folds the shin back. Lean: roll > 0 leans to the person's left,
/// pitch > 0 leans forward (about the pelvis).
struct PersonPose {
  Pose2 root;                    // X_WH: body frame in the world
  double bob = 0.0;              // m, vertical offset of the pelvis (walking)
  double lean_roll = 0.0, lean_pitch = 0.0, torso_yaw = 0.0;
  double head_yaw = 0.0, head_pitch = 0.0;
  struct Arm {
    double abduction = 0.1, flexion = 0.0, rotation = 0.0, elbow = 0.1;
  };
  struct Leg {
    double flexion = 0.0, abduction = 0.0, knee = 0.0;
  };
  std::array<Arm, 2> arms;       // [0] left, [1] right
  std::array<Leg, 2> legs;       // [0] left, [1] right
};

/// Named points of the skeleton (for StepInfo, tests and experts).
enum Keypoint {
  kPelvis = 0, kNeck, kHead, kLeftShoulder, kLeftElbow, kLeftHand, kRightShoulder, kRightElbow,
  kRightHand, kLeftHip, kLeftKnee, kLeftFoot, kRightHip, kRightKnee, kRightFoot, kNumKeypoints
};
std::string_view KeypointName(int k);

/// The rigid segments, one MuJoCo mocap body each.
enum Segment {
  kSegPelvis = 0, kSegTorso, kSegHead, kSegLeftUpperArm, kSegLeftForearm, kSegLeftHand,
  kSegRightUpperArm, kSegRightForearm, kSegRightHand, kSegLeftThigh, kSegLeftShin, kSegLeftFoot,
  kSegRightThigh, kSegRightShin, kSegRightFoot, kNumSegments
};
std::string_view SegmentName(int s);

/// Lengths and radii derived from a style (m).
struct BodyDims {
  double hip_height, hip_half_width, thigh, shin, foot_length, foot_height;
  double torso_length, shoulder_half_width, shoulder_drop, neck, head_radius;
  double upper_arm, forearm, hand;
  double r_pelvis_x, r_pelvis_y, r_pelvis_z, r_torso_x, r_torso_y, r_torso_z;
  double r_upper_arm, r_forearm, r_hand, r_thigh, r_shin;
};
BodyDims DimsFor(const ParticipantStyle& style);

/// The skeleton in world coordinates for one pose: segment frames (for the mocap bodies) and
/// keypoints. Segment frames: capsule segments have their origin at the middle and z along the
/// bone (from the proximal to the distal joint); the others are documented in person.cc.
struct SkeletonState {
  std::array<Eigen::Vector3d, kNumSegments> seg_pos;
  std::array<Eigen::Quaterniond, kNumSegments> seg_quat;
  std::array<double, kNumSegments> seg_half_length;  // capsules: half bone length
  std::array<Eigen::Vector3d, kNumKeypoints> keypoints;  // world frame
};
void ForwardKinematics(const BodyDims& dims, const PersonPose& pose, SkeletonState* out);

/// The walking gait over a pose (the follow walk's and the walking bystanders'): legs swing in
/// antiphase with `stride` (rad of hip flexion) at gait phase `phase` (rad; pi per step), arms
/// opposite to the legs, the pelvis bobs twice per cycle.
void ApplyGait(double phase, double stride, PersonPose* pose);

/// A planar footprint part (a capsule or sphere projected onto the floor): the stadium around
/// segment [a, b] with `radius`, world frame. Used for clearance.
struct Footprint {
  Eigen::Vector2d a, b;
  double radius;
};
/// One footprint per segment, in segment order.
void PersonFootprint(const BodyDims& dims, const SkeletonState& skeleton,
                     std::array<Footprint, kNumSegments>* out);

/// The follow walk: turn over the left shoulder, then a circular arc to the end point.
struct FollowPath {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double start_yaw = 0.0;        // person yaw before the turn (facing the robot)
  double walk_yaw = 0.0;         // heading at the start of the arc (after turning CCW)
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // arc centre
  double radius = 1.0;
  double sweep = 0.0;            // signed arc angle (rad, < 0 = clockwise)
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  double length() const { return std::abs(sweep) * radius; }
  /// Position and heading after walking `s` metres along the arc (clamped to [0, length]).
  Pose2 At(double s) const;
};
/// The walk from `start` (facing start_yaw, i.e. the robot) to `end`: the person first turns
/// counter-clockwise seen from above (over the left shoulder) until facing the arc's tangent, then
/// walks a circular arc of `radius` that keeps bending counter-clockwise into the end point, so it
/// bulges to the side the person turned through (their original left). The radius is raised to
/// half the chord when it is shorter.
FollowPath MakeFollowPath(const Eigen::Vector2d& start, double start_yaw,
                          const Eigen::Vector2d& end, double radius);

struct BvhMotion;  // g2p/sim/bvh.h

/// Animates one person for one episode. Structure: style, dims, gesture; state: the onset time.
class PersonAnimator {
 public:
  PersonAnimator() = default;
  PersonAnimator(const ParticipantStyle& style, const PersonConfig& config, Gesture gesture,
                 Distractor distractor, const Pose2& X_WH, const FollowPath& follow,
                 uint64_t seed);

  /// Plays a motion-capture clip (sim/bvh.h) instead of the idle pose and distractors when the
  /// gesture is `none`, from t = 0 at the scenario's person pose, looping or holding its end.
  void set_clip(std::shared_ptr<const BvhMotion> clip, bool loop) {
    clip_ = std::move(clip);
    clip_loop_ = loop;
  }
  const BvhMotion* clip() const { return gesture_ == Gesture::kNone ? clip_.get() : nullptr; }
  /// Sets the time the gesture starts (robot started moving + onset delay); < 0: not yet.
  void set_onset(double t_onset) { onset_ = t_onset; }
  double onset() const { return onset_; }

  /// The pose and phase at time t (s since reset). Deterministic, allocation-free.
  void Evaluate(double t, PersonPose* pose, GesturePhase* phase) const;
  /// Times relative to the onset at which the phases end (rise, hold, return, walk-done).
  double rise_time() const { return rise_; }
  double hold_time() const { return hold_; }
  double return_time() const { return return_; }
  double turn_time() const;
  double walk_time() const;

  const ParticipantStyle& style() const { return style_; }
  const BodyDims& dims() const { return dims_; }
  Gesture gesture() const { return gesture_; }
  Distractor distractor() const { return distractor_; }
  const FollowPath& follow() const { return follow_; }
  /// The follow walk at t_walk s after the gesture's return: the turn, then the arc (the gait
  /// over the idle pose in *pose; past the arc's end only the root moves).
  void Walk(double t_walk, PersonPose* pose) const;

 private:
  void Idle(double t, PersonPose* pose) const;

  ParticipantStyle style_;
  PersonConfig config_;
  BodyDims dims_{};
  Gesture gesture_ = Gesture::kNone;
  Distractor distractor_ = Distractor::kNone;
  Pose2 X_WH_;
  FollowPath follow_;
  double onset_ = -1.0;
  double rise_ = 0.6, hold_ = 1.3, return_ = 0.6;
  double idle_phase_[4] = {0, 0, 0, 0};
  std::shared_ptr<const BvhMotion> clip_;
  bool clip_loop_ = true;
};

}  // namespace g2p::sim
