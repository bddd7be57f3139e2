#pragma once
/// Motion capture for the simulated person: BVH files (Biovision hierarchy, the format most public
/// mocap is published in) read and retargeted onto the person's skeleton (sim/person.h).
///
///   BvhClip clip = ReadBvh("walk.bvh");          // HIERARCHY + MOTION, errors name the line
///   BvhMotion motion = Retarget(clip);            // joint angles per frame, units detected
///   PersonPose pose = motion.At(t, dims, X_WH, /*loop=*/true);
///
/// Conventions of the files: Y up (as BVH exporters write it; the character may face any
/// direction: its heading is read from the hips); each joint's rotation is the product of its
/// rotation channels in the order listed (e.g. `Zrotation Xrotation Yrotation` is Rz * Rx * Ry,
/// degrees); a joint's position is its parent's plus the parent's rotation times its OFFSET; the
/// root adds its position channels. Units are centimetres or metres (detected from the leg
/// length unless given).
///
/// Retargeting reads directions, not lengths: the heading from the hip line, the root's track on
/// the floor, the pelvis height, the torso's lean (roll, pitch) and twist, and per limb the
/// shoulder (abduction, flexion, rotation) and elbow, the hip (flexion, abduction) and knee angles
/// of PersonPose, inverted from ForwardKinematics exactly. The root track and the pelvis height are
/// scaled by the participant's leg length over the clip's, so a clip fits any height.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "g2p/sim/person.h"

namespace g2p::sim {

enum class BvhUnits { kAuto, kCentimetres, kMetres };
/// "auto" | "cm" | "m"; throws g2p::Error otherwise.
BvhUnits ParseBvhUnits(std::string_view name);

struct BvhJoint {
  std::string name;                // "End Site" joints are named "<parent>/End Site"
  int parent = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // file units and axes
  std::vector<int> channels;       // 0..5: X/Y/Z position, X/Y/Z rotation, in the file's order
  int first_channel = 0;           // index of channels[0] in a frame's values
  int line = 0;                    // where the joint was declared
};

struct BvhClip {
  std::string source;              // file name (for messages)
  std::vector<BvhJoint> joints;    // parents before their children
  int channel_count = 0;
  double frame_time = 0.0;         // s
  std::vector<std::vector<double>> frames;  // frames x channel_count
  /// Index of the first joint with this name (case-insensitive), -1 when none.
  int Find(std::string_view name) const;
  /// Every joint's position at `frame` in the file's units, mapped to z up (x_H = z, y_H = x,
  /// z_H = y of the file).
  std::vector<Eigen::Vector3d> Positions(int frame) const;
};

/// Parses BVH text. Throws g2p::Error "<source>:<line>: ..." on a malformed hierarchy (a missing
/// brace, OFFSET or CHANNELS, an unknown channel, a channel count other than 3 or 6 on a joint, 6
/// on a non-root), a MOTION section whose frame count, frame time or values do not match (too few
/// values on a line, too few frames: truncated), or a non-finite number.
BvhClip ParseBvh(std::string_view text, const std::string& source);
/// ParseBvh of a file (g2p::Error naming it when it cannot be read).
BvhClip ReadBvh(const std::string& path);

/// A clip as PersonPose angles per frame.
struct BvhMotion {
  std::string source;
  double frame_time = 0.1;
  /// Per frame: roots relative to the first frame's (x along its heading, on the floor), `bob` as
  /// the pelvis height in metres of the clip (not yet relative), the joint angles.
  std::vector<PersonPose> poses;
  double leg_length_m = 0.9;       // the clip's thigh + shin, m
  double duration() const { return frame_time * double(poses.empty() ? 0 : poses.size() - 1); }
  /// The pose at t s (frames interpolated linearly, angles along the short way; past the end it
  /// loops, or holds the last frame), its root composed onto X_WH, the root track and the pelvis
  /// height scaled to `dims` (bob relative to dims.hip_height).
  PersonPose At(double t, const BodyDims& dims, const Pose2& X_WH, bool loop) const;
};

/// Retargets a clip (see the file comment). Throws g2p::Error naming the joint it needs and the
/// names it tried when the hierarchy lacks one (hips, neck, shoulders/upper arms, forearms,
/// hands, thighs, shins, feet).
BvhMotion Retarget(const BvhClip& clip, BvhUnits units = BvhUnits::kAuto);

}  // namespace g2p::sim
