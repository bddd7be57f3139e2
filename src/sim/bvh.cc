#include "g2p/sim/bvh.h"

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p::sim {
namespace {
using Eigen::Matrix3d;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

bool SameName(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

// whitespace-separated words with their line numbers
struct Token {
  std::string_view text;
  int line = 0;
};

class Tokens {
 public:
  Tokens(std::string_view text, std::string source) : source_(std::move(source)) {
    int line = 1;
    size_t i = 0;
    while (i < text.size()) {
      const char c = text[i];
      if (c == '\n') ++line;
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
        continue;
      }
      size_t j = i;
      while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
      tokens_.push_back({text.substr(i, j - i), line});
      i = j;
    }
    last_line_ = line;
  }
  bool done() const { return at_ >= tokens_.size(); }
  int line() const { return done() ? last_line_ : tokens_[at_].line; }
  const Token& Peek() const {
    if (done()) Fail("{}:{}: unexpected end of file", source_, last_line_);
    return tokens_[at_];
  }
  Token Next() {
    const Token t = Peek();
    ++at_;
    return t;
  }
  void Expect(std::string_view word) {
    const Token t = done() ? Token{"end of file", last_line_} : Next();
    if (!SameName(t.text, word))
      Fail("{}:{}: expected '{}', found '{}'", source_, t.line, word, t.text);
  }
  double Number(std::string_view what) {
    const Token t = done() ? Token{"end of file", last_line_} : Next();
    double v = 0;
    const auto [end, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
    if (ec != std::errc() || end != t.text.data() + t.text.size())
      Fail("{}:{}: {}: '{}' is not a number", source_, t.line, what, t.text);
    if (!std::isfinite(v)) Fail("{}:{}: {}: {} is not finite", source_, t.line, what, t.text);
    return v;
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<Token> tokens_;
  size_t at_ = 0;
  int last_line_ = 1;
};

int ChannelIndex(std::string_view name) {
  static constexpr std::string_view kNames[6] = {"Xposition", "Yposition", "Zposition",
                                                 "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i)
    if (SameName(name, kNames[i])) return i;
  return -1;
}

// ROOT/JOINT name { OFFSET x y z CHANNELS n ... (JOINT ... | End Site { OFFSET ... })* }
void ParseJoint(Tokens& tok, int parent, bool root, BvhClip* clip) {
  BvhJoint j;
  j.parent = parent;
  j.line = tok.line();
  j.name = std::string(tok.Next().text);
  tok.Expect("{");
  tok.Expect("OFFSET");
  for (int a = 0; a < 3; ++a) j.offset[a] = tok.Number("OFFSET of " + j.name);
  tok.Expect("CHANNELS");
  const int line = tok.line();
  const double n = tok.Number("CHANNELS count of " + j.name);
  if (!(root ? (n == 6 || n == 3) : (n == 3 || n == 6 || n == 0)) || n != std::floor(n))
    Fail("{}:{}: joint '{}' has {} channels (the root has 6 or 3, a joint 3, or 6 with position)",
         tok.source(), line, j.name, n);
  for (int c = 0; c < int(n); ++c) {
    const Token t = tok.Next();
    const int idx = ChannelIndex(t.text);
    if (idx < 0)
      Fail("{}:{}: unknown channel '{}' of joint '{}' (X/Y/Z position or rotation)", tok.source(),
           t.line, t.text, j.name);
    j.channels.push_back(idx);
  }
  j.first_channel = clip->channel_count;
  clip->channel_count += int(n);
  const int self = int(clip->joints.size());
  clip->joints.push_back(j);
  while (true) {
    const Token t = tok.Peek();
    if (t.text == "}") {
      tok.Next();
      return;
    }
    if (SameName(t.text, "JOINT")) {
      tok.Next();
      ParseJoint(tok, self, false, clip);
    } else if (SameName(t.text, "End")) {
      tok.Next();
      tok.Expect("Site");
      BvhJoint end;
      end.parent = self;
      end.line = t.line;
      end.name = clip->joints[size_t(self)].name + "/End Site";
      end.first_channel = clip->channel_count;
      tok.Expect("{");
      tok.Expect("OFFSET");
      for (int a = 0; a < 3; ++a) end.offset[a] = tok.Number("OFFSET of an End Site");
      tok.Expect("}");
      clip->joints.push_back(end);
    } else {
      Fail("{}:{}: expected JOINT, End Site or '}}' in joint '{}', found '{}'", tok.source(),
           t.line, clip->joints[size_t(self)].name, t.text);
    }
  }
}

void ParseMotion(Tokens& tok, BvhClip* clip) {
  tok.Expect("MOTION");
  tok.Expect("Frames:");
  const int frames_line = tok.line();
  const double frames = tok.Number("Frames");
  if (frames < 1 || frames != std::floor(frames) || frames > 1e7)
    Fail("{}:{}: Frames must be a whole number >= 1, got {}", tok.source(), frames_line, frames);
  tok.Expect("Frame");
  tok.Expect("Time:");
  const int time_line = tok.line();
  clip->frame_time = tok.Number("Frame Time");
  if (!(clip->frame_time > 0 && clip->frame_time < 10))
    Fail("{}:{}: Frame Time must be in (0, 10) s, got {}", tok.source(), time_line,
         clip->frame_time);
  clip->frames.reserve(size_t(frames));
  for (int f = 0; f < int(frames); ++f) {
    if (tok.done())
      Fail("{}:{}: truncated MOTION: Frames: {} but the file ends after {} frames", tok.source(),
           tok.line(), int(frames), f);
    const int line = tok.line();
    std::vector<double> values;
    values.reserve(size_t(clip->channel_count));
    for (int c = 0; c < clip->channel_count; ++c) {
      if (tok.done() || tok.Peek().line != line)
        Fail("{}:{}: frame {} has {} values, the hierarchy has {} channels", tok.source(), line,
             f + 1, c, clip->channel_count);
      values.push_back(tok.Number(fmt::format("frame {}", f + 1)));
    }
    if (!tok.done() && tok.Peek().line == line)
      Fail("{}:{}: frame {} has more than the hierarchy's {} values", tok.source(), line, f + 1,
           clip->channel_count);
    clip->frames.push_back(std::move(values));
  }
  if (!tok.done())
    Fail("{}:{}: more data after the {} frames Frames: announced", tok.source(), tok.line(),
         int(frames));
}

Matrix3d Axis(int axis, double deg) {
  const double r = deg * kPi / 180.0;
  return Eigen::AngleAxisd(r, axis == 0   ? Vector3d::UnitX()
                              : axis == 1 ? Vector3d::UnitY()
                                          : Vector3d::UnitZ())
      .toRotationMatrix();
}

}  // namespace

BvhUnits ParseBvhUnits(std::string_view name) {
  if (name == "auto") return BvhUnits::kAuto;
  if (name == "cm") return BvhUnits::kCentimetres;
  if (name == "m") return BvhUnits::kMetres;
  Fail("unknown BVH units '{}' (auto, cm or m)", name);
}

BvhClip ParseBvh(std::string_view text, const std::string& source) {
  Tokens tok(text, source);
  BvhClip clip;
  clip.source = source;
  tok.Expect("HIERARCHY");
  tok.Expect("ROOT");
  ParseJoint(tok, -1, true, &clip);
  ParseMotion(tok, &clip);
  return clip;
}

BvhClip ReadBvh(const std::string& path) { return ParseBvh(ReadFile(path), path); }

int BvhClip::Find(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (SameName(joints[i].name, name)) return int(i);
  return -1;
}

std::vector<Eigen::Vector3d> BvhClip::Positions(int frame) const {
  Require(frame >= 0 && size_t(frame) < frames.size(), "{}: no frame {}", source, frame);
  const std::vector<double>& v = frames[size_t(frame)];
  std::vector<Matrix3d> R(joints.size());
  std::vector<Vector3d> p(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    const BvhJoint& J = joints[j];
    Vector3d translation = J.offset;
    Matrix3d local = Matrix3d::Identity();
    for (size_t c = 0; c < J.channels.size(); ++c) {
      const double value = v[size_t(J.first_channel) + c];
      const int ch = J.channels[c];
      if (ch < 3)
        translation[ch] += value;
      else
        local = local * Axis(ch - 3, value);
    }
    if (J.parent < 0) {
      p[j] = translation;
      R[j] = local;
    } else {
      p[j] = p[size_t(J.parent)] + R[size_t(J.parent)] * translation;
      R[j] = R[size_t(J.parent)] * local;
    }
  }
  for (Vector3d& q : p) q = Vector3d(q.z(), q.x(), q.y());  // y up -> z up
  return p;
}

// ---------------------------------------------------------------------------------------------
// retargeting

namespace {

struct Limbs {
  int hips, neck, head;
  std::array<int, 2> shoulder, elbow, wrist, hip, knee, ankle;  // [0] left, [1] right
};

int FindAny(const BvhClip& clip, const std::vector<std::string>& names, const std::string& what) {
  for (const auto& n : names)
    if (const int j = clip.Find(n); j >= 0) return j;
  std::string tried;
  for (const auto& n : names) tried += (tried.empty() ? "" : ", ") + n;
  Fail("{}: no joint for the {} (tried {})", clip.source, what, tried);
}

Limbs FindLimbs(const BvhClip& clip) {
  Limbs L{};
  L.hips = FindAny(clip, {"Hips", "Hip", "Pelvis", "Root"}, "hips");
  L.neck = FindAny(clip, {"Neck", "Neck1", "Chest2", "UpperChest"}, "neck");
  L.head = FindAny(clip, {"Head"}, "head");
  for (int i = 0; i < 2; ++i) {
    const std::string s = i == 0 ? "Left" : "Right", c = i == 0 ? "L" : "R",
                      l = i == 0 ? "l_" : "r_", side = i == 0 ? "left " : "right ";
    L.shoulder[i] = FindAny(clip, {s + "Arm", s + "UpArm", s + "UpperArm", l + "upperarm", c + "UpperArm"},
                            side + "upper arm");
    L.elbow[i] = FindAny(clip, {s + "ForeArm", s + "LowArm", s + "LowerArm", l + "forearm", c + "Forearm"},
                         side + "forearm");
    L.wrist[i] = FindAny(clip, {s + "Hand", s + "Wrist", l + "hand", c + "Hand"}, side + "hand");
    L.hip[i] = FindAny(clip, {s + "UpLeg", s + "Thigh", s + "UpperLeg", l + "thigh", c + "Thigh"},
                       side + "thigh");
    L.knee[i] = FindAny(clip, {s + "Leg", s + "LowLeg", s + "Shin", s + "LowerLeg", l + "calf", c + "Shin"},
                        side + "shin");
    L.ankle[i] = FindAny(clip, {s + "Foot", s + "Ankle", l + "foot", c + "Foot"}, side + "foot");
  }
  return L;
}

// the arm's angles from its directions in the torso frame (ForwardKinematics inverted):
// upper arm u = (sin f cos a, side sin a, -cos f cos a), forearm in the upper arm's frame
// (cos r sin e, -side sin r sin e, -cos e); the solution with |flexion| <= pi/2
PersonPose::Arm ArmAngles(const Vector3d& u, const Vector3d& w, double side) {
  PersonPose::Arm arm;
  const double ca = (u.z() > 0 ? -1.0 : 1.0) * std::hypot(u.x(), u.z());
  arm.abduction = std::atan2(side * u.y(), ca);
  if (arm.abduction < -kPi / 2) arm.abduction += 2 * kPi;  // in (-pi/2, 3pi/2]: up is +pi
  arm.flexion = std::abs(ca) < 1e-9 ? 0.0 : std::atan2(u.x() / ca, -u.z() / ca);
  arm.elbow = std::acos(std::clamp(u.dot(w), -1.0, 1.0));
  const Matrix3d R0 = Eigen::AngleAxisd(-arm.flexion, Vector3d::UnitY()).toRotationMatrix() *
                      Eigen::AngleAxisd(side * arm.abduction, Vector3d::UnitX()).toRotationMatrix();
  const Vector3d wl = R0.transpose() * w;
  arm.rotation = std::sin(arm.elbow) < 1e-3 ? 0.0 : std::atan2(-side * wl.y(), wl.x());
  return arm;
}

// thigh u = (sin f cos a, side sin a, -cos f cos a); the knee folds the shin back
PersonPose::Leg LegAngles(const Vector3d& u, const Vector3d& w, double side) {
  PersonPose::Leg leg;
  leg.abduction = std::asin(std::clamp(side * u.y(), -1.0, 1.0));
  leg.flexion = std::atan2(u.x(), -u.z());
  leg.knee = std::acos(std::clamp(u.dot(w), -1.0, 1.0));
  return leg;
}

double WrapPi(double a) { return std::remainder(a, 2 * kPi); }

PersonPose FramePose(const std::vector<Vector3d>& p, const Limbs& L, double scale) {
  PersonPose pose;
  const Vector3d hip_line = p[size_t(L.hip[0])] - p[size_t(L.hip[1])];
  const double yaw = std::atan2(hip_line.y(), hip_line.x()) - kPi / 2;
  const Vector3d hips = p[size_t(L.hips)] * scale;
  pose.root = Pose2(hips.x(), hips.y(), yaw);
  pose.bob = hips.z();  // the pelvis height, made relative in At()
  const Matrix3d R_H = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  auto body = [&](int a, int b) { return Vector3d(R_H.transpose() * (p[size_t(b)] - p[size_t(a)]).normalized()); };
  // torso: t = Rx(-roll) Ry(pitch) e_z = (sin p, sin roll cos p, cos roll cos p)
  const Vector3d t = body(L.hips, L.neck);
  pose.lean_pitch = std::asin(std::clamp(t.x(), -1.0, 1.0));
  pose.lean_roll = std::atan2(t.y(), t.z());
  const Matrix3d R_lean = Eigen::AngleAxisd(-pose.lean_roll, Vector3d::UnitX()).toRotationMatrix() *
                          Eigen::AngleAxisd(pose.lean_pitch, Vector3d::UnitY()).toRotationMatrix();
  const Vector3d shoulders = R_lean.transpose() * body(L.shoulder[1], L.shoulder[0]);
  pose.torso_yaw = std::atan2(-shoulders.x(), shoulders.y());
  const Matrix3d R_torso = R_lean * Eigen::AngleAxisd(pose.torso_yaw, Vector3d::UnitZ()).toRotationMatrix();
  const Vector3d head = R_torso.transpose() * body(L.neck, L.head);
  pose.head_pitch = std::asin(std::clamp(head.x(), -1.0, 1.0));
  pose.head_yaw = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? 1.0 : -1.0;
    pose.arms[size_t(i)] = ArmAngles(R_torso.transpose() * body(L.shoulder[i], L.elbow[i]),
                                     R_torso.transpose() * body(L.elbow[i], L.wrist[i]), side);
    pose.legs[size_t(i)] =
        LegAngles(body(L.hip[i], L.knee[i]), body(L.knee[i], L.ankle[i]), side);
  }
  return pose;
}

}  // namespace

BvhMotion Retarget(const BvhClip& clip, BvhUnits units) {
  Require(!clip.frames.empty(), "{}: the clip has no frames", clip.source);
  const Limbs L = FindLimbs(clip);
  const std::vector<Vector3d> p0 = clip.Positions(0);
  double legs = 0;  // thigh + shin, both sides averaged, in file units
  for (int i = 0; i < 2; ++i)
    legs += 0.5 * ((p0[size_t(L.knee[i])] - p0[size_t(L.hip[i])]).norm() +
                   (p0[size_t(L.ankle[i])] - p0[size_t(L.knee[i])]).norm());
  Require(legs > 0, "{}: the legs have no length", clip.source);
  if (units == BvhUnits::kAuto) units = legs > 5.0 ? BvhUnits::kCentimetres : BvhUnits::kMetres;
  const double scale = units == BvhUnits::kCentimetres ? 0.01 : 1.0;
  BvhMotion m;
  m.source = clip.source;
  m.frame_time = clip.frame_time;
  m.leg_length_m = legs * scale;
  m.poses.reserve(clip.frames.size());
  for (size_t f = 0; f < clip.frames.size(); ++f)
    m.poses.push_back(FramePose(f == 0 ? p0 : clip.Positions(int(f)), L, scale));
  // roots relative to the first frame's, on the floor
  const Pose2 first = m.poses[0].root;
  for (PersonPose& q : m.poses) q.root = first.Inverse() * q.root;
  return m;
}

PersonPose BvhMotion::At(double t, const BodyDims& dims, const Pose2& X_WH, bool loop) const {
  Require(!poses.empty(), "{}: the clip has no frames", source);
  const double T = duration();
  double u = std::max(0.0, t);
  if (T <= 0) u = 0;
  else if (loop) u = std::fmod(u, T);
  else u = std::min(u, T);
  const double x = u / frame_time;
  const size_t i = std::min(poses.size() - 1, size_t(std::floor(x)));
  const size_t j = std::min(poses.size() - 1, i + 1);
  const double a = x - double(i);
  const PersonPose &P = poses[i], &Q = poses[j];
  auto mix = [a](double p, double q) { return p + a * (q - p); };
  auto mix_angle = [a](double p, double q) { return p + a * WrapPi(q - p); };
  PersonPose out;
  const double k = (dims.thigh + dims.shin) / leg_length_m;
  const Pose2 rel(k * mix(P.root.x, Q.root.x), k * mix(P.root.y, Q.root.y),
                  mix_angle(P.root.theta, Q.root.theta));
  out.root = X_WH * rel;
  out.bob = std::clamp(k * mix(P.bob, Q.bob) - dims.hip_height, -0.6, 0.3);
  out.lean_roll = mix_angle(P.lean_roll, Q.lean_roll);
  out.lean_pitch = mix_angle(P.lean_pitch, Q.lean_pitch);
  out.torso_yaw = mix_angle(P.torso_yaw, Q.torso_yaw);
  out.head_pitch = mix_angle(P.head_pitch, Q.head_pitch);
  out.head_yaw = mix_angle(P.head_yaw, Q.head_yaw);
  for (size_t s = 0; s < 2; ++s) {
    out.arms[s].abduction = mix_angle(P.arms[s].abduction, Q.arms[s].abduction);
    out.arms[s].flexion = mix_angle(P.arms[s].flexion, Q.arms[s].flexion);
    out.arms[s].rotation = mix_angle(P.arms[s].rotation, Q.arms[s].rotation);
    out.arms[s].elbow = mix(P.arms[s].elbow, Q.arms[s].elbow);
    out.legs[s].flexion = mix_angle(P.legs[s].flexion, Q.legs[s].flexion);
    out.legs[s].abduction = mix_angle(P.legs[s].abduction, Q.legs[s].abduction);
    out.legs[s].knee = mix(P.legs[s].knee, Q.legs[s].knee);
  }
  return out;
}

}  // namespace g2p::sim
