"""gesture2path.study with a Python callable as one of the policies: the CLI's paired study
(seeds, participants, metrics, statistics, report) in-process."""
import json
import os

import numpy as np
import pytest

import gesture2path as g2p

SMALL = {"study.participants": 2, "study.workers": 2,
         "study.mpc_trials.circle": 1, "study.mpc_trials.follow": 0,
         "study.mpc_trials.left": 1, "study.mpc_trials.right": 0,
         "study.g2p_trials.circle": 1, "study.g2p_trials.follow": 0,
         "study.g2p_trials.left": 1, "study.g2p_trials.right": 0,
         "study.mpc_trials.none": 0, "study.g2p_trials.none": 0}


def trials_by(out_dir):
    rows = []
    for name in os.listdir(os.path.join(out_dir, "trials")):
        with open(os.path.join(out_dir, "trials", name)) as f:
            rows += [json.loads(line) for line in f if line.strip()]
    return rows


def test_python_callable_in_a_two_participant_study(tmp_path):
    cfg = g2p.load_config(overrides=SMALL)
    inner = g2p.MpcPolicy(cfg)
    calls = {"reset": 0, "act": 0}

    class Mine:
        """The built-in MPC driven through Python: it must reproduce the mpc trials exactly."""

        def reset(self, obs, info):
            calls["reset"] += 1
            inner.reset(obs, info)

        def __call__(self, obs):
            calls["act"] += 1
            assert obs["rgb"].dtype == np.uint8 and obs["occupancy"].dtype == np.int8
            return inner.act(obs)

    out = tmp_path / "study"
    result = g2p.study(cfg, policies={"mine": Mine()}, builtin=("mpc",), out_dir=out,
                       progress=False)
    assert result["trials"] == 8 and result["run_now"] == 8
    assert calls["reset"] == 4 and calls["act"] > 100
    rows = trials_by(out)
    mine = {(r["participant"], r["gesture"], r["trial"]): r for r in rows if r["policy"] == "mine"}
    mpc = {(r["participant"], r["gesture"], r["trial"]): r for r in rows if r["policy"] == "mpc"}
    assert mine.keys() == mpc.keys() and len(mine) == 4
    for key in mine:
        assert mine[key]["seed"] == mpc[key]["seed"]  # paired
        assert mine[key]["metrics"] == mpc[key]["metrics"]
        assert mine[key]["path"] == mpc[key]["path"]
    summary = json.load(open(out / "summary.json"))
    assert set(summary["policies"]) == {"mpc", "mine"}
    assert "mine vs MPC correct p" in result["headline"] and (out / "index.html").exists()
    assert (out / "figures").is_dir() and any(p.suffix == ".png" for p in (out / "figures").iterdir())
    # a rerun resumes: nothing left to run
    again = g2p.study(cfg, policies={"mine": Mine()}, builtin=("mpc",), out_dir=out,
                      progress=False)
    assert again["run_now"] == 0 and again["resumed"] == 8


def test_plain_function_and_errors_of_the_callable(tmp_path):
    cfg = g2p.load_config(overrides=dict(SMALL, **{"policy.max_episode_s": 2.0}))
    result = g2p.study(cfg, policies={"stop": lambda obs: (0.0, 0.0)}, builtin=(),
                       out_dir=tmp_path / "a", progress=False)
    rows = trials_by(tmp_path / "a")
    assert len(rows) == 4 and all(r["timed_out"] for r in rows)
    assert all(not r["verdict"]["goal_reached"] for r in rows)
    assert result["summary"]["trials"] == 4

    def broken(obs):
        raise KeyError("my policy broke")

    with pytest.raises(KeyError, match="my policy broke"):
        g2p.study(cfg, policies={"broken": broken}, builtin=(), out_dir=tmp_path / "b",
                  progress=False)
    with pytest.raises(ValueError, match="2 values"):
        g2p.study(cfg, policies={"bad": lambda obs: (1.0,)}, builtin=(), out_dir=tmp_path / "c",
                  progress=False)
    with pytest.raises(ValueError, match="not callable"):
        g2p.study(cfg, policies={"x": 3}, builtin=(), out_dir=tmp_path / "d")
    with pytest.raises(g2p.Error, match="built-in"):
        g2p.study(cfg, policies={"mpc": lambda obs: (0, 0)}, builtin=(), out_dir=tmp_path / "e")
    # the registry holds no leftovers: the names are free again
    g2p.study(cfg, policies={"stop": lambda obs: (0.0, 0.0)}, builtin=(),
              out_dir=tmp_path / "a", progress=False)
