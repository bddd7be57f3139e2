# The embedded default of the demo (scripts/demo.sh): every stage at CPU size, 64x64 camera and
# grid; the paper-size reproduction is configs/paper.yaml.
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
  speed_mps: [0.35, 0.35]  # one cruise speed for every demo (default: drawn per demo from 0.3-0.4 m/s).
                           # Neither network can tell a demonstrator's speed from 1 s of 64x64 frames
                           # and 0.2 m cells, so with the spread 87 % of the validation L2 was that
                           # speed, the same with and without pixels (left/right val L2, seeing /
                           # blind: 8.2e-5 / 9.6e-5). At one speed: 1.3e-5 / 2.8e-5, and the gap is
                           # the side read from the gesture; the closed loop is unchanged within the
                           # spread of train seeds (docs/BENCHMARKS.md, session 5)
  follow_speed_mps: 1.4
  follow_distance_m: [1.0, 1.3]  # the operator trails and closes up to 1.0-1.3 m (default 1.2-1.5):
                                 # the learner stops ~0.2 m farther back than its teacher, and at
                                 # 1.5 m it missed the judge's 1.5 m end region (3 of 24 follows)
  reaction_delay_s: [0.8, 1.3]  # the operator answers once the arm is up (it is horizontal 0.6 s
                                # after the onset), so the demos hold windows in which the arm is
                                # the only cue: with [0.3, 0.8] s the turn began before the arm
                                # was up and the net learned to copy its own turn instead
collect:
  seed: 1
  counts: {left: 150, right: 150, circle: 60, follow: 120, none: 0}   # ~3.5 min on 2 cores
                          # follow 60 -> 120: the follow net on the training pool, two train
                          # seeds, 48 trials each: 92 / 88 % -> 100 / 96 % (docs/BENCHMARKS.md)
  participants: 64        # more demonstrators, same demos: the held-out participants' looks are
                          # covered better (24 -> 64 on one left/right net: left 92 -> 88 %, right
                          # 83 -> 96 %; the shortest eval participant, 1.55 m, stopped failing)
  actuation_noise: [0.0, 0.5]   # DART: yaw-rate noise (rad/s std) while demonstrating only; the
                                # operator's corrections teach the net to recover (clean demos:
                                # left/right 54/62 % correct in the closed loop; 0.5 and 300
                                # demos: 83/100 %)
  valid_fraction: 0.1
# --- training (gesture2path train --config configs/demo.yaml ...): small enough for the CPU demo
train:
  net: {k: 10, l: 10}
  epochs: 30
  batch_size: 32
  batches_per_epoch: 60     # 1920 windows sampled per epoch (~3 min per policy on 2 cores)
  lr: 0.001
  weight_decay: 0.0       # 1e-4 collapsed the left/right net to a constant (val L2 flat at 3.0e-4)
  threads: 2
  val_max_windows: 2000     # a fixed, evenly spaced validation subset (keeps epochs short)
  gesture_phase_s: [0.6, 1.6]  # arm up, operator not yet turning: the windows where only the
  gesture_weight: 8            # pixels tell the answer, sampled 8x (1 = the paper's uniform)
  mirror: true              # every left/right window also mirrored (a left demo seen in a mirror is
                            # a right one): left/right 90/98 -> 100/100 % in 48 trials each (lead 4)
  balance_gestures: true    # the multi-gesture policy samples each gesture about equally (with
                            # mirroring, left/right had 5-6x the circle/follow windows): multi
                            # circle 4 -> 75 %, follow 33 -> 67 %, left 88 -> 100 %, right 21 -> 12 %;
                            # no effect on the one- and two-gesture policies (equal counts)
# --- the closed loop and the study (gesture2path run / study)
policy:
  max_episode_s: 75
  mpc:
    limits: {v_max: 1.4}   # the robot's own limit (sim.robot.v_max), as the expert's follow MPC
                           # has: at the default 0.8 m/s Gesture2Path fell behind the walking
                           # person (follow 38% -> 67% correct; left/right/circle unchanged)
  g2p:
    lead_steps: 4   # the MPC stops at its target and so drove at ~0.85x the predicted speed, and
                    # the net, reading its own speed from the frames, predicted slower still; the
                    # target 4 steps past the prediction's end fixed it: follow 71 -> 92 % (48
                    # trials; the robot kept up with the walking person), left/right unchanged
    speed_cap_factor: 1.0   # with the lead the MPC drove faster than predicted, and the net, reading
                    # its own speed, predicted faster still: in follow the robot ran up to the
                    # standing person at ~1 m/s (the expert: 0.3) and the walking person into it.
                    # Capped at the predicted speed (training pool, 48 follow trials): follow
                    # 88 -> 92 %, trials with a collision 3 -> 0; circle 100 -> 96 % (24 trials)
    period: 1   # predict every step: with k = 10 the 1 s-old target was reached and the MPC
                # braked, a stop-and-go at ~0.2 m/s that doubled the durations and lost the
                # walking person in follow (measured: follow 0% -> 46%, left/right 57 -> 33 s)
study:
  seed: 7
  participants: 12          # held-out evaluation participants
  g2p_trials: {circle: 2, follow: 2, left: 2, right: 2}
  mpc_trials: {circle: 2, follow: 2, left: 2, right: 2}
  expert_trials: {circle: 1, follow: 1, left: 1, right: 1}
  multi: true
  workers: 2
  checkpoint: last.pt   # the last epoch, not the lowest validation L2 (the paper's best.pt): the
                        # validation L2 of the left/right net is flat from epoch 5 on (the forward
                        # part, the demonstrator's own speed, is 87 % of it) while the closed loop
                        # still improves: left/right 96/71 % at its best epoch (6), 100/100 % from
                        # epoch 21 on (train.save_every=3, 24 trials each; docs/BENCHMARKS.md)
