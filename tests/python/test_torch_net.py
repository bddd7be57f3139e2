"""Networks across the language boundary: a C++ checkpoint's weights in the Python network give
the C++ network's outputs, and a Python network exported as TorchScript gives its own outputs
inside the C++ Predictor and drives the C++ Gesture2PathPolicy."""
import json

import numpy as np
import pytest
import torch

import gesture2path as g2p
from gesture2path import torch_net

# float32 convolutions summed in different orders (oneDNN in C++, the same library from Python
# but possibly other kernels and thread splits): agreement to 1e-5 m on deltas of ~0.01-0.1 m
ATOL = 1e-5

SMALL = {"k": 4, "l": 5, "image_size": 32, "grid_size": 32, "rgb_channels": [8, 16],
         "grid_channels": [4, 8], "embed_dim": 16, "hidden": 32}


def random_inputs(shape, seed, batch=None):
    rng = np.random.default_rng(seed)
    k, s, g = shape["k"], shape["image_size"], shape["grid_size"]
    lead = (batch,) if batch else ()
    rgb = rng.integers(0, 256, size=lead + (k, s, s, 3), dtype=np.uint8)
    grid = rng.choice(np.array([0, 100, -1], dtype=np.int8), size=lead + (k, g, g))
    tau = rng.normal(0, 3, size=lead + (2,)).astype(np.float32)
    return rgb, grid, tau


def python_predict(net, rgb, grid, tau):
    with torch.no_grad():
        out = net(torch.from_numpy(rgb)[None], torch.from_numpy(grid)[None],
                  torch.from_numpy(tau)[None])
    return out[0].numpy()


@pytest.mark.parametrize("net_config", [SMALL, {}, dict(SMALL, gesture_classes=5),
                                        dict(SMALL, gesture_classes=5, answer_heads=True)],
                         ids=["small", "default64", "gesture_head", "answer_heads"])
def test_cpp_checkpoint_in_python_gives_the_cpp_outputs(tmp_path, net_config):
    path = str(tmp_path / "random.pt")
    g2p._core.write_random_checkpoint(path, json.dumps(net_config), 3)
    net = torch_net.from_checkpoint(path)
    cpp = g2p.Predictor(path)
    assert cpp.shape["k"] == net.k and cpp.shape["l"] == net.l
    # non-trivial normalization so that the buffers matter
    for i in range(3):
        rgb, grid, tau = random_inputs(cpp.shape, seed=i)
        a = cpp.predict(rgb, grid, tau)
        b = python_predict(net, rgb, grid, tau)
        assert a.shape == b.shape == (net.l, 2)
        np.testing.assert_allclose(b, a, atol=ATOL, rtol=0)
        assert np.abs(a).max() > 1e-4, "outputs are ~0: the comparison would prove nothing"
    if net.gesture_classes:
        # the auxiliary head's weights came across too, and the deltas beside it are forward's
        with torch.no_grad():
            t = [torch.from_numpy(x)[None] for x in (rgb, grid, tau)]
            deltas, logits = net.forward_with_gesture(*t)
        assert logits.shape == (1, 5) and torch.equal(deltas, net(*t))
        if net.answer_heads:
            # forward is the head the gesture head names, one of five different sets
            with torch.no_grad():
                answers = net.answers(net.features(*t))
            assert answers.shape == (1, 5, net.l, 2)
            assert torch.equal(deltas[0], answers[0, int(logits.argmax())])
            assert not torch.equal(answers[0, 0], answers[0, 1])
            # the C++ Predictor gives every head and the logits too; predict is the named head
            cpp_answers, cpp_logits = cpp.predict_answers(rgb, grid, tau)
            assert cpp.answer_classes == 5 and cpp_answers.shape == (5, net.l, 2)
            np.testing.assert_allclose(cpp_answers, answers[0].numpy(), atol=ATOL, rtol=0)
            np.testing.assert_allclose(cpp_logits, logits[0].numpy(), atol=ATOL, rtol=0)
            np.testing.assert_array_equal(a, cpp_answers[int(np.argmax(cpp_logits))])
        else:
            assert cpp.answer_classes == 0
            with pytest.raises(g2p.Error, match="needs a checkpoint with answer heads"):
                cpp.predict_answers(rgb, grid, tau)
        ts = str(tmp_path / "headed.ts")
        torch_net.export(net, ts)  # scripts (the answer heads' pick included)
        np.testing.assert_allclose(g2p.Predictor(ts).predict(rgb, grid, tau), a, atol=ATOL, rtol=0)
    else:
        with pytest.raises(ValueError, match="no gesture head"):
            net.forward_with_gesture(*[torch.from_numpy(x)[None] for x in (rgb, grid, tau)])


