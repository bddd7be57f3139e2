#!/usr/bin/env python3
"""Writes the project's own BVH test clips (tests/sim/bvh_test.cc reads them):

  tpose.bvh         one frame, T-pose (arms out to the sides), centimetres, CMU-style names
  raise_arm.bvh     5 frames: the right arm raised by 0, 45 and 90 degrees, the right elbow bent
                    90 degrees forward, the left hip flexed 30 degrees with the knee bent 40
  walk.bvh          2 s walk cycle at 30 fps, 1.2 m/s along the character's facing (+Z)
  tpose_m_xyz.bvh   the T-pose in metres with XYZ rotation order and other joint names

Usage: make_bvh.py OUT_DIR. The files are committed; rerun only to change them.
"""
import math
import sys
from pathlib import Path

ZXY = "Zrotation Xrotation Yrotation"


def hierarchy(unit=1.0, order=ZXY, names=None):
    n = names or {}
    def nm(k):
        return n.get(k, k)
    def off(x, y, z):
        return f"OFFSET {x * unit:.6g} {y * unit:.6g} {z * unit:.6g}"
    lines = ["HIERARCHY", f"ROOT {nm('Hips')}", "{", f"  {off(0, 0, 0)}",
             f"  CHANNELS 6 Xposition Yposition Zposition {order}"]
    def joint(name, o, depth, children, end=None):
        pad = "  " * depth
        lines.extend([f"{pad}JOINT {nm(name)}", f"{pad}{{", f"{pad}  {off(*o)}",
                      f"{pad}  CHANNELS 3 {order}"])
        for c in children:
            c(depth + 1)
        if end:
            lines.extend([f"{pad}  End Site", f"{pad}  {{", f"{pad}    {off(*end)}", f"{pad}  }}"])
        lines.append(f"{pad}}}")
    def arm(side):
        s = 1 if side == "Left" else -1
        return lambda d: joint(f"{side}Arm", (18 * s, 40, 0), d, [
            lambda d2: joint(f"{side}ForeArm", (28 * s, 0, 0), d2, [
                lambda d3: joint(f"{side}Hand", (25 * s, 0, 0), d3, [], (8 * s, 0, 0))])])
    def leg(side):
        s = 1 if side == "Left" else -1
        return lambda d: joint(f"{side}UpLeg", (9 * s, 0, 0), d, [
            lambda d2: joint(f"{side}Leg", (0, -45, 0), d2, [
                lambda d3: joint(f"{side}Foot", (0, -43, 0), d3, [], (0, -5, 12))])])
    joint("Spine", (0, 10, 0), 1, [
        lambda d: joint("Neck", (0, 45, 0), d, [
            lambda d2: joint("Head", (0, 10, 0), d2, [], (0, 15, 0))]),
        arm("Left"), arm("Right")])
    leg("Left")(1)
    leg("Right")(1)
    lines.append("}")
    return lines


JOINTS = ["Spine", "Neck", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm",
          "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg",
          "RightLeg", "RightFoot"]


def frame(root=(0, 93, 0), root_rot=(0, 0, 0), rot=None, unit=1.0):
    """rot: joint -> (z, x, y) degrees in the ZXY order (or the order's own for other files)."""
    rot = rot or {}
    values = [root[0] * unit, root[1] * unit, root[2] * unit, *root_rot]
    for j in JOINTS:
        values.extend(rot.get(j, (0, 0, 0)))
    return " ".join(f"{v:.6g}" for v in values)


def write(path, lines, frames, frame_time):
    lines = lines + ["MOTION", f"Frames: {len(frames)}", f"Frame Time: {frame_time:.6g}"] + frames
    Path(path).write_text("\n".join(lines) + "\n")


def main(out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write(out / "tpose.bvh", hierarchy(), [frame()], 1 / 30)
    write(out / "raise_arm.bvh", hierarchy(), [
        frame(),
        frame(rot={"RightArm": (-45, 0, 0)}),
        frame(rot={"RightArm": (-90, 0, 0)}),
        frame(rot={"RightForeArm": (0, 0, 90)}),
        frame(rot={"LeftUpLeg": (0, -30, 0), "LeftLeg": (0, 40, 0)}),
    ], 0.1)
    walk = []
    fps, speed = 30, 120.0  # cm/s
    for i in range(61):
        t = i / fps
        ph = 2 * math.pi * t  # one stride per second
        swing = 25 * math.sin(ph)
        knee = 20 * max(0.0, math.sin(ph + math.pi / 2)) + 5
        knee2 = 20 * max(0.0, math.sin(ph - math.pi / 2)) + 5
        walk.append(frame(root=(0, 93 + 2 * math.cos(2 * ph), speed * t), rot={
            "LeftUpLeg": (0, -swing, 0), "LeftLeg": (0, knee, 0),
            "RightUpLeg": (0, swing, 0), "RightLeg": (0, knee2, 0),
            "LeftArm": (-75, swing * 0.6, 0), "RightArm": (75, -swing * 0.6, 0),
        }))
    write(out / "walk.bvh", hierarchy(), walk, 1 / fps)
    names = {"Hips": "pelvis", "LeftArm": "l_upperarm", "LeftForeArm": "l_forearm",
             "LeftHand": "l_hand", "RightArm": "r_upperarm", "RightForeArm": "r_forearm",
             "RightHand": "r_hand", "LeftUpLeg": "l_thigh", "LeftLeg": "l_calf",
             "LeftFoot": "l_foot", "RightUpLeg": "r_thigh", "RightLeg": "r_calf",
             "RightFoot": "r_foot"}
    write(out / "tpose_m_xyz.bvh", hierarchy(0.01, "Xrotation Yrotation Zrotation", names),
          [frame(unit=0.01)], 1 / 60)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent)
