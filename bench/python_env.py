#!/usr/bin/python3
"""Overhead of gesture2path.Env.step over the C++ World::Step it wraps (64x64 demo config).

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_env.py [--steps 300] [--reps 5]

Both loops drive the same robot with the same command (a slow turn in place, so no episode ends);
the C++ loop is World::Step alone (no recording), the Python loop is Env.step as a user calls it
(the episode recorder, the observation copied once into numpy, the info dict, the reward).
Repetitions alternate the two loops; the medians and their ratio are printed as JSON. Run it on
a quiet machine (nothing else running)."""
import argparse
import json
import statistics
import time

import numpy as np

import gesture2path as g2p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--reps", type=int, default=9)
    ap.add_argument("--resolution", type=int, default=64)
    args = ap.parse_args()
    env = g2p.Env(overrides={"policy.max_episode_s": 1e5,
                             "sim.camera.resolution": args.resolution})
    action = np.array([0.0, 0.3])
    cpp, py = [], []
    env.reset(seed=0, options={"gesture": "left", "participant": 0})
    env._env.bench_world_steps(50, 0.0, 0.3)  # warm-up: renderer, caches
    for _ in range(50):
        env.step(action)
    for rep in range(args.reps):
        env.reset(seed=rep, options={"gesture": "left", "participant": 0})
        r = env._env.bench_world_steps(args.steps, 0.0, 0.3)
        cpp.append(r["seconds"] / args.steps)
        env.reset(seed=rep, options={"gesture": "left", "participant": 0})
        t0 = time.perf_counter()
        for _ in range(args.steps):
            env.step(action)
        py.append((time.perf_counter() - t0) / args.steps)
    c, p = statistics.median(cpp), statistics.median(py)
    print(json.dumps({"resolution": args.resolution, "steps": args.steps, "reps": args.reps,
                      "world_step_ms": round(1e3 * c, 4), "env_step_ms": round(1e3 * p, 4),
                      "overhead_ms": round(1e3 * (p - c), 4),
                      "overhead_pct": round(100 * (p / c - 1), 2),
                      "world_step_ms_range": [round(1e3 * min(cpp), 4), round(1e3 * max(cpp), 4)],
                      "env_step_ms_range": [round(1e3 * min(py), 4), round(1e3 * max(py), 4)]}))


if __name__ == "__main__":
    main()
