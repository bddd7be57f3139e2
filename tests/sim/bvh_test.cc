// The BVH reader and the retargeting onto the person's skeleton (clips in tests/sim/data, made by
// tests/sim/data/make_bvh.py).
#include "g2p/sim/bvh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p::sim {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

std::string Data(const std::string& name) { return std::string(G2P_SOURCE_DIR) + "/tests/sim/data/" + name; }

std::string ErrorOf(const std::string& text) {
  try {
    ParseBvh(text, "clip.bvh");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const char* kTiny = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Arm
  {
    OFFSET 10 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 10 0 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 90 0 0 0 0 30 0 40
1 90 0 0 0 0 0 0 0
)";

TEST(Bvh, ParsesTheHierarchyAndMotion) {
  const BvhClip c = ParseBvh(kTiny, "tiny.bvh");
  ASSERT_EQ(c.joints.size(), 3u);  // Hips, Arm, Arm/End Site
  EXPECT_EQ(c.joints[1].name, "Arm");
  EXPECT_EQ(c.joints[1].parent, 0);
  EXPECT_EQ(c.joints[2].name, "Arm/End Site");
  EXPECT_EQ(c.channel_count, 9);
  EXPECT_EQ(c.joints[1].first_channel, 6);
  EXPECT_DOUBLE_EQ(c.frame_time, 0.5);
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.Find("arm"), 1);  // case-insensitive
  EXPECT_EQ(c.Find("Leg"), -1);
}

TEST(Bvh, RotationOrdersAreAppliedAsListed) {
  // the arm's channels are Z X Y: its rotation is Rz(30) * Rx(0) * Ry(40), applied to the End
  // Site's offset; positions come out z up (x_H = z, y_H = x, z_H = y of the file)
  const BvhClip c = ParseBvh(kTiny, "tiny.bvh");
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  const Eigen::Vector3d tip_file = Eigen::Vector3d(0, 90, 0) + Eigen::Vector3d(10, 0, 0) +
                                   R * Eigen::Vector3d(10, 0, 0);
  const auto p = c.Positions(0);
  EXPECT_TRUE(p[2].isApprox(Eigen::Vector3d(tip_file.z(), tip_file.x(), tip_file.y()), 1e-9))
      << p[2].transpose();
  // the same angles in the order Y X Z give another point
  std::string yxz = kTiny;
  for (size_t at = yxz.find("Zrotation Xrotation Yrotation", yxz.find("JOINT"));
       at != std::string::npos; at = std::string::npos)
    yxz.replace(at, 29, "Yrotation Xrotation Zrotation");
  const BvhClip d = ParseBvh(yxz, "yxz.bvh");
  // now the values 30, 0, 40 mean Ry(30) * Rx(0) * Rz(40)
  const Eigen::Matrix3d R2 = (Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitZ()))
                                 .toRotationMatrix();
  const Eigen::Vector3d tip2 = Eigen::Vector3d(10, 90, 0) + R2 * Eigen::Vector3d(10, 0, 0);
  EXPECT_TRUE(d.Positions(0)[2].isApprox(Eigen::Vector3d(tip2.z(), tip2.x(), tip2.y()), 1e-9));
  EXPECT_FALSE(d.Positions(0)[2].isApprox(p[2], 1e-3));
  // the root's position channels move everything
  EXPECT_NEAR(c.Positions(1)[0].y(), 1.0, 1e-12);  // Xposition 1 -> y_H
}

