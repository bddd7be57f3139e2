#include "g2p/sim/person.h"
#include "g2p/sim/bvh.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "g2p/core/error.h"
#include "g2p/core/rng.h"

namespace g2p::sim {

namespace {

constexpr double kPi = std::numbers::pi;

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

Matrix3d Rx(double a) { return AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d Ry(double a) { return AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d Rz(double a) { return AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}
double Lerp(double a, double b, double t) { return a + (b - a) * t; }

std::array<double, 3> Hsv(double h, double s, double v) {
  h = (h - std::floor(h)) * 6.0;
  const int i = static_cast<int>(h) % 6;
  const double f = h - std::floor(h);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

std::array<double, 3> Mix(const std::array<double, 3>& a, const std::array<double, 3>& b,
                          double t) {
  return {Lerp(a[0], b[0], t), Lerp(a[1], b[1], t), Lerp(a[2], b[2], t)};
}

// the segment frame of a bone from joint p to joint q: origin in the middle, z along p -> q
void BoneFrame(const Vector3d& p, const Vector3d& q, const Matrix3d& R_limb, Vector3d* pos,
               Eigen::Quaterniond* quat, double* half) {
  *pos = 0.5 * (p + q);
  // limb frames point their bone along -z; flipping about x turns it to +z
  *quat = Eigen::Quaterniond(R_limb * Rx(kPi));
  quat->normalize();
  *half = 0.5 * (q - p).norm();
}

}  // namespace

std::string_view DistractorName(Distractor d) {
  switch (d) {
    case Distractor::kNone: return "none";
    case Distractor::kTouchFace: return "touch_face";
    case Distractor::kCrossArms: return "cross_arms";
    case Distractor::kShift: return "shift";
    case Distractor::kWaveAway: return "wave_away";
  }
  return "?";
}

std::optional<Distractor> FindDistractor(std::string_view name) {
  for (Distractor d : {Distractor::kNone, Distractor::kTouchFace, Distractor::kCrossArms,
                       Distractor::kShift, Distractor::kWaveAway})
    if (DistractorName(d) == name) return d;
  return std::nullopt;
}

Distractor ParseDistractor(std::string_view name) {
  if (const auto d = FindDistractor(name)) return *d;
  Fail("unknown distractor '{}' (expected none|touch_face|cross_arms|shift|wave_away)", name);
}

std::string_view PhaseName(GesturePhase p) {
  switch (p) {
    case GesturePhase::kNotStarted: return "not_started";
    case GesturePhase::kRising: return "rising";
    case GesturePhase::kHold: return "hold";
    case GesturePhase::kReturn: return "return";
    case GesturePhase::kDone: return "done";
    case GesturePhase::kWalking: return "walking";
  }
  return "?";
}

std::string_view PoolName(Pool p) {
  switch (p) {
    case Pool::kTrain: return "train";
    case Pool::kEval: return "eval";
    case Pool::kHard: return "hard";
  }
  return "?";
}

Pool ParsePool(std::string_view name) {
  for (Pool p : {Pool::kTrain, Pool::kEval, Pool::kHard})
    if (PoolName(p) == name) return p;
  Fail("unknown participant pool '{}' (expected train|eval|hard)", name);
}

const ParticipantRanges& ParticipantPools::Of(Pool p) const {
  switch (p) {
    case Pool::kTrain: return train;
    case Pool::kEval: return eval;
    case Pool::kHard: return hard;
  }
  Fail("no participant pool {}", static_cast<int>(p));
}

std::string_view KeypointName(int k) {
  static constexpr std::string_view kNames[kNumKeypoints] = {
      "pelvis",         "neck",        "head",      "left_shoulder", "left_elbow",
      "left_hand",      "right_shoulder", "right_elbow", "right_hand", "left_hip",
      "left_knee",      "left_foot",   "right_hip", "right_knee",    "right_foot"};
  return k >= 0 && k < kNumKeypoints ? kNames[k] : "?";
}

std::string_view SegmentName(int s) {
  static constexpr std::string_view kNames[kNumSegments] = {
      "pelvis",     "torso",      "head",       "l_upper_arm", "l_forearm",
      "l_hand",     "r_upper_arm", "r_forearm", "r_hand",      "l_thigh",
      "l_shin",     "l_foot",     "r_thigh",    "r_shin",      "r_foot"};
  return s >= 0 && s < kNumSegments ? kNames[s] : "?";
}

ParticipantStyle DrawParticipant(int id, Pool pool) {
  static const ParticipantPools defaults;
  return DrawParticipant(id, pool, defaults.Of(pool));
}

ParticipantStyle DrawParticipant(int id, Pool pool, const ParticipantRanges& r) {
  Require(id >= 0, "participant id must be >= 0, got {}", id);
  r.Validate();
  // separate named streams: demonstrators, held-out and hard participants never share a draw
  Rng rng = Rng::Stream(0x67327053ull, fmt::format("participant.{}", PoolName(pool)),
                        static_cast<uint64_t>(id));
  // a [lo, hi] range; lo == hi is that value, without a draw
  auto draw = [&rng](const std::array<double, 2>& range) {
    return range[0] == range[1] ? range[0] : rng.Uniform(range[0], range[1]);
  };
  ParticipantStyle s;
  s.id = id;
  s.pool = pool;
  s.height = std::clamp(rng.Normal(r.height_mean, r.height_sd), r.height[0], r.height[1]);
  s.leg_ratio = draw(r.leg_ratio);
  s.arm_ratio = draw(r.arm_ratio);
  s.shoulder_ratio = draw(r.shoulder_ratio);
  s.girth = draw(r.girth);
  s.skin = Mix({0.93, 0.78, 0.66}, {0.36, 0.24, 0.17}, draw(r.skin));
  // saturated shirts contrast with the pale walls and grey floor (drawn value, saturation, hue:
  // the order in which the draws have always come, so the same ids are the same people)
  const double value = draw(r.shirt_value);
  const double sat = draw(r.shirt_saturation);
  s.shirt = Hsv(rng.Uniform01(), sat, value);
  static const std::array<double, 3> kPants[] = {
      {0.10, 0.13, 0.28}, {0.08, 0.08, 0.09}, {0.22, 0.22, 0.24}, {0.45, 0.38, 0.25},
      {0.18, 0.28, 0.45}, {0.25, 0.15, 0.10}};
  s.pants = kPants[rng.UniformInt(0, 5)];
  static const std::array<double, 3> kHair[] = {
      {0.05, 0.04, 0.03}, {0.20, 0.12, 0.06}, {0.45, 0.30, 0.15}, {0.75, 0.62, 0.35},
      {0.35, 0.33, 0.32}};
  s.hair = kHair[rng.UniformInt(0, 4)];
  s.shoes = Mix({0.05, 0.05, 0.05}, {0.9, 0.9, 0.9}, rng.Bernoulli(0.3) ? 1.0 : 0.0);
  s.long_sleeves = rng.Bernoulli(0.6);
  s.onset_delay = draw(r.onset_delay);
  s.duration = draw(r.duration);
  s.follow_hold = draw(r.follow_hold);
  s.amplitude = draw(r.amplitude);
  s.speed = draw(r.speed);
  s.lean_deg = draw(r.lean_deg);
  s.walk_speed = draw(r.walk_speed);
  s.arc_radius = draw(r.arc_radius);
  s.idle_phase = rng.Uniform(0.0, 2 * kPi);
  // drawn last, and only when the pool has them: the default pools' people stay who they were
  s.reach = draw(r.reach);
  if (r.shirt_grey_probability > 0 && rng.Bernoulli(r.shirt_grey_probability)) {
    const double v = draw(r.shirt_grey_value);
    s.shirt = {v, v, v * 0.98};
  }
  return s;
}

std::string ParticipantsCsv(Pool pool, const ParticipantRanges& ranges, int count) {
  Require(count >= 1, "participants table: count must be >= 1, got {}", count);
  auto rgb = [](const std::array<double, 3>& c) {
    return fmt::format("{:.3f},{:.3f},{:.3f}", c[0], c[1], c[2]);
  };
  std::string csv =
      "pool,id,height,leg_ratio,arm_ratio,shoulder_ratio,girth,skin_r,skin_g,skin_b,shirt_r,"
      "shirt_g,shirt_b,pants_r,pants_g,pants_b,long_sleeves,onset_delay,duration,follow_hold,"
      "amplitude,reach,speed,lean_deg,walk_speed,arc_radius\n";
  for (int id = 0; id < count; ++id) {
    const ParticipantStyle s = DrawParticipant(id, pool, ranges);
    csv += fmt::format("{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{},{},{},{},{:.3f},{:.3f},{:.3f},"
                       "{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}\n",
                       PoolName(pool), id, s.height, s.leg_ratio, s.arm_ratio, s.shoulder_ratio,
                       s.girth, rgb(s.skin), rgb(s.shirt), rgb(s.pants), s.long_sleeves ? 1 : 0,
                       s.onset_delay, s.duration, s.follow_hold, s.amplitude, s.reach, s.speed,
                       s.lean_deg, s.walk_speed, s.arc_radius);
  }
  return csv;
}

BodyDims DimsFor(const ParticipantStyle& s) {
  Require(s.height > 0.5 && s.height < 2.5, "participant height must be in (0.5, 2.5) m, got {}",
          s.height);
  Require(s.leg_ratio > 0 && s.arm_ratio > 0 && s.shoulder_ratio > 0 && s.girth > 0,
          "participant proportions must be > 0");
  const double h = s.height, g = s.girth;
  BodyDims d{};
  d.head_radius = 0.058 * h;
  d.neck = 0.035 * h;
  d.foot_height = 0.04 * h;
  d.foot_length = 0.15 * h;
  d.hip_height = 0.50 * h * s.leg_ratio;
  d.hip_half_width = 0.052 * h;
  d.thigh = 0.5 * (d.hip_height - d.foot_height);
  d.shin = d.thigh;
  const double neck_base = h - 2 * d.head_radius - d.neck;
  d.torso_length = neck_base - d.hip_height;
  d.shoulder_drop = 0.035 * h;
  d.shoulder_half_width = 0.115 * h * s.shoulder_ratio;
  d.upper_arm = 0.172 * h * s.arm_ratio;
  d.forearm = 0.150 * h * s.arm_ratio;
  d.hand = 0.10 * h * s.arm_ratio;
  d.r_pelvis_x = 0.11 * g;
  d.r_pelvis_y = 0.17 * g;
  d.r_pelvis_z = 0.12;
  d.r_torso_x = 0.12 * g;
  d.r_torso_y = 0.17 * g * s.shoulder_ratio;
  d.r_torso_z = 0.42 * d.torso_length;
  // sleeves and limbs slightly bulkier than anatomy so an arm is >= 2 px wide at 64x64, 5 m
  d.r_upper_arm = 0.055 * g;
  d.r_forearm = 0.048 * g;
  d.r_hand = 0.045;
  d.r_thigh = 0.08 * g;
  d.r_shin = 0.06 * g;
  return d;
}

void ForwardKinematics(const BodyDims& d, const PersonPose& pose, SkeletonState* out) {
  const Matrix3d R_H = Rz(pose.root.theta);
  const Vector3d p_H(pose.root.x, pose.root.y, 0.0);
  // pelvis: legs hang from it; the upper body leans about it
  const Vector3d pelvis = p_H + Vector3d(0, 0, d.hip_height + pose.bob);
  const Matrix3d R_torso =
      R_H * Rx(-pose.lean_roll) * Ry(pose.lean_pitch) * Rz(pose.torso_yaw);
  const Vector3d neck = pelvis + R_torso * Vector3d(0, 0, d.torso_length);
  const Matrix3d R_head = R_torso * Rz(pose.head_yaw) * Ry(pose.head_pitch);
  const Vector3d head = neck + R_torso * Vector3d(0, 0, d.neck * 0.6) +
                        R_head * Vector3d(0, 0, d.neck * 0.4 + d.head_radius);

  out->seg_pos[kSegPelvis] = pelvis;
  out->seg_quat[kSegPelvis] = Eigen::Quaterniond(R_H);
  out->seg_half_length[kSegPelvis] = 0;
  out->seg_pos[kSegTorso] = pelvis;
  out->seg_quat[kSegTorso] = Eigen::Quaterniond(R_torso);
  out->seg_half_length[kSegTorso] = 0;
  out->seg_pos[kSegHead] = head;
  out->seg_quat[kSegHead] = Eigen::Quaterniond(R_head);
  out->seg_half_length[kSegHead] = 0;
  out->keypoints[kPelvis] = pelvis;
  out->keypoints[kNeck] = neck;
  out->keypoints[kHead] = head;

  // arms: side +1 left, -1 right
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? 1.0 : -1.0;
    const PersonPose::Arm& a = pose.arms[i];
    const Vector3d shoulder =
        pelvis + R_torso * Vector3d(0, side * d.shoulder_half_width,
                                    d.torso_length - d.shoulder_drop);
    const Matrix3d R_upper = R_torso * Ry(-a.flexion) * Rx(side * a.abduction) *
                             Rz(-side * a.rotation);
    const Vector3d elbow = shoulder + R_upper * Vector3d(0, 0, -d.upper_arm);
    const Matrix3d R_fore = R_upper * Ry(-a.elbow);
    const Vector3d wrist = elbow + R_fore * Vector3d(0, 0, -d.forearm);
    const Vector3d hand_tip = wrist + R_fore * Vector3d(0, 0, -d.hand);
    const int s0 = i == 0 ? kSegLeftUpperArm : kSegRightUpperArm;
    BoneFrame(shoulder, elbow, R_upper, &out->seg_pos[s0], &out->seg_quat[s0],
              &out->seg_half_length[s0]);
    BoneFrame(elbow, wrist, R_fore, &out->seg_pos[s0 + 1], &out->seg_quat[s0 + 1],
              &out->seg_half_length[s0 + 1]);
    BoneFrame(wrist, hand_tip, R_fore, &out->seg_pos[s0 + 2], &out->seg_quat[s0 + 2],
              &out->seg_half_length[s0 + 2]);
    const int k0 = i == 0 ? kLeftShoulder : kRightShoulder;
    out->keypoints[k0] = shoulder;
    out->keypoints[k0 + 1] = elbow;
    out->keypoints[k0 + 2] = 0.5 * (wrist + hand_tip);
  }

  // legs
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? 1.0 : -1.0;
    const PersonPose::Leg& l = pose.legs[i];
    const Vector3d hip = pelvis + R_H * Vector3d(0, side * d.hip_half_width, 0);
    const Matrix3d R_thigh = R_H * Ry(-l.flexion) * Rx(side * l.abduction);
    const Vector3d knee = hip + R_thigh * Vector3d(0, 0, -d.thigh);
    const Matrix3d R_shin = R_thigh * Ry(l.knee);
    const Vector3d ankle = knee + R_shin * Vector3d(0, 0, -d.shin);
    const int s0 = i == 0 ? kSegLeftThigh : kSegRightThigh;
    BoneFrame(hip, knee, R_thigh, &out->seg_pos[s0], &out->seg_quat[s0],
              &out->seg_half_length[s0]);
    BoneFrame(knee, ankle, R_shin, &out->seg_pos[s0 + 1], &out->seg_quat[s0 + 1],
              &out->seg_half_length[s0 + 1]);
    // foot frame: at the ankle, level, facing the body's heading
    out->seg_pos[s0 + 2] = ankle;
    out->seg_quat[s0 + 2] = Eigen::Quaterniond(R_H);
    out->seg_half_length[s0 + 2] = 0;
    const int k0 = i == 0 ? kLeftHip : kRightHip;
    out->keypoints[k0] = hip;
    out->keypoints[k0 + 1] = knee;
    out->keypoints[k0 + 2] = ankle;
  }
}

void PersonFootprint(const BodyDims& d, const SkeletonState& sk,
                     std::array<Footprint, kNumSegments>* out) {
  auto xy = [](const Vector3d& p) { return Vector2d(p.x(), p.y()); };
  for (int s = 0; s < kNumSegments; ++s) {
    const Matrix3d R = sk.seg_quat[s].toRotationMatrix();
    const Vector3d c = sk.seg_pos[s];
    Footprint& f = (*out)[s];
    switch (s) {
      case kSegPelvis: {
        // ellipsoid: a stadium along its y axis with the x semi-axis as radius
        const Vector3d e = R.col(1) * (d.r_pelvis_y - d.r_pelvis_x);
        f = {xy(c - e), xy(c + e), d.r_pelvis_x};
        break;
      }
      case kSegTorso: {
        const Vector3d cc = c + R * Vector3d(0, 0, d.torso_length * 0.58);
        const Vector3d e = R.col(1) * (d.shoulder_half_width);
        f = {xy(cc - e), xy(cc + e), std::max(d.r_torso_x, d.r_upper_arm * 1.1)};
        break;
      }
      case kSegHead:
        f = {xy(c), xy(c), d.head_radius};
        break;
      case kSegLeftFoot:
      case kSegRightFoot: {
        const Vector3d a = c + R * Vector3d(-0.25 * d.foot_length + 0.05, 0, 0);
        const Vector3d b = c + R * Vector3d(0.75 * d.foot_length - 0.05, 0, 0);
        f = {xy(a), xy(b), 0.05};
        break;
      }
      default: {
        const double r = (s == kSegLeftUpperArm || s == kSegRightUpperArm) ? d.r_upper_arm
                         : (s == kSegLeftForearm || s == kSegRightForearm) ? d.r_forearm
                         : (s == kSegLeftHand || s == kSegRightHand)       ? d.r_hand
                         : (s == kSegLeftThigh || s == kSegRightThigh)     ? d.r_thigh
                                                                           : d.r_shin;
        const Vector3d e = R.col(2) * sk.seg_half_length[s];
        f = {xy(c - e), xy(c + e), r};
        break;
      }
    }
  }
}

Pose2 FollowPath::At(double s) const {
  s = std::clamp(s, 0.0, length());
  const double phi = (sweep >= 0 ? 1.0 : -1.0) * s / radius;
  const Vector2d r0 = start - centre;
  const double c = std::cos(phi), sn = std::sin(phi);
  const Vector2d p = centre + Vector2d(c * r0.x() - sn * r0.y(), sn * r0.x() + c * r0.y());
  return Pose2(p, WrapAngle(walk_yaw + phi));
}

FollowPath MakeFollowPath(const Vector2d& start, double start_yaw, const Vector2d& end,
                          double radius) {
  FollowPath f;
  f.start = start;
  f.end = end;
  f.start_yaw = start_yaw;
  const Vector2d chord = end - start;
  const double L = chord.norm();
  f.radius = std::max(radius, 0.5 * L + 1e-6);
  const double beta = std::atan2(chord.y(), chord.x());
  const double alpha = L > 1e-9 ? std::asin(std::min(1.0, L / (2 * f.radius))) : 0.0;
  // counter-clockwise arc: the tangent starts to the right of the chord, the centre is on its left
  f.walk_yaw = WrapAngle(beta - alpha);
  f.centre = start + f.radius * Vector2d(-std::sin(f.walk_yaw), std::cos(f.walk_yaw));
  f.sweep = 2 * alpha;
  return f;
}

namespace {

// The gesture envelope at one instant: what every gesture's pose is blended in with.
struct Blend {
  double e;       // 0 at rest, 1 while the pose is held
  double tg;      // s since the onset
  double tremor;  // a small oscillation while holding, so a held pose is not a still image
  double reach;   // the participant's share of the way to the arm pose (1: all the way)
  void Arm(PersonPose::Arm& arm, double abd, double flex, double rot, double elbow) const {
    const double w = e * reach;
    arm.abduction = Lerp(arm.abduction, abd, w);
    arm.flexion = Lerp(arm.flexion, flex, w);
    arm.rotation = Lerp(arm.rotation, rot, w);
    arm.elbow = Lerp(arm.elbow, elbow, w);
  }
};

// How the person performs one gesture: how long the pose is held, and the pose. One class per
// gesture, chosen by MotionFor.
class GestureMotion {
 public:
  virtual ~GestureMotion() = default;
  // seconds the pose is held, given the rise and return times
  virtual double Hold(const ParticipantStyle& s, double rise, double ret) const {
    return std::max(0.4, s.duration - rise - ret);
  }
  // blends the gesture's pose into *p (the idle pose); may move *phase on (follow: the walk)
  virtual void Pose(const PersonAnimator& a, const Blend& b, PersonPose* p,
                    GesturePhase* phase) const = 0;
};

// circle: the right hand straight up to the ceiling, raised through the front (not the side,
// where it would pass through the "right" pose)
class CircleMotion final : public GestureMotion {
  void Pose(const PersonAnimator& a, const Blend& b, PersonPose* p, GesturePhase*) const override {
    const double amp = a.style().amplitude;
    b.Arm(p->arms[1], 0.10, kPi - 0.6 * (1.05 - amp) + b.tremor, 0.0, 0.08);
  }
};

// left / right: the arm out to that side at shoulder height while leaning that way
class SideMotion final : public GestureMotion {
 public:
  SideMotion(int arm, double sign) : arm_(arm), sign_(sign) {}
  void Pose(const PersonAnimator& a, const Blend& b, PersonPose* p, GesturePhase*) const override {
    const double amp = a.style().amplitude;
    const double lean = a.style().lean_deg * kPi / 180.0;
    b.Arm(p->arms[arm_], 0.5 * kPi * (0.9 + 0.1 * amp) + b.tremor, 0.05, 0.0, 0.06);
    p->lean_roll = Lerp(p->lean_roll, sign_ * lean, b.e);
    p->head_yaw = Lerp(p->head_yaw, sign_ * 0.15, b.e);
  }

