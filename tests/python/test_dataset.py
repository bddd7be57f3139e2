"""gesture2path.Dataset: the windows of `gesture2path train`, checked against an independent
reading of the same HDF5 file with h5py and the sampler's documented rule (g2p/data/sampler.h),
and the torch adapter feeding the Python network."""
import h5py
import numpy as np
import pytest
import torch

import gesture2path as g2p
from gesture2path import torch_net


def expected_window(path, demo, n, k, l):
    """The window at step n of `demo`, from h5py: history clamped at 0, deltas rotated into the
    robot frame at n, zero after the last pose, tau = R_n^T (g_n - p_n)."""
    with h5py.File(path, "r") as f:
        d = f["data"][demo]
        pose, goal = d["obs/pose"][()], d["obs/goal"][()]
        hist = [max(0, i) for i in range(n - k + 1, n + 1)]
        rgb = d["obs/rgb"][()][hist]
        occ = d["obs/occupancy"][()][hist]
    T = len(pose)
    c, s = np.cos(pose[n, 2]), np.sin(pose[n, 2])
    rot_t = np.array([[c, s], [-s, c]])  # R(theta_n)^T
    deltas = np.zeros((l, 2))
    for i in range(l):
        a, b = n + i, n + i + 1
        if b < T:
            deltas[i] = rot_t @ (pose[b, :2] - pose[a, :2])
    tau = rot_t @ (goal[n] - pose[n, :2])
    return rgb, occ, tau.astype(np.float32), deltas.astype(np.float32)


@pytest.fixture(scope="module")
def split_dataset(tmp_path_factory):
    from conftest import run_cli
    path = tmp_path_factory.mktemp("ds") / "two.h5"
    run_cli("collect", "--out", str(path), "--set", "collect.counts.left=2",
            "--set", "collect.counts.circle=2", "--set", "collect.counts.right=0",
            "--set", "collect.counts.follow=0", "--set", "collect.counts.none=0",
            "--set", "collect.valid_fraction=0.5")
    return str(path)


def test_windows_match_the_documented_sampler(split_dataset):
    ds = g2p.Dataset(split_dataset, split="train", k=10, l=10)
    with h5py.File(split_dataset, "r") as f:
        train = sorted(x.decode() for x in f["mask/train"][()])
        lengths = {d: len(f["data"][d]["obs/pose"]) for d in train}
    assert sorted(ds.demos) == train and len(train) == 2
    assert len(ds) == sum(lengths.values())  # pad_end: one window per step
    first = ds.demos[0]
    picks = [0, 3, 9, 10, lengths[first] - 5, lengths[first] - 1, lengths[first], len(ds) - 1]
    for i in picks:
        demo, n = ds.locate(i)
        w = ds[i]
        rgb, occ, tau, deltas = expected_window(split_dataset, demo, n, 10, 10)
        assert w["rgb"].shape == (10, 64, 64, 3) and w["rgb"].dtype == np.uint8
        assert w["occupancy"].dtype == np.int8 and w["deltas"].shape == (10, 2)
        np.testing.assert_array_equal(w["rgb"], rgb)
        np.testing.assert_array_equal(w["occupancy"], occ)
        np.testing.assert_allclose(w["tau"], tau, atol=1e-5)
        np.testing.assert_allclose(w["deltas"], deltas, atol=1e-6)
        assert w["gesture"] == ds.gesture_of(i)
    # window order: by demo, then step
    assert ds.locate(lengths[first]) == (ds.demos[1], 0)
    with pytest.raises(IndexError):
        ds[len(ds)]


def test_split_and_gesture_selection(split_dataset):
    valid = g2p.Dataset(split_dataset, split="valid")
    train = g2p.Dataset(split_dataset, split="train")
    assert not set(valid.demos) & set(train.demos)
    left = g2p.Dataset(split_dataset, split="all", gestures=["left"])
    assert len(left.demos) == 2 and all(left.gesture_of(i) == "left" for i in (0, len(left) - 1))
    with pytest.raises(g2p.Error, match="split"):
        g2p.Dataset(split_dataset, split="test")


def test_torch_adapter_batches_feed_the_network(split_dataset):
    ds = g2p.Dataset(split_dataset, split="train", k=4, l=5)
    tds = ds.torch()
    loader = torch.utils.data.DataLoader(tds, batch_size=8, shuffle=True, num_workers=2,
                                         generator=torch.Generator().manual_seed(0))
    rgb, grid, tau, deltas = next(iter(loader))
    assert rgb.shape == (8, 4, 64, 64, 3) and rgb.dtype == torch.uint8
    assert grid.shape == (8, 4, 64, 64) and grid.dtype == torch.int8
    assert tau.shape == (8, 2) and deltas.shape == (8, 5, 2)
    # the same values as the Dataset's own windows
    r0, g0, t0, d0 = tds[7]
    np.testing.assert_array_equal(r0.numpy(), ds[7]["rgb"])
    net = torch_net.Gesture2PathNet(k=4, l=5, image_size=64, grid_size=64)
    opt = torch.optim.Adam(net.parameters(), 1e-3)
    loss = ((net(rgb, grid, tau) - deltas) ** 2).sum((1, 2)).mean()
    loss.backward()
    opt.step()
    assert torch.isfinite(loss)


def test_batches_stack_the_single_windows(split_dataset):
    ds = g2p.Dataset(split_dataset, split="train", k=4, l=5)
    idx = [5, 0, len(ds) - 1, 17]
    b = ds.batch(idx, threads=2)
    assert b["rgb"].shape == (4, 4, 64, 64, 3) and b["deltas"].shape == (4, 5, 2)
    for j, i in enumerate(idx):
        w = ds[i]
        np.testing.assert_array_equal(b["rgb"][j], w["rgb"])
        np.testing.assert_array_equal(b["occupancy"][j], w["occupancy"])
        np.testing.assert_array_equal(b["tau"][j], w["tau"])
        np.testing.assert_array_equal(b["deltas"][j], w["deltas"])
    # one epoch: every window once (drop_last off), in a seeded order
    seen = []
    for rgb, grid, tau, deltas in ds.torch_batches(64, seed=3, drop_last=False):
        assert rgb.dtype == torch.uint8 and rgb.shape[1:] == (4, 64, 64, 3)
        seen.append(tau)
    assert sum(len(t) for t in seen) == len(ds)
    again = torch.cat([t for _, _, t, _ in ds.torch_batches(64, seed=3, drop_last=False)])
    assert torch.equal(torch.cat(seen), again)
    with pytest.raises(IndexError):
        ds.batch([0, len(ds)])


def test_missing_and_corrupt_files_are_clear_errors(tmp_path):
    with pytest.raises(g2p.Error, match="nothere.h5"):
        g2p.Dataset(str(tmp_path / "nothere.h5"))
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not an hdf5 file at all" * 100)
    with pytest.raises(g2p.Error, match="bad.h5"):
        g2p.Dataset(str(bad))
