# gesture2path train --config configs/model.yaml --data demos.h5 --gestures left,right --out runs/lr
# Training config of the Gesture2Path network (model::TrainConfig). The demo config below trains on
# 64x64 windows; for the paper's 256x256 data the stems pick 8x8 patches automatically
# (net.rgb_patch: 0), and `--set epochs=120` is the paper's schedule.
net:
  k: 10                     # history length (train --data cuts windows with it)
  l: 10                     # prediction length
  image_size: 64            # taken from the data when training
  grid_size: 64             # taken from the data when training
  rgb_channels: [16, 32, 48]  # patch stem, then one 3x4x4 stride-2 conv each
  grid_channels: [8, 16, 32]
  rgb_patch: 0              # 0: max(4, image_size / 32)
  grid_patch: 0
  pool_depth: 2
  pool_size: 4
  embed_dim: 64             # the paper's 64-d embeddings
  hidden: 256
  blind: false              # ablation: tau only, blank images and grids (or --blind)
epochs: 60
batch_size: 32
batches_per_epoch: 0        # 0: one pass over the training windows
lr: 0.001
lr_final_fraction: 0.1      # cosine decay to lr * 0.1
weight_decay: 0
val_max_windows: 0          # 0: all validation windows
norm_max_windows: 2000
threads: 2
prefetch: true
seed: 0
progress_period_s: 5
