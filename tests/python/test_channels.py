"""Observation channels (g2p/core/channel.h) end to end, as the sensor recipe of
docs/ARCHITECTURE.md promises: a sensor listed in sim.sensors is seen by Python, recorded
by `collect` as obs/<name>, read into windows, learned from by `train` (train.net.inputs), kept
in the checkpoint, equal in the Python network, and fed to the policy by `run`."""
import json
import subprocess

import h5py
import numpy as np
import pytest
import torch

import gesture2path as g2p
from gesture2path import torch_net
from conftest import CLI, run_cli

ODOMETRY = ["--set", "sim.sensors=[odometry]"]


@pytest.fixture(scope="module")
def odometry_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("channels")
    data = str(root / "odo.h5")
    run_cli("collect", "--out", data, *ODOMETRY, "--set", "collect.counts.left=2",
            "--set", "collect.counts.circle=0", "--set", "collect.counts.right=0",
            "--set", "collect.counts.follow=0", "--set", "collect.valid_fraction=0.5")
    # train's config is the train section: its --set keys have no "train." prefix
    run_cli("train", "--data", data, "--out", str(root / "run"), "--set", "net.inputs=[odometry]",
            "--set", "epochs=1")
    return data, str(root / "run" / "best.pt"), root


def test_env_observations_carry_the_enabled_sensors():
    env = g2p.Env(overrides={"sim.sensors": ["odometry", "bumper"]})
    obs, _ = env.reset(seed=1)
    assert obs["odometry"].dtype == np.float32 and obs["odometry"].shape == (2,)
    assert obs["bumper"].tolist() == [0.0]
    obs, *_ = env.step(np.array([0.4, 0.1]))
    np.testing.assert_allclose(obs["odometry"], obs["velocity"], rtol=1e-6)
    env.close()
    plain = g2p.Env()
    obs, _ = plain.reset(seed=1)
    assert "odometry" not in obs and "bumper" not in obs
    plain.close()


def test_collect_records_the_channel_and_windows_read_it(odometry_run):
    data, _, _ = odometry_run
    with h5py.File(data, "r") as f:
        demo = sorted(f["data"].keys())[0]
        odo = f["data"][demo]["obs/odometry"]
        assert odo.dtype == np.float32 and odo.shape[1] == 2
        assert list(odo.attrs["mirror"]) == [1.0, -1.0]
        values = odo[()]
        assert np.abs(values[:, 0]).max() > 0.2, "the robot drove: v is recorded"
    ds = g2p.Dataset(data, split="train", k=4, l=3, inputs=["odometry"])
    demo_name, n = ds.locate(10)
    w = ds[10]
    assert w["inputs"].shape == (4, 2)
    with h5py.File(data, "r") as f:
        expected = f["data"][demo_name]["obs/odometry"][()][[max(0, i) for i in range(n - 3, n + 1)]]
    np.testing.assert_array_equal(w["inputs"], expected)
    assert g2p.Dataset(data, k=4, l=3)[10]["inputs"].shape == (4, 0)


def test_the_trained_network_reads_the_channel_in_cpp_python_and_the_policy(odometry_run):
    data, best, root = odometry_run
    cpp = g2p.Predictor(best)
    assert cpp.shape["inputs"] == ["odometry"] and cpp.shape["input_dim"] == 2
    net = torch_net.from_checkpoint(best)
    rng = np.random.default_rng(0)
    s = cpp.shape
    rgb = rng.integers(0, 256, size=(s["k"], s["image_size"], s["image_size"], 3), dtype=np.uint8)
    grid = np.zeros((s["k"], s["grid_size"], s["grid_size"]), dtype=np.int8)
    tau = np.array([4.0, 0.5], dtype=np.float32)
    outs = []
    for v in (0.0, 0.9):
        inputs = np.full((s["k"], 2), v, dtype=np.float32)
        a = cpp.predict(rgb, grid, tau, inputs)
        with torch.no_grad():
            b = net(torch.from_numpy(rgb)[None], torch.from_numpy(grid)[None],
                    torch.from_numpy(tau)[None], torch.from_numpy(inputs)[None])[0].numpy()
        np.testing.assert_allclose(b, a, atol=1e-5, rtol=0)
        outs.append(a)
    assert np.abs(outs[0] - outs[1]).max() > 1e-6, "the channel does not change the prediction"
    with pytest.raises(Exception, match="reads the channels"):
        cpp.predict(rgb, grid, tau)
    # the policy gets the channel from the world: `run` with the sensor on completes
    out = root / "episode"
    run_cli("run", "--policy", "g2p", "--model", best, "--out", str(out), *ODOMETRY)
    episode = json.loads((out / "episode.json").read_text())
    assert episode["steps"], "no steps recorded"
    # a finished episode folder is not written over without --overwrite (exit 1, file unchanged)
    before = (out / "episode.json").read_bytes()
    again = subprocess.run([CLI, "run", "--policy", "mpc", "--out", str(out)], capture_output=True,
                           text=True)
    assert again.returncode == 1 and "already holds an episode" in again.stderr, again.stderr
    assert (out / "episode.json").read_bytes() == before
    run_cli("run", "--policy", "mpc", "--out", str(out), "--overwrite")
    assert json.loads((out / "episode.json").read_text())["policy"] == "mpc"
