"""gesture2path from Python: the simulated study room as a Gymnasium-style environment, the
project's policies, judge, dataset and paired study, and networks that cross the language
boundary (see torch_net.py).

    import gesture2path as g2p
    env = g2p.Env()                                   # the demo config (configs/demo.yaml + tuned)
    obs, info = env.reset(seed=1, options={"gesture": "left"})
    pol = g2p.MpcPolicy(env); pol.reset(obs, info)
    while True:
        obs, reward, terminated, truncated, info = env.step(pol.act(obs))
        if terminated or truncated: break
    print(info["verdict"]["answered"], info["metrics"]["min_clearance_m"])

Run with Debian's interpreter, which has numpy and torch:
    PYTHONPATH=build/release/python /usr/bin/python3 script.py
Every error of the C++ side (a bad config key, an unknown gesture, a missing checkpoint) is raised
as gesture2path.Error (a RuntimeError) with the C++ message; bad argument shapes raise ValueError.
"""

import os

import numpy as np

from . import _core
from ._paths import SOURCE_DIR

Error = _core.Error

#: The demo's config, the default of every entry point (paths relative to the repository).
DEMO_CONFIGS = ("configs/demo.yaml", "configs/tuned.yaml")
#: The study's gestures, in report order (the C++ gesture table, g2p/core/gesture.h).
GESTURES = tuple(_core.study_gestures())
#: The built-in policy families of the study (g2p/eval/policies.h).
POLICY_FAMILIES = ("mpc", "g2p", "g2p_paper", "g2p_all", "expert")

__all__ = ["Env", "Config", "load_config", "MpcPolicy", "Gesture2PathPolicy", "ExpertPolicy",
           "Predictor", "judge", "study", "Dataset", "Error", "GESTURES", "DEMO_CONFIGS"]

Config = _core.Config


def _resolve(path):
    if os.path.exists(path) or os.path.isabs(path):
        return path
    in_repo = os.path.join(SOURCE_DIR, path)
    return in_repo if os.path.exists(in_repo) else path


def _override_text(key, value):
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, (list, tuple, np.ndarray)):
        text = "[" + ", ".join(_override_text("", v).split("=", 1)[1] for v in value) + "]"
    else:
        text = str(value)
    return f"{key}={text}"


def load_config(config=None, overrides=None):
    """The project config: None (the demo's), a YAML path, a list of paths (later ones override
    earlier ones), an Env, or a Config (returned as is when there are no overrides). `overrides`
    is a dict {"sim.camera.resolution": 64} or a list of "key=value" strings, as `--set` takes.
    Relative paths are tried from the working directory, then from the repository."""
    if isinstance(config, Env):
        config = config.config
    if isinstance(config, Config):
        if not overrides:
            return config
        files, base = list(config.files), list(config.overrides)
    else:
        if config is None:
            files = list(DEMO_CONFIGS)
        elif isinstance(config, (str, os.PathLike)):
            files = [os.fspath(config)]
        else:
            files = [os.fspath(c) for c in config]
        files = [_resolve(f) for f in files]
        base = []
    if isinstance(overrides, dict):
        extra = [_override_text(k, v) for k, v in overrides.items()]
    else:
        extra = list(overrides or [])
    return _core.load_config(files, base + extra)


class Box:
    """A box-shaped space (what gymnasium.spaces.Box describes): shape, dtype, low, high."""

    def __init__(self, low, high, shape, dtype):
        self.shape, self.dtype = tuple(shape), np.dtype(dtype)
        self.low = np.broadcast_to(np.asarray(low, self.dtype), self.shape)
        self.high = np.broadcast_to(np.asarray(high, self.dtype), self.shape)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def sample(self, rng=None):
        rng = rng or np.random.default_rng()
        lo = np.where(np.isfinite(self.low), self.low, -1e3).astype(np.float64)
        hi = np.where(np.isfinite(self.high), self.high, 1e3).astype(np.float64)
        return rng.uniform(lo, hi).astype(self.dtype)

    def __repr__(self):
        return f"Box(shape={self.shape}, dtype={self.dtype}, low={self.low.min()}, high={self.high.max()})"


try:  # subclass gymnasium.Env and use its spaces only where gymnasium is installed
    import gymnasium as _gym

    _EnvBase = _gym.Env

    def _box(low, high, shape, dtype):
        return _gym.spaces.Box(low=low, high=high, shape=shape, dtype=dtype)

    def _dict_space(d):
        return _gym.spaces.Dict(d)
