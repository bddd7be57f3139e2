# The demo at the paper's resolution (issue 16 §4): 256x256 camera and an occupancy grid of 256
# cells of 5 cm (12.8 m square, as the demo's 64 cells of 20 cm). Apply it last:
#   G2P_DEMO_OVERLAY=configs/res256.yaml scripts/demo.sh out/demo256
sim:
  camera:
    resolution: 256
  occupancy:
    size: 256
    resolution: 0.05
train:
  threads: 1              # 1 thread + the loader thread fill the 2 cores (bench train: faster
                          # than 2 threads here, and it does not collapse beside another process)
  val_max_windows: 500    # validation reads ~2.6 MB per window at this size (demo: 2000)
