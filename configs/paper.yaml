# The paper's dataset (section IV-B): 277 trajectories — 40 follow, 30 circle, 207 left/right —
# recorded at 256x256 (RGB and occupancy), split 90/10 by trajectory.
#   gesture2path collect --config configs/paper.yaml --out paper.h5 [--shard i/n]
sim:
  robot:
    v_max: 1.4            # fast enough to keep up with a walking person (follow)
  camera:
    resolution: 256
  occupancy:
    size: 256
    resolution: 0.05      # 12.8 m x 12.8 m around the robot
scenario:
  follow_end_fraction: 0.5   # the follow walk ends well to the person's left, before the goal,
  follow_end_lateral: 3.2    # so the walk along the arc lasts several seconds
expert:
  follow_speed_mps: 1.4
  reaction_delay_s: [0.8, 1.3]  # answer once the arm is up (see configs/demo.yaml)
collect:
  seed: 1
  counts: {left: 104, right: 103, circle: 30, follow: 40, none: 0}
  participants: 64        # demonstrators (the paper does not say); more generalize better (demo.yaml)
  actuation_noise: [0.0, 0.5]   # DART noise while demonstrating (see configs/demo.yaml)
  valid_fraction: 0.1
# training: the paper's ~120 epochs over every window; the gesture phase oversampled as in the demo
train:
  epochs: 120
  gesture_phase_s: [0.6, 1.6]
  gesture_weight: 8
  mirror: true                  # left/right windows also mirrored (see configs/demo.yaml)
  balance_gestures: true        # multi-gesture policy: gestures sampled equally (configs/demo.yaml)
policy:
  mpc:
    limits: {v_max: 1.4}
  g2p:
    lead_steps: 4               # target past the prediction's end (see configs/demo.yaml)
    period: 1
