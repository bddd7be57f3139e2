# The paper's experiment and nothing else (Cuan et al., Gesture2Path): every value the paper states
# is set here with its section; every value it leaves open is chosen once, marked
# "paper: unspecified", and kept the same as configs/demo.yaml. No project addition is applied
# (those are configs/tuned.yaml; `--config configs/paper.yaml --config configs/tuned.yaml` adds them).
# tests/eval/paper_config_test.cc asserts the paper's values, so a tweak cannot creep in.
#   gesture2path config --config configs/paper.yaml          # everything a run will use
#   gesture2path collect --config configs/paper.yaml --out paper.h5 [--shard i/n]
#   gesture2path train --config configs/paper.yaml --data paper.h5 --gestures left,right --out runs/left_right
#   gesture2path study --config configs/paper.yaml --models runs --out report
sim:
  robot:
    v_max: 1.4            # paper: unspecified; the robot can keep up with a walking person (follow);
                          # the limit both policies' MPC plans with
  camera:
    resolution: 256       # paper III-A: 256x256 RGB
  occupancy:
    size: 256             # paper III-A: 256x256 occupancy maps
    resolution: 0.05      # paper: unspecified cell size; 12.8 m x 12.8 m around the robot, as the demo
scenario:
  follow_end_fraction: 0.5   # paper: the person walks "to the edge of the room"; where is unspecified
  follow_end_lateral: 3.2    # (the demo's walk)
expert:
  speed_mps: [0.3, 0.4]      # paper: unspecified (human teleoperators); a cruise speed per demonstration
  reaction_delay_s: [0.3, 0.8]  # paper: unspecified; the library default (no deliberate delay)
  follow_speed_mps: 1.4      # paper: unspecified; keeps up with the walking person
collect:
  seed: 1
  counts: {left: 104, right: 103, circle: 30, follow: 40, none: 0}  # paper IV-B: 277 = 207 + 30 + 40
  participants: 64           # paper: unspecified demonstrators; as the demo
  valid_fraction: 0.1        # paper IV-B: 90 % training, 10 % validation, split by trajectory
  actuation_noise: [0.0, 0.0]   # no injected noise: the paper's teleoperated data had the operators'
                                # own corrections, not DART-style injected perturbations
train:
  net: {k: 10, l: 10, embed_dim: 64}  # paper IV-B: k = 10, l = 10; III-A: 64-d embeddings
                                      # (layer widths, pooling, hidden 256: paper unspecified)
  epochs: 120                # paper IV-B: converges after ~120 epochs
  batch_size: 32             # paper: unspecified
  batches_per_epoch: 0       # every window once per epoch (paper: "all possible subsequences")
  lr: 0.001                  # paper IV-B: Adam; the rate is unspecified
  lr_final_fraction: 1.0     # constant learning rate: the paper gives no schedule
  weight_decay: 0.0          # paper: unspecified
  val_max_windows: 0         # the whole validation set each epoch
  gesture_phase_s: [0.6, 1.6]  # only scored as val_l2_gesture (the weight below is 1)
  gesture_weight: 1          # every window sampled once
  mirror: false
  balance_gestures: false
  pad_end: false             # windows whose l future deltas lie inside the demonstration
policy:
  max_episode_s: 75          # paper: unspecified; as the demo
  baseline_cruise_mps: 0     # the MPC baseline cruises at the demonstrators' mean speed (0.35 m/s)
  # mpc: costs, weights, horizon (30 x 0.1 s): paper: unspecified, the library defaults, as the demo
  g2p:
    period: 0                # paper III-A-2: a new prediction every k steps (0 = k)
    lead_steps: 0            # the target p_t = p_n + sum delta
    speed_cap_factor: 0      # no speed cap
study:
  seed: 7
  participants: 12           # paper IV-C: 12 participants
  g2p_trials: {circle: 10, follow: 10, left: 10, right: 10, none: 0}  # paper IV-C: 10 per gesture
  mpc_trials: {circle: 10, follow: 10, left: 5, right: 5, none: 0}    # paper IV-C: MPC 10/10/5/5
  expert_trials: {circle: 0, follow: 0, left: 0, right: 0, none: 0}   # the paper has no expert row
                                                                      # and no none case (ours)
  multi: false               # the paper's three policies (left/right, circle, follow)
  paper_loop: false          # g2p above already runs the paper's loop
  checkpoint: best.pt        # paper IV-B: the lowest validation L2