TEST(Bvh, ErrorsNameTheLine) {
  std::string s = kTiny;
  // a missing brace (line 3)
  EXPECT_NE(ErrorOf(std::string(s).replace(s.find("{"), 1, "(")).find("clip.bvh:3: expected '{'"),
            std::string::npos);
  // a wrong channel count on the joint (line 8)
  const std::string seven = std::string(s).replace(s.find("CHANNELS 3"), 10, "CHANNELS 7");
  EXPECT_NE(ErrorOf(seven).find("clip.bvh:9: joint 'Arm' has 7 channels"), std::string::npos)
      << ErrorOf(seven);
  // an unknown channel
  const std::string w = std::string(s).replace(s.find("Xrotation Yrotation\n    End"), 9, "Wrotation");
  EXPECT_NE(ErrorOf(w).find("clip.bvh:9: unknown channel 'Wrotation'"), std::string::npos) << ErrorOf(w);
  // a frame with too few values (line 19)
  const std::string few = std::string(s).replace(s.find("0 0 30 0 40"), 11, "0 0 30 0");
  EXPECT_NE(ErrorOf(few).find("clip.bvh:19: frame 1 has 8 values, the hierarchy has 9 channels"),
            std::string::npos) << ErrorOf(few);
  // truncated MOTION: Frames: 2 but one frame
  const std::string cut = s.substr(0, s.find("1 90 0"));
  EXPECT_NE(ErrorOf(cut).find("truncated MOTION: Frames: 2 but the file ends after 1 frames"),
            std::string::npos) << ErrorOf(cut);
  // a value that is not a number, and one that is not finite
  EXPECT_NE(ErrorOf(std::string(s).replace(s.find("0 0 30"), 1, "x")).find("clip.bvh:19: frame 1: 'x'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(s).replace(s.find("Frame Time: 0.5"), 15, "Frame Time: 0")).find(
                "clip.bvh:18: Frame Time must be in (0, 10) s"),
            std::string::npos);
  EXPECT_NE(ErrorOf("HIERARCHY\nJOINT x").find("clip.bvh:2: expected 'ROOT'"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("expected 'HIERARCHY'"), std::string::npos);
  EXPECT_THROW(ReadBvh(Data("no_such_clip.bvh")), Error);
}

TEST(Bvh, TPoseRetargetsToArmsOutLegsStraight) {
  for (const char* file : {"tpose.bvh", "tpose_m_xyz.bvh"}) {  // cm / ZXY and m / XYZ, other names
    const BvhMotion m = Retarget(ReadBvh(Data(file)));
    ASSERT_EQ(m.poses.size(), 1u) << file;
    EXPECT_NEAR(m.leg_length_m, 0.88, 1e-9) << file;  // units detected: 45 + 43 cm
    const PersonPose& p = m.poses[0];
    for (int s = 0; s < 2; ++s) {
      EXPECT_NEAR(p.arms[s].abduction, kPi / 2, 1e-9) << file << " arm " << s;
      EXPECT_NEAR(p.arms[s].flexion, 0, 1e-9);
      EXPECT_NEAR(p.arms[s].elbow, 0, 1e-6);
      EXPECT_NEAR(p.legs[s].flexion, 0, 1e-9);
      EXPECT_NEAR(p.legs[s].abduction, 0, 1e-9);
      EXPECT_NEAR(p.legs[s].knee, 0, 1e-6);
    }
    EXPECT_NEAR(p.lean_roll, 0, 1e-9);
    EXPECT_NEAR(p.lean_pitch, 0, 1e-9);
    EXPECT_NEAR(p.root.theta, 0, 1e-12);  // facing +Z of the file = +x of the body
    EXPECT_NEAR(p.bob, 0.93, 1e-9);       // the pelvis height of the clip, m
  }
}

TEST(Bvh, KnownJointAnglesComeBack) {
  const BvhMotion m = Retarget(ReadBvh(Data("raise_arm.bvh")));
  ASSERT_EQ(m.poses.size(), 5u);
  const auto& right = [&](int f) { return m.poses[size_t(f)].arms[1]; };
  EXPECT_NEAR(right(1).abduction, 135 * kDeg, 1e-9);  // raised 45 degrees above horizontal
  EXPECT_NEAR(right(2).abduction, 180 * kDeg, 1e-9);  // straight up
  EXPECT_NEAR(right(2).flexion, 0, 1e-9);
  EXPECT_NEAR(right(3).abduction, 90 * kDeg, 1e-9);   // out to the side ...
  EXPECT_NEAR(right(3).elbow, 90 * kDeg, 1e-9);       // ... the forearm folded forward
  EXPECT_NEAR(right(3).rotation, 0, 1e-9);
  const PersonPose::Leg& hip = m.poses[4].legs[0];
  EXPECT_NEAR(hip.flexion, 30 * kDeg, 1e-9);
  EXPECT_NEAR(hip.knee, 40 * kDeg, 1e-9);
  EXPECT_NEAR(m.poses[4].legs[1].flexion, 0, 1e-9);  // the other leg untouched
  EXPECT_NEAR(m.poses[0].arms[1].abduction, 90 * kDeg, 1e-9);
}

TEST(Bvh, RetargetedPoseReproducesTheClipsDirections) {
  // forward kinematics of the retargeted pose points every limb where the clip's does
  const BvhClip clip = ReadBvh(Data("walk.bvh"));
  const BvhMotion m = Retarget(clip);
  ParticipantStyle style;
  const BodyDims dims = DimsFor(style);
  for (int f : {0, 7, 15, 22, 40}) {
    const auto p = clip.Positions(f);
    SkeletonState sk;
    const PersonPose pose = m.At(f * clip.frame_time, dims, Pose2(), false);
    ForwardKinematics(dims, pose, &sk);
    auto dir = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return Eigen::Vector3d((b - a).normalized()); };
    const int la = clip.Find("LeftArm"), lf = clip.Find("LeftForeArm"), lh = clip.Find("LeftHand");
    const int rt = clip.Find("RightUpLeg"), rk = clip.Find("RightLeg"), ra = clip.Find("RightFoot");
    EXPECT_GT(dir(p[size_t(la)], p[size_t(lf)]).dot(dir(sk.keypoints[kLeftShoulder], sk.keypoints[kLeftElbow])), 0.999) << f;
    EXPECT_GT(dir(p[size_t(lf)], p[size_t(lh)]).dot(dir(sk.keypoints[kLeftElbow], sk.keypoints[kLeftHand])), 0.999) << f;
    EXPECT_GT(dir(p[size_t(rt)], p[size_t(rk)]).dot(dir(sk.keypoints[kRightHip], sk.keypoints[kRightKnee])), 0.999) << f;
    EXPECT_GT(dir(p[size_t(rk)], p[size_t(ra)]).dot(dir(sk.keypoints[kRightKnee], sk.keypoints[kRightFoot])), 0.999) << f;
  }
}

