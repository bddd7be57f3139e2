# Sensor faults in the loop: an overlay for `study` (and `run`, `sim`) that breaks the sensors
# the way robots' sensors break. Nothing here is in the paper; see README "Sensor faults".
#   gesture2path study --config configs/demo.yaml --config configs/tuned.yaml \
#     --config configs/faults.yaml --models out/demo/runs --policies mpc,g2p --out out/faults
sim:
  camera:
    faults:
      rate_hz: 0.2             # a camera fault every 5 s on average
      duration_s: [0.3, 1.5]   # each lasting 0.3-1.5 s
      kinds: [drop, freeze, black]
  lidar:
    noise_std: 0.03            # m (the clean default: 0.01)
    dropout: 0.05              # 5 % of the beams missing in every scan (unknown, not free)
policy:
  g2p:
    inject:
      late_probability: 0.1    # one prediction in ten arrives 200 ms late (and is discarded)
      late_ms: 200
