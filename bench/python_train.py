#!/usr/bin/python3
"""Training throughput of the Python network (gesture2path.torch_net) on the project's HDF5
windows, beside the C++ trainer's `bench train` figure (run that separately):

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_train.py --data out/demo/demos.h5

Prints samples/s of (a) Adam steps on one fixed batch (the network alone), (b) steps fed by a
DataLoader over Dataset.torch() with --workers processes, and (c) steps fed by
Dataset.torch_batches() (windows read in C++ threads), as JSON. Quiet machine only."""
import argparse
import json
import time

import torch

import gesture2path as g2p
from gesture2path import torch_net


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args()
    torch.manual_seed(0)
    torch.set_num_threads(args.threads)
    ds = g2p.Dataset(args.data, split="train")
    s = ds.shape
    net = torch_net.Gesture2PathNet(k=s["k"], l=s["l"], image_size=s["image_size"],
                                    grid_size=s["grid_size"])
    opt = torch.optim.Adam(net.parameters(), 1e-3)

    def step(batch):
        rgb, grid, tau, deltas = batch
        loss = ((net(rgb, grid, tau) - deltas) ** 2).sum((1, 2)).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()

    loader = torch.utils.data.DataLoader(ds.torch(), batch_size=args.batch, shuffle=True,
                                         num_workers=args.workers, drop_last=True,
                                         generator=torch.Generator().manual_seed(0))
    def samples_per_s(next_batch):
        """Adam steps on next_batch() batches: 3 untimed, then args.steps timed."""
        for _ in range(3):
            step(next_batch())
        t0 = time.perf_counter()
        for _ in range(args.steps):
            step(next_batch())
        return args.steps * args.batch / (time.perf_counter() - t0)

    it = iter(loader)
    fixed = next(it)
    net_only = samples_per_s(lambda: fixed)
    fed = samples_per_s(lambda: next(it))
    batches = ds.torch_batches(args.batch, seed=1, threads=args.threads)
    fed_batches = samples_per_s(lambda: next(batches))
    print(json.dumps({"resolution": s["image_size"], "batch": args.batch, "threads": args.threads,
                      "loader_workers": args.workers, "net_only_samples_per_s": round(net_only, 1),
                      "with_loader_samples_per_s": round(fed, 1),
                      "with_torch_batches_samples_per_s": round(fed_batches, 1)}))


if __name__ == "__main__":
    main()