TEST(Bvh, TheWalkIsResampledAndScaledToTheParticipant) {
  const BvhMotion m = Retarget(ReadBvh(Data("walk.bvh")));
  EXPECT_NEAR(m.duration(), 2.0, 1e-5);  // 60 frames of 0.0333333 s
  ParticipantStyle tall, small;
  tall.height = 1.95;
  small.height = 1.55;
  const BodyDims dt = DimsFor(tall), ds = DimsFor(small);
  const Pose2 X_WH(1.0, 2.0, kPi / 2);  // the person faces +y of the world
  // 1.2 m/s along the clip's heading: 1.2 m after 1 s for a body of the clip's leg length
  const PersonPose a = m.At(1.0, dt, X_WH, false), b = m.At(1.0, ds, X_WH, false);
  const double k_tall = (dt.thigh + dt.shin) / m.leg_length_m, k_small = (ds.thigh + ds.shin) / m.leg_length_m;
  EXPECT_NEAR(a.root.y - 2.0, 1.2 * k_tall, 1e-5);
  EXPECT_NEAR(a.root.x, 1.0, 1e-6);
  EXPECT_NEAR(b.root.y - 2.0, 1.2 * k_small, 1e-5);
  EXPECT_NEAR(a.root.theta, kPi / 2, 1e-9);
  // between two frames the angles are interpolated: half way between frame 0 and 1
  const PersonPose h = m.At(0.5 * m.frame_time, dt, Pose2(), false);
  EXPECT_NEAR(h.legs[0].flexion, 0.5 * (m.poses[0].legs[0].flexion + m.poses[1].legs[0].flexion), 1e-12);
  // looping wraps around, holding stays at the end
  EXPECT_NEAR(m.At(m.duration() + 0.5, dt, Pose2(), true).legs[0].flexion,
              m.At(0.5, dt, Pose2(), true).legs[0].flexion, 1e-9);
  EXPECT_NEAR(m.At(9.0, dt, Pose2(), false).root.x, m.At(2.0, dt, Pose2(), false).root.x, 1e-12);
  // the legs swing +-25 degrees in antiphase
  double max_flex = 0;
  for (double t = 0; t < 2; t += 0.01) max_flex = std::max(max_flex, m.At(t, dt, Pose2(), false).legs[0].flexion);
  EXPECT_NEAR(max_flex, 25 * kDeg, 0.01);
  EXPECT_NEAR(m.At(0.25, dt, Pose2(), false).legs[0].flexion, -m.At(0.25, dt, Pose2(), false).legs[1].flexion, 1e-6);
}

TEST(Bvh, AMissingLimbIsNamed) {
  try {
    Retarget(ParseBvh(kTiny, "tiny.bvh"));
    FAIL() << "retargeted a clip without limbs";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tiny.bvh: no joint for the neck (tried Neck"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ParseBvhUnits("cm"), BvhUnits::kCentimetres);
  EXPECT_THROW(ParseBvhUnits("inch"), Error);
}

}  // namespace
}  // namespace g2p::sim
