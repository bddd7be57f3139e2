# A smoke-test overlay: the demo's pipeline at toy size (G2P_DEMO_FAST=1 scripts/demo.sh applies
# it last): a few demonstrations, 2 short epochs, 3 participants. Its numbers mean nothing.
collect:
  counts: {left: 4, right: 4, circle: 3, follow: 3, none: 3}
  valid_fraction: 0.25   # at least one validation demo per gesture
train:
  epochs: 2
  batches_per_epoch: 10
study:
  participants: 3
