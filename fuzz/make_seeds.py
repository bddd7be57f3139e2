#!/usr/bin/python3
"""Writes the seed corpus of the fuzz targets into fuzz/corpus/<target>/ (committed).

Seeds are small valid inputs of every kind a target reads, so the fuzzer starts from inputs that
get deep into the parser; the checkpoint target's byte-level seed (a real checkpoint) is written
by the target itself: G2P_FUZZ_WRITE_SEED=fuzz/corpus/fuzz_checkpoint/real.bin build/fuzz/fuzz/fuzz_checkpoint
"""
import os
import random

ROOT = os.path.dirname(os.path.abspath(__file__))
SEP = b"\n%%\n"


def write(target, name, data):
    folder = os.path.join(ROOT, "corpus", target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def config_seeds():
    configs = os.path.join(ROOT, "..", "configs")
    for name in ["demo.yaml", "smoke.yaml", "paper.yaml"]:
        with open(os.path.join(configs, name), "rb") as f:
            write("fuzz_config", name, f.read())
    with open(os.path.join(configs, "demo.yaml"), "rb") as f:
        demo = f.read()
    with open(os.path.join(configs, "tuned.yaml"), "rb") as f:
        tuned = f.read()
    write("fuzz_config", "overlay_and_sets", demo + SEP + tuned + SEP +
          b"policy.max_episode_s=30\nsim.room.width=8\nsim.sensors=[odometry, bumper]\n"
          b"train.net.inputs=[odometry]\n")
    write("fuzz_config", "sets_only", b"" + SEP + b"" + SEP + b"sim.image_size=32\nstudy.participants=2\n")


def pgm(width, height, pixels, binary=True):
    if binary:
        return b"P5\n%d %d\n255\n" % (width, height) + bytes(pixels)
    body = b" ".join(b"%d" % p for p in pixels)
    return b"P2\n# ascii\n%d %d\n255\n" % (width, height) + body + b"\n"


def map_seeds():
    rng = random.Random(7)
    pixels = [rng.choice([0, 205, 254, 254, 254]) for _ in range(8 * 8)]
    for mode in ["trinary", "scale", "raw"]:
        for negate in [0, 1]:
            yaml = (b"image: map.pgm\nresolution: 0.05\norigin: [-0.2, -0.2, 0.0]\n"
                    b"negate: %d\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: %s\n"
                    % (negate, mode.encode()))
            write("fuzz_map", "%s_negate%d" % (mode, negate), yaml + SEP + pgm(8, 8, pixels))
    write("fuzz_map", "ascii_p2", b"image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n" + SEP +
          pgm(6, 5, [rng.choice([0, 128, 255]) for _ in range(30)], binary=False))


def random_seeds(target, count, first_byte=None, size=96):
    rng = random.Random(11)
    for i in range(count):
        data = bytes(rng.randrange(256) for _ in range(size))
        if first_byte is not None:
            data = bytes([first_byte]) + data[1:]
        write(target, "random_%d" % i, data)


if __name__ == "__main__":
    config_seeds()
    map_seeds()
    random_seeds("fuzz_dataset", 8)
    random_seeds("fuzz_checkpoint", 8, first_byte=1)
    print("seeds written under", os.path.join(ROOT, "corpus"))
