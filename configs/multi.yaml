# The multi-gesture policy's training (ours; the paper trains one network per gesture), applied
# after the base and configs/tuned.yaml, to the `--gestures all` training only:
#   gesture2path train --config configs/demo.yaml --config configs/tuned.yaml \
#     --config configs/multi.yaml --set train.epochs=60 --data demos.h5 --gestures all --out runs/all
# The measured effect of each line is in docs/BENCHMARKS.md (sessions 15 and 18-19).
train:
  gesture_head_weight: 0.05  # the gesture head that names the answer: L2 + 0.05 x cross-entropy
  gesture_label_s: 4         # ... what the person shows: the gesture for 4 s from the onset ...
  gesture_label_ignore_after: true  # ... and no head target after it in a gesture demo (none
                             # demos stay none): the head is not taught "none" while the expert
                             # answers (session 18; the follow set's misses 9 -> 1 of 72)
  balance_exact: true        # every gesture's share of an epoch exactly the largest's (session 22)
  val_max_windows: 500       # a smaller validation subset each epoch: 3 min 10 s per training
                             # instead of 4 min 15 s; the policy reads last.pt, which is the same
                             # (session 23)
  net:
    answer_heads: true       # one set of deltas per gesture; the policy latches the named one