 private:
  int arm_;      // 0 left, 1 right
  double sign_;  // +1 left, -1 right
};

// follow: both arms out to the side, feet together (a "T"), then the walk
class FollowMotion final : public GestureMotion {
  double Hold(const ParticipantStyle& s, double, double) const override { return s.follow_hold; }
  void Pose(const PersonAnimator& a, const Blend& b, PersonPose* p,
            GesturePhase* phase) const override {
    const double amp = a.style().amplitude;
    const double abd = 0.5 * kPi * (0.96 + 0.04 * amp);
    b.Arm(p->arms[0], abd + b.tremor, 0.0, 0.0, 0.05);
    b.Arm(p->arms[1], abd - b.tremor, 0.0, 0.0, 0.05);
    const double together = -std::atan2(a.dims().hip_half_width - 0.06, a.dims().hip_height);
    p->legs[0].abduction = Lerp(p->legs[0].abduction, together, b.e);
    p->legs[1].abduction = Lerp(p->legs[1].abduction, together, b.e);
    p->lean_roll *= 1.0 - b.e;
    if (*phase == GesturePhase::kDone) {
      const double tw = b.tg - a.rise_time() - a.hold_time() - a.return_time();
      if (tw < a.turn_time() + a.walk_time()) *phase = GesturePhase::kWalking;
      a.Walk(tw, p);
    }
  }
};

// none: no gesture, or a distractor motion that is not one
class NoGestureMotion final : public GestureMotion {
  void Pose(const PersonAnimator& a, const Blend& b, PersonPose* p, GesturePhase*) const override {
    if (a.distractor() == Distractor::kTouchFace) {
      b.Arm(p->arms[1], 0.30, 1.05, 0.45, 2.35);
      p->head_pitch = Lerp(p->head_pitch, 0.15, b.e);
    } else if (a.distractor() == Distractor::kCrossArms) {
      b.Arm(p->arms[0], 0.22, 0.55, 1.05, 1.85);
      b.Arm(p->arms[1], 0.22, 0.62, 1.05, 1.85);
    } else if (a.distractor() == Distractor::kShift) {
      // weight from foot to foot: the hips sway sideways, the body leans over the loaded leg
      const double sway = std::sin(2 * kPi * 0.6 * b.tg);
      p->root = p->root * Pose2(0.0, 0.07 * b.e * sway, 0.0);
      p->lean_roll += 0.09 * b.e * sway;
      p->legs[0].abduction += 0.05 * b.e * sway;
      p->legs[1].abduction -= 0.05 * b.e * sway;
      p->legs[sway > 0 ? 1 : 0].knee += 0.15 * b.e * std::abs(sway);
    } else if (a.distractor() == Distractor::kWaveAway) {
      // turned away to the person's left, waving the right hand at someone else
      p->torso_yaw = Lerp(p->torso_yaw, 1.2, b.e);
      p->head_yaw = Lerp(p->head_yaw, 0.35, b.e);
      b.Arm(p->arms[1], 1.45, 0.1, -1.2 + 0.45 * std::sin(2 * kPi * 1.6 * b.tg), 1.3);
    }
  }
};

const GestureMotion& MotionFor(Gesture g) {
  static const CircleMotion circle;
  static const SideMotion left(0, 1.0), right(1, -1.0);
  static const FollowMotion follow;
  static const NoGestureMotion none;
  switch (g) {
    case Gesture::kCircle: return circle;
    case Gesture::kLeft: return left;
    case Gesture::kRight: return right;
    case Gesture::kFollow: return follow;
    case Gesture::kNone: return none;
  }
  Fail("person: no motion for gesture {}", static_cast<int>(g));
}

}  // namespace

PersonAnimator::PersonAnimator(const ParticipantStyle& style, const PersonConfig& config,
                               Gesture gesture, Distractor distractor, const Pose2& X_WH,
                               const FollowPath& follow, uint64_t seed)
    : style_(style),
      config_(config),
      dims_(DimsFor(style)),
      gesture_(gesture),
      distractor_(distractor),
      X_WH_(X_WH),
      follow_(follow) {
  Require(style.duration > 0.5, "participant duration must be > 0.5 s, got {}", style.duration);
  Require(style.speed > 0, "participant speed must be > 0, got {}", style.speed);
  Require(style.walk_speed > 0, "participant walk_speed must be > 0, got {}", style.walk_speed);
  rise_ = 0.6 / style.speed;
  return_ = 0.6 / style.speed;
  hold_ = MotionFor(gesture).Hold(style, rise_, return_);
  Rng rng = Rng::Stream(seed, "sim.person.idle");
  for (double& p : idle_phase_) p = style.idle_phase + rng.Uniform(0, 2 * kPi);
}

double PersonAnimator::turn_time() const {
  double delta = follow_.walk_yaw - follow_.start_yaw;
  delta = delta - 2 * kPi * std::floor(delta / (2 * kPi));
  return delta / (config_.turn_rate_deg * kPi / 180.0 * style_.speed);
}

double PersonAnimator::walk_time() const { return follow_.length() / style_.walk_speed; }

void PersonAnimator::Idle(double t, PersonPose* p) const {
  const double a = config_.idle_amplitude;
  const double w = 2 * kPi;
  p->lean_roll = a * 0.018 * std::sin(w * t / 5.0 + idle_phase_[0]);
  p->lean_pitch = a * 0.012 * std::sin(w * t / 6.5 + idle_phase_[1]);
  p->torso_yaw = a * 0.03 * std::sin(w * t / 8.0 + idle_phase_[2]);
  p->head_yaw = a * 0.10 * std::sin(w * t / 7.0 + idle_phase_[3]);
  p->head_pitch = 0.05;
  for (int i = 0; i < 2; ++i) {
    const double ph = idle_phase_[i] + i * 1.3;
    p->arms[i].abduction = 0.12 + a * 0.03 * std::sin(w * t / 4.0 + ph);
    p->arms[i].flexion = 0.04 + a * 0.04 * std::sin(w * t / 5.5 + ph);
    p->arms[i].rotation = 0.0;
    p->arms[i].elbow = 0.20 + a * 0.05 * std::sin(w * t / 4.5 + ph);
    p->legs[i].flexion = 0.0;
    p->legs[i].abduction = 0.04;
    p->legs[i].knee = 0.02;
  }
  p->bob = 0.0;
}

void PersonAnimator::Walk(double tw, PersonPose* p) const {
  // turn in place over the left shoulder (counter-clockwise), then walk the arc
  const double t_turn = turn_time();
  double step_rate, stride;
  if (tw < t_turn) {
    const double u = SmoothStep(tw / t_turn);
    double delta = follow_.walk_yaw - follow_.start_yaw;
    delta = delta - 2 * kPi * std::floor(delta / (2 * kPi));
    p->root = Pose2(follow_.start, WrapAngle(follow_.start_yaw + u * delta));
    step_rate = 1.6;
    stride = 0.15;
  } else {
    const double s = style_.walk_speed * (tw - t_turn);
    p->root = follow_.At(s);
    if (s >= follow_.length()) return;
    step_rate = 1.8 * std::sqrt(style_.walk_speed);
    stride = 0.45;
  }
  ApplyGait(2 * kPi * step_rate * tw * 0.5, stride, p);
}

void ApplyGait(double ph, double stride, PersonPose* p) {
  // legs swing in antiphase, arms opposite to the legs, pelvis bobs twice per cycle
  const double sw = std::sin(ph);
  p->legs[0].flexion = stride * sw;
  p->legs[1].flexion = -stride * sw;
  p->legs[0].knee = 0.05 + 0.5 * stride * std::max(0.0, std::cos(ph));
  p->legs[1].knee = 0.05 + 0.5 * stride * std::max(0.0, -std::cos(ph));
  p->arms[0].flexion = -0.6 * stride * sw;
  p->arms[1].flexion = 0.6 * stride * sw;
  p->bob = -0.015 * std::abs(sw);
  p->lean_pitch = 0.05;
}

void PersonAnimator::Evaluate(double t, PersonPose* pose, GesturePhase* phase) const {
  if (const BvhMotion* clip = this->clip()) {
    *pose = clip->At(t, dims_, X_WH_, clip_loop_);
    if (phase) *phase = GesturePhase::kNotStarted;
    return;
  }
  PersonPose& p = *pose;
  p.root = X_WH_;
  Idle(t, &p);
  GesturePhase ph = GesturePhase::kNotStarted;
  const bool active = gesture_ != Gesture::kNone || distractor_ != Distractor::kNone;
  if (!active || onset_ < 0 || t < onset_) {
    if (phase) *phase = ph;
    return;
  }
  // envelope of the gesture: smooth rise, hold, smooth return
  const double tg = t - onset_;
  double e;
  if (tg < rise_) {
    ph = GesturePhase::kRising;
    e = SmoothStep(tg / rise_);
  } else if (tg < rise_ + hold_) {
    ph = GesturePhase::kHold;
    e = 1.0;
  } else if (tg < rise_ + hold_ + return_) {
    ph = GesturePhase::kReturn;
    e = 1.0 - SmoothStep((tg - rise_ - hold_) / return_);
  } else {
    ph = GesturePhase::kDone;
    e = 0.0;
  }
  // a small tremor while holding, so a held pose is not a still image
  const Blend blend{e, tg, 0.02 * std::sin(2 * kPi * 1.3 * tg + idle_phase_[0]), style_.reach};
  MotionFor(gesture_).Pose(*this, blend, &p, &ph);
  if (phase) *phase = ph;
}

}  // namespace g2p::sim
