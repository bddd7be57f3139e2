# The project's additions to the paper, as one overlay: apply it after a base config,
#   gesture2path train --config configs/demo.yaml --config configs/tuned.yaml ...
# (later files override earlier ones key by key; parsing stays strict). Each line names what the
# paper does instead; the measured effect of each is in the README's table "What the project adds"
# and in docs/BENCHMARKS.md.
expert:
  speed_mps: [0.35, 0.35]        # one cruise speed for every demo (paper: the operators' own speeds)
  follow_distance_m: [1.0, 1.3]  # the operator closes up a little more (default 1.2-1.5 m)
  reaction_delay_s: [0.8, 1.3]   # the operator answers once the arm is up (default 0.3-0.8 s)
collect:
  actuation_noise: [0.0, 0.5]    # DART yaw-rate noise while demonstrating (paper: none)
  counts: {none: 60}             # people who do not gesture, for the multi-gesture net (paper: none)
scenario:
  participants:
    train:                       # wider demonstrators (domain randomization; paper: unspecified),
      height_sd: 0.11            # still inside the hard pool's ranges on every axis
      height: [1.48, 2.02]
      leg_ratio: [0.91, 1.09]
      arm_ratio: [0.91, 1.09]
      shoulder_ratio: [0.88, 1.15]
      girth: [0.90, 1.35]
      shirt_saturation: [0.45, 0.95]
      shirt_value: [0.40, 0.95]
      shirt_grey_probability: 0.2
      onset_delay: [0.25, 1.9]
      duration: [1.8, 3.4]
      follow_hold: [1.5, 2.6]
      amplitude: [0.78, 1.08]
      reach: [0.75, 1.0]
      speed: [0.7, 1.4]
      lean_deg: [2.0, 17.0]
      walk_speed: [0.85, 1.45]
      arc_radius: [3.3, 6.3]
train:
  lr_final_fraction: 0.1         # cosine decay of the learning rate (paper: no schedule given)
  gesture_weight: 8              # the gesture-phase windows sampled 8x (paper: every window once)
  mirror: true                   # left/right windows also mirrored (paper: none)
  balance_gestures: true         # multi-gesture policy: gestures sampled equally (paper: no multi)
policy:
  g2p:
    period: 1                    # predict every step (paper: every k steps)
    lead_steps: 4                # target 4 steps past the prediction's end (paper: p_n + sum delta)
    speed_cap_factor: 1.0        # MPC speed capped at the predicted speed (paper: no cap)
    plain_until_latched: true    # multi-gesture net: the MPC drives the plain crossing until an
                                 # answer latches, not none's deltas (paper: no multi-gesture net)
    sustained_predictions: 5     # multi-gesture net: a class other than none the most likely at
                                 # >= 0.7 in 5 predictions in a row also latches (session 23)
study:
  checkpoint: last.pt            # the last epoch (paper: the lowest validation L2, best.pt)
  paper_loop: true               # also run the same networks with the paper's loop (g2p_paper)
