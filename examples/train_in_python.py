#!/usr/bin/python3
"""Train a Gesture2Path network in PyTorch on the project's HDF5 demonstrations, export it as
TorchScript, and run it in the paired study against the MPC — all from Python.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/train_in_python.py \
        [--data out/demo/demos.h5] [--minutes 3] [--out out/py_example]

Without --data (and without out/demo/demos.h5) it first collects a small left/right dataset
with the CLI. It trains on the left and right demonstrations (the paper's left_right policy),
for --minutes of wall time, then evaluates on held-out participants and prints the table.
"""
import argparse
import os
import subprocess
import sys
import time

import numpy as np
import torch

import gesture2path as g2p
from gesture2path import torch_net


def collect(path):
    cli = os.environ.get("G2P_CLI", os.path.join(g2p.SOURCE_DIR, "build/release/src/apps/gesture2path"))
    print(f"collecting a small left/right dataset into {path} ...", flush=True)
    subprocess.run([cli, "collect", "--out", path, "--set", "collect.counts.left=12",
                    "--set", "collect.counts.right=12", "--set", "collect.counts.circle=0",
                    "--set", "collect.counts.follow=0", "--set", "collect.valid_fraction=0.2"],
                   check=True)


def norm_stats(ds, n=200):
    """Per-channel pixel mean/std (in [0, 1]), grid value mean/std, tau and delta mean/std from n
    evenly spaced windows, as the C++ ComputeNormStats does."""
    idx = np.linspace(0, len(ds) - 1, min(n, len(ds))).astype(int)
    rgb, grid, tau, deltas = [], [], [], []
    for i in idx:
        w = ds[i]
        rgb.append(w["rgb"][-1].reshape(-1, 3) / 255.0)
        g = w["occupancy"][-1]
        grid.append(np.where(g < 0, 0.5, np.where(g >= 50, 1.0, 0.0)).ravel())
        tau.append(w["tau"])
        deltas.append(w["deltas"].ravel())
    rgb, grid = np.concatenate(rgb), np.concatenate(grid)
    tau, deltas = np.stack(tau), np.stack(deltas)
    return dict(rgb_mean=rgb.mean(0), rgb_std=rgb.std(0) + 1e-3, grid_mean=grid.mean(),
                grid_std=grid.std() + 1e-3, tau_mean=tau.mean(0), tau_std=tau.std(0) + 1e-3,
                delta_mean=deltas.mean(0), delta_std=deltas.std(0) + 1e-4)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default="")
    ap.add_argument("--minutes", type=float, default=3.0)
    ap.add_argument("--out", default="out/py_example")
    ap.add_argument("--participants", type=int, default=4)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    data = args.data or os.path.join(g2p.SOURCE_DIR, "out/demo/demos.h5")
    if not os.path.exists(data):
        data = os.path.join(args.out, "demos.h5")
        if not os.path.exists(data):
            collect(data)
    torch.manual_seed(0)
    torch.set_num_threads(2)
    cfg = g2p.load_config()
    train = g2p.Dataset(data, split="train", gestures=["left", "right"], k=10, l=10)
    valid = g2p.Dataset(data, split="valid", gestures=["left", "right"], k=10, l=10)
    shape = train.shape
    print(f"{data}: {len(train)} training windows ({len(train.demos)} demos), {len(valid)} "
          f"validation windows; {shape}")
    net = torch_net.Gesture2PathNet(k=10, l=10, image_size=shape["image_size"],
                                    grid_size=shape["grid_size"])
    net.set_stats(**norm_stats(train))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    start, last_print, steps, epoch = time.time(), 0.0, 0, 0
    net.train()
    while time.time() - start < 60 * args.minutes:
        epoch += 1
        # batches read in C++ threads, the next one while this one trains (a DataLoader over
        # train.torch() works too, ~0.6x as fast here)
        for rgb, grid, tau, deltas in train.torch_batches(32, seed=epoch):
            loss = ((net(rgb, grid, tau) - deltas) ** 2).sum((1, 2)).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            steps += 1
            if time.time() - last_print > 20:
                last_print = time.time()
                print(f"  {last_print - start:5.0f} s  step {steps:5d}  train L2 {loss.item():.5f} m^2",
                      flush=True)
            if time.time() - start > 60 * args.minutes:
                break
    net.eval()
    with torch.no_grad():
        l2 = [((net(r, g, t) - d) ** 2).sum((1, 2))
              for r, g, t, d in valid.torch_batches(64, shuffle=False, drop_last=False)]
    val = torch.cat(l2).mean().item()
    path = torch_net.export(net, os.path.join(args.out, "python_net.ts"), best_val_l2=val)
    print(f"trained {steps} steps in {time.time() - start:.0f} s; validation L2 {val:.5f} m^2; "
          f"exported {path}")

    # the paired study on held-out participants: left and right, the MPC vs the Python network
    counts = {f"study.{p}_trials.{g}": (5 if g in ("left", "right") else 0)
              for p in ("mpc", "g2p") for g in g2p.GESTURES}
    study_cfg = g2p.load_config(cfg, overrides=dict(counts, **{"study.participants": args.participants}))
    mine = g2p.Gesture2PathPolicy(path, study_cfg)
    result = g2p.study(study_cfg, policies={"python_net": mine}, builtin=("mpc",),
                       out_dir=os.path.join(args.out, "study"))
    print(result["headline"])
    print(f"report: {os.path.join(args.out, 'study', 'index.html')}")


if __name__ == "__main__":
    sys.exit(main())