def test_torchscript_export_runs_in_cpp_with_the_python_outputs(tmp_path):
    torch.manual_seed(0)
    net = torch_net.Gesture2PathNet(**SMALL)
    net.set_stats([0.4, 0.45, 0.5], [0.2, 0.25, 0.3], 0.3, 0.4, [2.0, 0.1], [1.5, 1.0],
                  np.linspace(0.01, 0.1, 10), np.full(10, 0.05))
    path = str(tmp_path / "mine.ts")
    torch_net.export(net, path, epoch=3)
    assert g2p._core.is_torchscript_model(path)
    module, meta = torch_net.load_exported(path)
    assert meta["format"] == torch_net.FORMAT and meta["net"]["k"] == 4 and meta["epoch"] == 3
    cpp = g2p.Predictor(path)
    assert cpp.shape == {"k": 4, "l": 5, "image_size": 32, "grid_size": 32, "inputs": [],
                         "input_dim": 0}
    net.eval()
    for i in range(3):
        rgb, grid, tau = random_inputs(cpp.shape, seed=10 + i)
        a = cpp.predict(rgb, grid, tau)
        b = python_predict(net, rgb, grid, tau)
        np.testing.assert_allclose(a, b, atol=ATOL, rtol=0)
        with torch.no_grad():
            c = module(torch.from_numpy(rgb)[None], torch.from_numpy(grid)[None],
                       torch.from_numpy(tau)[None])[0].numpy()
        np.testing.assert_allclose(c, b, atol=ATOL, rtol=0)


def test_cpp_checkpoint_round_trips_through_python_export(tmp_path):
    # C++ weights -> Python -> TorchScript -> C++ Predictor: the original outputs
    path = str(tmp_path / "c.pt")
    g2p._core.write_random_checkpoint(path, json.dumps(SMALL), 9)
    ts = str(tmp_path / "c.ts")
    torch_net.export(torch_net.from_checkpoint(path), ts)
    a, b = g2p.Predictor(path), g2p.Predictor(ts)
    rgb, grid, tau = random_inputs(a.shape, seed=5)
    np.testing.assert_allclose(b.predict(rgb, grid, tau), a.predict(rgb, grid, tau), atol=ATOL,
                               rtol=0)


def test_exported_network_drives_the_cpp_policy(tmp_path):
    env = g2p.Env(overrides={"policy.max_episode_s": 3.0})
    c = env.config
    torch.manual_seed(1)
    net = torch_net.Gesture2PathNet(k=10, l=10, image_size=c.image_size, grid_size=c.grid_size)
    path = str(tmp_path / "net.ts")
    torch_net.export(net, path)
    pol = g2p.Gesture2PathPolicy(path, env)
    obs, info = env.reset(seed=1, options={"gesture": "left"})
    pol.reset(obs, info)
    predictions = 0
    while True:
        obs, r, term, trunc, info = env.step(pol.act(obs))
        predictions += pol.record["predicted"]
        if term or trunc:
            break
    assert predictions >= 2, "the network never predicted"
    assert not pol.record["fallback"] or pol.record["reason"]


def test_bad_torchscript_files_are_clear_errors(tmp_path):
    net = torch_net.Gesture2PathNet(**SMALL)
    # a meta whose l does not match the network's output: caught at load, not at the first step
    # (a wrong image size is not detectable: the adaptive pooling accepts any size; export()
    # writes the meta from the network's own config)
    path = str(tmp_path / "wrong.ts")
    scripted = torch.jit.script(net.eval())
    meta = {"format": torch_net.FORMAT, "net": dict(net.config, l=7)}
    torch.jit.save(scripted, path, _extra_files={torch_net.META_FILE: json.dumps(meta)})
    with pytest.raises(g2p.Error, match="wrong.ts"):
        g2p.Predictor(path)
    bad = str(tmp_path / "bad_meta.ts")
    torch.jit.save(scripted, bad, _extra_files={torch_net.META_FILE: "{not json"})
    with pytest.raises(g2p.Error, match="not JSON"):
        g2p.Predictor(bad)
    truncated = str(tmp_path / "truncated.ts")
    torch_net.export(net, truncated)
    data = open(truncated, "rb").read()
    open(truncated, "wb").write(data[: len(data) // 2])
    with pytest.raises(g2p.Error, match="truncated.ts"):
        g2p.Predictor(truncated)
    ok = str(tmp_path / "ok.ts")
    torch_net.export(net, ok)
    with pytest.raises(ValueError, match="rgb must be"):
        g2p.Predictor(ok).predict(np.zeros((1, 2, 3), np.uint8), np.zeros((4, 32, 32), np.int8),
                                  [0, 0])
