# The demo's base: the paper's method at CPU size (64x64 camera and grid, 480 demonstrations, 30
# short epochs per policy, 2 trials per participant and gesture). The demo (scripts/demo.sh) applies
# the project's additions on top:
#   gesture2path collect --config configs/demo.yaml --config configs/tuned.yaml --out demos.h5
# This file alone is the paper's loop and training on the demo's sizes; configs/paper.yaml is the
# paper's experiment at its own sizes. `gesture2path config --config ...` prints what a run uses.
sim:
  robot:
    v_max: 1.4            # paper: unspecified; fast enough to keep up with a walking person (follow);
                          # every MPC (the baseline's, Gesture2Path's, the expert's) plans with it
  camera:
    resolution: 64        # CPU size (paper: 256)
  occupancy:
    size: 64              # CPU size (paper: 256)
    resolution: 0.2       # 12.8 m x 12.8 m around the robot
scenario:
  follow_end_fraction: 0.5   # the follow walk ends well to the person's left, before the goal,
  follow_end_lateral: 3.2    # so the walk along the arc lasts several seconds
expert:
  follow_speed_mps: 1.4      # paper: unspecified; the operator keeps up with the walking person
collect:
  seed: 1
  counts: {left: 150, right: 150, circle: 60, follow: 120, none: 0}   # ~3 min on 2 cores; follow
                             # twice the others: the follow net was short of data (BENCHMARKS.md)
  participants: 64           # paper: unspecified; more demonstrators cover the held-out looks better
  valid_fraction: 0.1        # paper: 90/10 split by trajectory
# --- training: small enough for the CPU demo
train:
  net: {k: 10, l: 10}        # paper: k = l = 10
  epochs: 30                 # CPU size (paper: ~120)
  batch_size: 32
  batches_per_epoch: 60      # 1920 windows sampled per epoch (~3 min per policy on 2 cores)
  lr: 0.001
  lr_final_fraction: 1.0     # constant (paper: no schedule given)
  weight_decay: 0.0          # 1e-4 collapsed the left/right net to a constant
  threads: 2                 # the demo's results were made with 2 (1 is as fast; BENCHMARKS.md)
  val_max_windows: 2000      # a fixed, evenly spaced validation subset (keeps epochs short)
  gesture_phase_s: [0.6, 1.6]  # arm up, operator not yet turning: scored as val_l2_gesture
# --- the closed loop and the study
policy:
  max_episode_s: 75
  baseline_cruise_mps: 0     # the MPC baseline cruises at the demonstrators' mean speed
study:
  seed: 7
  participants: 12           # held-out evaluation participants
  g2p_trials: {circle: 2, follow: 2, left: 2, right: 2, none: 2}   # none: nobody gestures (ours)
  mpc_trials: {circle: 2, follow: 2, left: 2, right: 2, none: 2}
  expert_trials: {circle: 1, follow: 1, left: 1, right: 1, none: 1}
  multi: true
  workers: 2
