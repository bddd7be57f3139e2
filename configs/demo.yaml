# A small, fast demonstration collection: 8 demos per gesture at 64x64 (the paper's 256x256 and
# counts are in configs/paper.yaml).
#   gesture2path collect --config configs/demo.yaml --out demos.h5 --plot demos.png
sim:
  robot:
    v_max: 1.4            # fast enough to keep up with a walking person (follow)
  camera:
    resolution: 64
  occupancy:
    size: 64
    resolution: 0.2       # 12.8 m x 12.8 m around the robot
scenario:
  follow_end_fraction: 0.5   # the follow walk ends well to the person's left, before the goal,
  follow_end_lateral: 3.2    # so the walk along the arc lasts several seconds
expert:
  follow_speed_mps: 1.4
collect:
  seed: 1
  counts: {left: 8, right: 8, circle: 8, follow: 8, none: 0}
  participants: 6