except ImportError:  # Debian has no gymnasium package: plain descriptions with the same fields
    _EnvBase = object
    _box = Box

    def _dict_space(d):
        return dict(d)


class Env(_EnvBase):
    """The study room, one 10 Hz step per call (C++ eval::Env: the study's World, scenarios,
    stopping rule, judge and metrics).

    Observation (a dict of numpy arrays, copied once from the simulator): ``rgb`` (H, W, 3) uint8
    head camera, row 0 at the top; ``occupancy`` (G, G) int8 egocentric LiDAR grid, 0 free,
    100 occupied, -1 unknown, robot at the centre facing +row (nav_msgs layout, see
    g2p/sim/world.h); ``pose`` (x, y, theta) and ``goal`` (x, y) in the world frame (m, rad);
    ``velocity`` (v, w) measured; ``t`` s since reset; ``step``.

    Action: ``action="velocity"`` takes (v, w) in m/s and rad/s (sim.robot's limits and
    acceleration apply); ``action="waypoint"`` takes a world point (x, y) that the built-in MPC
    (policy.mpc) drives towards this step. NaN/inf actions and wrong shapes raise.

    Reward: progress to the goal (m, previous minus current distance) - collision_penalty at
    each new contact - intrusion_penalty per second inside the person's personal zone
    (metrics.personal_m, 1.2 m) + goal_bonus when it ends at the goal. terminated: the study's
    stopping rule (at the goal once the gesture has played out; a contact when
    stop_on_collision); truncated: policy.max_episode_s.

    info (privileged: never give it to a policy that should not see it): the person's pose,
    velocity and keypoints, the gesture phase and onset, clearances, collision, the seed and
    participant; at the end also ``verdict`` (the judge), ``metrics`` (the study's) and
    ``trajectory`` (what ``judge()`` takes).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, config=None, overrides=None, action="velocity", render_mode="rgb_array",
                 collision_penalty=10.0, intrusion_penalty=1.0, goal_bonus=10.0,
                 stop_on_collision=False):
        self.config = load_config(config, overrides)
        self.render_mode = render_mode
        self.action_mode = action
        self._env = _core.Env(self.config, action, float(collision_penalty),
                              float(intrusion_penalty), float(goal_bonus), bool(stop_on_collision))
        c = self.config
        h, g = (c.image_size if c.camera_enabled else 0), c.grid_size
        inf = np.inf
        self.observation_space = _dict_space({
            "rgb": _box(0, 255, (h, h, 3), np.uint8),
            "occupancy": _box(-1, 100, (g, g), np.int8),
            "pose": _box(-inf, inf, (3,), np.float64),
            "goal": _box(-inf, inf, (2,), np.float64),
            "velocity": _box(-inf, inf, (2,), np.float64),
        })
        if action == "velocity":
            self.action_space = _box(np.array([c.v_min, -c.w_max]), np.array([c.v_max, c.w_max]),
                                     (2,), np.float64)
        else:
            x0, y0, x1, y1 = c.room
            self.action_space = _box(np.array([x0, y0]), np.array([x1, y1]), (2,), np.float64)
        self._rng = np.random.default_rng()
        self._closed = False

    def reset(self, seed=None, options=None):
        """Starts an episode. ``seed`` seeds the scenario and the simulator's noise (same seed and
        options, same observations); without one the env's own generator draws it. ``options``:
        ``gesture`` (circle | follow | left | right | none; default drawn), ``participant``
        (default drawn from the pool), ``pool`` (eval: held out from training, the default;
        train: the demonstrators)."""
        self._check_open()
        options = dict(options or {})
        unknown = set(options) - {"gesture", "participant", "pool"}
        if unknown:
            raise ValueError(f"reset: unknown options {sorted(unknown)} "
                             "(expected gesture, participant, pool)")
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            episode_seed = int(seed)
        else:
            episode_seed = int(self._rng.integers(0, 2**63 - 1))
        pool = options.get("pool", "eval")
        gesture = options.get("gesture")
        if gesture is None:
            gesture = GESTURES[int(self._rng.integers(len(GESTURES)))]
        participant = options.get("participant")
        if participant is None:
            n = self.config.eval_participants if pool == "eval" else self.config.train_participants
            participant = int(self._rng.integers(max(1, n)))
        obs = self._env.reset(str(gesture), int(participant), str(pool), episode_seed)
        return obs, self._env.info()

    def step(self, action):
        self._check_open()
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"step: the {self.action_mode} action must have shape (2,), "
                             f"got {a.shape}")
        obs, reward, terminated, truncated = self._env.step(a)
        info = self._env.info()
        if terminated or truncated:
            info.update(self._env.result())
            info["trajectory"] = self._env.trajectory()
        return obs, reward, terminated, truncated, info

    def render(self, title=""):
        """RGB array (H, W, 3) uint8 of the top-down view: room, person track, robot path."""
        self._check_open()
        return self._env.render(title)

    def close(self):
        self._env = None
        self._closed = True

    def _check_open(self):
        if self._closed:
            raise RuntimeError("the Env is closed")

    @property
    def unwrapped(self):
        return self


class _CppPolicy:
    """A C++ policy. ``reset(obs, info)`` at the start of an episode (uses obs["goal"] and
    info["seed"]), then ``act(obs) -> (v, w)`` once per step; ``record`` is what it did last
    (MPC status, target, predicted path, planned positions, timings)."""

    def __init__(self, core):
        self._core = core

    @property
    def name(self):
        return self._core.name

    def reset(self, obs, info=None):
        seed = int(info.get("seed", 0)) if info else 0
        self._core.reset(np.asarray(obs["goal"], dtype=np.float64), seed)

    def act(self, obs, info=None):
        return self._core.act(obs)

    def __call__(self, obs, info=None):
        return self.act(obs, info)

    @property
    def record(self):
        return self._core.record()


class MpcPolicy(_CppPolicy):
    """The baseline: the iLQR MPC from the pose to the goal on the occupancy grid."""

    def __init__(self, config=None, overrides=None):
        super().__init__(_core.make_policy(load_config(config, overrides), "mpc"))


class Gesture2PathPolicy(_CppPolicy):
    """Gesture2Path: the network (a checkpoint of `gesture2path train`, or a TorchScript file
    exported by gesture2path.torch_net.export) every `policy.g2p.period` steps, the MPC to its
    target at 10 Hz. ``paper_loop=True`` runs the paper's loop instead of policy.g2p's."""

    def __init__(self, checkpoint, config=None, overrides=None, paper_loop=False):
        family = "g2p_paper" if paper_loop else "g2p"
        super().__init__(_core.make_policy(load_config(config, overrides), family,
                                           os.fspath(checkpoint)))


class ExpertPolicy(_CppPolicy):
    """The scripted teleoperator (privileged: it reads the simulator's truth of ``env``, so it
    acts on that env's running episode whatever observation it is given)."""

    def __init__(self, env):
        self._env = env
        super().__init__(_core.make_expert(env._env))

    def reset(self, obs=None, info=None):
        self._core.reset(np.zeros(2), 0)

    def act(self, obs=None, info=None):
        return self._core.act(None)


Predictor = _core.Predictor


def judge(trajectory, config=None, overrides=None):
    """The judge's verdict and the study's metrics of a trajectory: a dict with ``t`` (N,),
    ``robot`` (N, 3) and ``person`` (N, 3) poses, ``start`` (3,), ``goal`` (2,), ``gesture``,
    ``gesture_start_s`` and optionally ``speeds`` (N,) — what Env's final info["trajectory"]
    holds. The room and robot size come from the config. Returns {"verdict", "metrics",
    "answer"}: the answer the trajectory gave whatever was asked (circle, follow, left, right,
    none or other; the study's confusion matrix)."""
    return _core.judge(trajectory, load_config(config, overrides))


def study(config=None, policies=None, builtin=("mpc",), out_dir="out/py_study", models_dir="",
          overrides=None, progress=True):
    """The paired study (same seeds, participants, metrics, statistics and report as
    `gesture2path study`) with Python policies next to built-in families. ``policies``:
    {"name": callable} where callable(obs) -> (v, w) and an optional ``reset(obs, info)`` gets
    obs["goal"] and info["seed"] before each trial (the C++ policies of this package qualify).
    Each runs study.g2p_trials per gesture, in this process. ``builtin``: built-in families
    (mpc, g2p, g2p_paper, g2p_all, expert); the trained ones need ``models_dir``. Writes
    out_dir/{trials, summary.json, README.md, index.html, figures} and returns
    {"trials", "run_now", "resumed", "seconds", "summary", "headline"}; a rerun resumes."""
    return _core.study(load_config(config, overrides), list(builtin), dict(policies or {}),
                       os.fspath(models_dir), os.fspath(out_dir), bool(progress))


class Dataset:
    """The (k, l) training windows of HDF5 demonstrations, as `gesture2path train` samples them
    (g2p/data/sampler.h): window i is a dict with ``rgb`` (k, H, W, 3) uint8 and ``occupancy``
    (k, G, G) int8 (oldest first, the first frame repeated before the episode), ``tau`` (2,)
    float32 goal in the robot frame at step n, ``deltas`` (l, 2) float32 future steps in that
    frame (zero after the end), ``inputs`` (k, D) float32 the observation channels named in
    ``inputs`` (obs/<name> of the demos, e.g. ``["odometry"]``; D = 0 without), ``gesture`` and
    ``since_onset_s``. ``split``: train | valid | all (the file's /mask). ``torch()`` gives a
    torch.utils.data.Dataset of tensors."""

    def __init__(self, files, split="train", gestures=None, k=10, l=10, pad_end=True,
                 inputs=None):
        if isinstance(files, (str, os.PathLike)):
            files = [files]
        self._args = ([os.fspath(f) for f in files], split, list(gestures or []), int(k), int(l),
                      bool(pad_end), list(inputs or []))
        self._w = None
        self._open()

    def _open(self):
        if self._w is None:
            self._w = _core.Windows(*self._args)
        return self._w

    def __getstate__(self):  # DataLoader workers reopen the files (HDF5 handles do not fork)
        return {"_args": self._args, "_w": None}

    def __len__(self):
        return len(self._open())

    def __getitem__(self, i):
        return self._open().get(int(i))

    @property
    def shape(self):
        return self._open().shape

    @property
    def demos(self):
        return self._open().demos

    def batch(self, indices, threads=2):
        """Windows `indices` stacked: rgb (B, k, H, W, 3), occupancy (B, k, G, G), tau (B, 2),
        deltas (B, l, 2), read in C++ by `threads` threads (the fast way to feed training)."""
        return self._open().get_batch([int(i) for i in indices], int(threads))

    def batches(self, batch_size=32, shuffle=True, seed=0, drop_last=True, threads=2):
        """One epoch of batches (dicts as batch()) in a seeded random order (or in order); the
        next batch is read in the background (the C++ reader releases the GIL) while the caller
        trains on this one."""
        from concurrent.futures import ThreadPoolExecutor
        n = len(self)
        order = np.random.default_rng(seed).permutation(n) if shuffle else np.arange(n)
        stop = n - n % batch_size if drop_last else n
        starts = list(range(0, stop, batch_size))
        if not starts:
            return
        with ThreadPoolExecutor(1) as pool:
            pending = pool.submit(self.batch, order[:batch_size], threads)
            for k, lo in enumerate(starts):
                current = pending.result()
                if k + 1 < len(starts):
                    nxt = starts[k + 1]
                    pending = pool.submit(self.batch, order[nxt:nxt + batch_size], threads)
                yield current

    def locate(self, i):
        """(demo name, step n) of window i."""
        return self._open().locate(int(i))

    def gesture_of(self, i):
        return self._open().gesture_of(int(i))

    def torch(self):
        """A torch.utils.data.Dataset of single windows (rgb, occupancy, tau, deltas tensors)."""
        from .torch_net import WindowDataset
        return WindowDataset(self)

    def torch_batches(self, batch_size=32, shuffle=True, seed=0, drop_last=True, threads=2):
        """One epoch of (rgb, occupancy, tau, deltas) tensor batches from batch(): what a
        training loop iterates (several times faster than a DataLoader over torch()); with input
        channels a fifth tensor, the inputs (B, k, input_dim)."""
        import torch
        for b in self.batches(batch_size, shuffle, seed, drop_last, threads):
            out = (torch.from_numpy(b["rgb"]), torch.from_numpy(b["occupancy"]),
                   torch.from_numpy(b["tau"]), torch.from_numpy(b["deltas"]))
            # with input channels a fifth tensor (B, k, input_dim)
            yield out + (torch.from_numpy(b["inputs"]),) if b["inputs"].shape[2] > 0 else out
