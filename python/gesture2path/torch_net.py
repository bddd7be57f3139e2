"""The Gesture2Path network in PyTorch, layer for layer the C++ one (src/model/net.cc, paper
Fig. 3), so that weights cross the language boundary both ways:

    net = from_checkpoint("runs/circle/best.pt")      # a C++ checkpoint's weights, in Python
    net = Gesture2PathNet(k=10, l=10, image_size=64, grid_size=64)   # or a new one
    ... train it on gesture2path.Dataset(...).torch() ...
    export(net, "mine.ts")    # TorchScript; the C++ Gesture2PathPolicy and `study` load it

forward(rgb uint8 (B, k, H, W, 3), grid int8 (B, k, G, G), tau float (B, 2)[, inputs float
(B, k, input_dim): the observation channels of NetConfig.inputs]) -> float (B, l, 2)
deltas in metres, in the robot frame at the newest frame: the same signature and normalization
buffers as the C++ net (pixel * rgb_scale + rgb_offset per channel; grid free 0 / occupied 1 /
unknown 0.5, then (x - grid_mean) / grid_std; (tau - tau_mean) / tau_std; outputs
z * delta_std + delta_mean). Equivalence with the C++ net on the same weights and inputs is
tested (tests/python/test_torch_net.py).
"""

import json
import os
from typing import Optional

import torch
from torch import nn
import torch.nn.functional as F

from . import _core

# glibc mmaps every block over its threshold and unmaps it on free, so each training step's large
# activations get fresh, page-faulted memory; keeping them in the heap (what the C++ trainer
# does, docs/BENCHMARKS.md) makes a 64x64 training step 2.3x faster here. Process-wide; set
# G2P_NO_TUNE_MALLOC=1 before importing to keep glibc's defaults.
if not os.environ.get("G2P_NO_TUNE_MALLOC"):
    _core.tune_malloc()

FORMAT = "gesture2path-torchscript-v1"
META_FILE = "g2p_meta.json"

#: The C++ NetConfig's fields and defaults (g2p/model/config.h).
NET_DEFAULTS = {
    "k": 10, "l": 10, "image_size": 64, "grid_size": 64,
    "rgb_channels": [16, 32, 48], "grid_channels": [8, 16, 32],
    "rgb_patch": 0, "grid_patch": 0, "pool_depth": 2, "pool_size": 4,
    "embed_dim": 64, "hidden": 256, "blind": False, "inputs": [], "input_dim": 0,
    "gesture_classes": 0, "answer_heads": False,
}


def resolved_patch(patch, size):
    """The stem patch the C++ net uses (ResolvedPatch): `patch`, or the largest power of two
    >= 4 that is <= max(4, size / 32) and divides size."""
    if patch > 0:
        return patch
    p = 4
    while p * 2 <= size // 32 and size % (p * 2) == 0:
        p *= 2
    return p


class ConvBranch(nn.Module):
    """A 1xPxP stride-P patch stem, then 3x4x4 stride-2 convolutions (ReLU after each), adaptive
    average pooling to pool_depth x pool_size x pool_size, flatten, Linear to embed_dim."""

    def __init__(self, in_channels, channels, patch, size, pool_depth, pool_size, embed_dim):
        super().__init__()
        if size % patch != 0:
            raise ValueError(f"patch {patch} does not divide input size {size}")
        convs = [nn.Conv3d(in_channels, channels[0], (1, patch, patch), stride=(1, patch, patch))]
        for i in range(1, len(channels)):
            convs.append(nn.Conv3d(channels[i - 1], channels[i], (3, 4, 4), stride=(2, 2, 2),
                                   padding=(1, 1, 1)))
        self.convs = nn.ModuleList(convs)
        self.pool = (pool_depth, pool_size, pool_size)
        self.proj = nn.Linear(channels[-1] * pool_depth * pool_size * pool_size, embed_dim)

    def forward(self, x):
        for conv in self.convs:
            x = F.relu(conv(x))
        x = F.adaptive_avg_pool3d(x, self.pool)
        return self.proj(x.flatten(1))


class InputBranch(nn.Module):
    """The observation channels (B, k, input_dim), standardized, through Linear to embed_dim and
    added to the other embeddings (the C++ net's input_proj, input_mean, input_std)."""

    def __init__(self, k, input_dim, embed_dim):
        super().__init__()
        self.k, self.input_dim = k, input_dim
        self.proj = nn.Linear(k * input_dim, embed_dim)
        self.register_buffer("mean", torch.zeros(1, 1, input_dim))
        self.register_buffer("std", torch.ones(1, 1, input_dim))

    def forward(self, inputs: Optional[torch.Tensor], z):
        if inputs is None:
            raise ValueError("the network reads input channels: pass inputs (B, k, input_dim)")
        x = (inputs.to(torch.float32) - self.mean) / self.std
        return z + self.proj(x.flatten(1))


class NoInputs(nn.Module):
    """The input branch of a network without input channels (the paper's)."""

    def forward(self, inputs: Optional[torch.Tensor], z):
        return z


class NoGestureHead(nn.Module):
    """The gesture head of a network without one (the paper's): no weights; never called."""

    def forward(self, h):
        return h


class Gesture2PathNet(nn.Module):
    def __init__(self, **config):
        super().__init__()
        unknown = set(config) - set(NET_DEFAULTS)
        if unknown:
            raise ValueError(f"unknown network settings {sorted(unknown)}")
        c = dict(NET_DEFAULTS, **config)
        self.config = c
        self.k, self.l, self.blind = int(c["k"]), int(c["l"]), bool(c["blind"])
        common = dict(pool_depth=c["pool_depth"], pool_size=c["pool_size"],
                      embed_dim=c["embed_dim"])
        self.rgb_branch = ConvBranch(3, c["rgb_channels"],
                                     resolved_patch(c["rgb_patch"], c["image_size"]),
                                     c["image_size"], **common)
        self.grid_branch = ConvBranch(1, c["grid_channels"],
                                      resolved_patch(c["grid_patch"], c["grid_size"]),
                                      c["grid_size"], **common)
        self.tau_proj = nn.Linear(2, c["embed_dim"])
        self.fc1 = nn.Linear(c["embed_dim"], c["hidden"])
        self.fc2 = nn.Linear(c["hidden"], c["hidden"])
        # answer heads: one set of l deltas per gesture class, the gesture head picks one
        self.answer_heads = bool(c["answer_heads"])
        if self.answer_heads and int(c["gesture_classes"]) < 2:
            raise ValueError("answer_heads needs gesture_classes >= 2 (the head that picks)")
        self.heads = int(c["gesture_classes"]) if self.answer_heads else 1
        self.fc3 = nn.Linear(c["hidden"], self.l * 2 * self.heads)
        self.input_dim = int(c["input_dim"])
        if bool(c["inputs"]) != (self.input_dim > 0):
            raise ValueError("inputs and input_dim go together (input_dim: their values per step)")
        self.input_branch = (InputBranch(self.k, self.input_dim, c["embed_dim"])
                             if self.input_dim > 0 else NoInputs())
        # the auxiliary head naming the window's gesture (train.gesture_head_weight; training
        # only: the policy reads the deltas)
        self.gesture_classes = int(c["gesture_classes"])
        self.gesture_head = (nn.Linear(c["hidden"], self.gesture_classes)
                             if self.gesture_classes > 0 else NoGestureHead())
        self.register_buffer("rgb_scale", torch.full((1, 3, 1, 1, 1), 1.0 / 255.0))
        self.register_buffer("rgb_offset", torch.zeros(1, 3, 1, 1, 1))
        self.register_buffer("grid_mean", torch.zeros(1))
        self.register_buffer("grid_std", torch.ones(1))
        self.register_buffer("tau_mean", torch.zeros(1, 2))
        self.register_buffer("tau_std", torch.ones(1, 2))
        self.register_buffer("delta_mean", torch.zeros(1, self.l * 2))
        self.register_buffer("delta_std", torch.ones(1, self.l * 2))

    def normalize_rgb(self, rgb):
        # multiply, then add, in float, per channel (the C++ net's order: the same values)
        x = rgb.to(torch.float32) * self.rgb_scale.view(1, 1, 1, 1, 3)
        x = x + self.rgb_offset.view(1, 1, 1, 1, 3)
        return x.permute(0, 4, 1, 2, 3).contiguous()

    def normalize_grid(self, grid):
        v = (grid >= 50).to(torch.float32) + (grid < 0).to(torch.float32) * 0.5
        return ((v - self.grid_mean) / self.grid_std).unsqueeze(1)

    def features(self, rgb, grid, tau, inputs: Optional[torch.Tensor] = None):
        """The second dense layer's output: what the delta layer and the gesture head read."""
        rgb_n = self.normalize_rgb(rgb)
        grid_n = self.normalize_grid(grid)
        if self.blind:
            rgb_n = torch.zeros_like(rgb_n)
            grid_n = torch.zeros_like(grid_n)
        z = (self.rgb_branch(rgb_n) + self.grid_branch(grid_n)
             + self.tau_proj((tau.to(torch.float32) - self.tau_mean) / self.tau_std))
        z = self.input_branch(inputs, z)
        z = F.relu(self.fc1(z))
        return F.relu(self.fc2(z))

    def answers(self, h):
        """Every answer head's deltas (B, heads, l, 2) metres from the features `h`."""
        z = self.fc3(h).view(-1, self.heads, self.l * 2)
        return (z * self.delta_std.unsqueeze(1) + self.delta_mean.unsqueeze(1)).view(
            -1, self.heads, self.l, 2)

    def deltas(self, h):
        if self.answer_heads:
            # the set the gesture head names (the C++ net's forward)
            pick = self.gesture_head(h).argmax(1)
            return self.answers(h)[torch.arange(h.shape[0]), pick]
        return self.answers(h)[:, 0]

    def forward(self, rgb, grid, tau, inputs: Optional[torch.Tensor] = None):
        return self.deltas(self.features(rgb, grid, tau, inputs))

    @torch.jit.unused
    def forward_with_gesture(self, rgb, grid, tau, inputs: Optional[torch.Tensor] = None):
        """(deltas (B, l, 2), the gesture head's logits (B, classes)) of a net built with
        gesture_classes > 0 (train.gesture_head_weight)."""
        if self.gesture_classes == 0:
            raise ValueError("the network has no gesture head (gesture_classes 0)")
        h = self.features(rgb, grid, tau, inputs)
        return self.deltas(h), self.gesture_head(h)

    def set_stats(self, rgb_mean, rgb_std, grid_mean, grid_std, tau_mean, tau_std,
                  delta_mean=None, delta_std=None, input_mean=None, input_std=None):
        """The normalization from data statistics, as the C++ SetStats computes it (rgb in
        [0, 1] units)."""
        with torch.no_grad():
            for ch in range(3):
                self.rgb_scale.view(-1)[ch] = 1.0 / (255.0 * float(rgb_std[ch]))
                self.rgb_offset.view(-1)[ch] = -float(rgb_mean[ch]) / float(rgb_std[ch])
            self.grid_mean.fill_(float(grid_mean))
            self.grid_std.fill_(float(grid_std))
            self.tau_mean.copy_(torch.as_tensor(tau_mean, dtype=torch.float32).view(1, 2))
            self.tau_std.copy_(torch.as_tensor(tau_std, dtype=torch.float32).view(1, 2))
            if delta_mean is not None:
                self.delta_mean.copy_(torch.as_tensor(delta_mean, dtype=torch.float32).view(1, -1))
            if delta_std is not None:
                self.delta_std.copy_(torch.as_tensor(delta_std, dtype=torch.float32).view(1, -1))
            if input_mean is not None:
                self.input_branch.mean.copy_(
                    torch.as_tensor(input_mean, dtype=torch.float32).view(1, 1, -1))
            if input_std is not None:
                self.input_branch.std.copy_(
                    torch.as_tensor(input_std, dtype=torch.float32).view(1, 1, -1))


def _cpp_name(name):
    # C++ registers the branch convolutions as conv0, conv1, ...; here they are convs.0, ...;
    # its input_proj, input_mean and input_std are input_branch.proj, .mean and .std here
    for cpp, py in (("input_proj.", "input_branch.proj."), ("input_mean", "input_branch.mean"),
                    ("input_std", "input_branch.std")):
        if name.startswith(cpp):
            return py + name[len(cpp):]
    parts = name.split(".")
    out = []
    for p in parts:
        if p.startswith("conv") and p[4:].isdigit():
            out += ["convs", p[4:]]
        else:
            out.append(p)
    return ".".join(out)


def from_checkpoint(path):
    """A C++ checkpoint (`gesture2path train`'s best.pt / last.pt) as a Python Gesture2PathNet,
    weights and normalization buffers included, in eval mode."""
    archive = torch.jit.load(path, map_location="cpu")
    try:
        fmt = bytes(archive.g2p_format.numpy()).decode()
        config = json.loads(bytes(archive.g2p_net_config.numpy()).decode())
    except AttributeError as e:
        raise ValueError(f"'{path}' is not a gesture2path checkpoint (no g2p_format entry)") from e
    if fmt != "gesture2path-checkpoint-v1":
        raise ValueError(f"'{path}' has format '{fmt}', expected gesture2path-checkpoint-v1")
    net = Gesture2PathNet(**config)
    state = {}
    for name, t in list(archive.net.named_parameters()) + list(archive.net.named_buffers()):
        state[_cpp_name(name)] = t.detach().clone()
    net.load_state_dict(state, strict=True)
    return net.eval()


def export(net, path, epoch=0, best_val_l2=0.0):
    """Saves `net` as TorchScript with the meta file the C++ Predictor reads (its NetConfig).
    The file loads in the C++ Gesture2PathPolicy (`gesture2path run --model`, `study`)."""
    was_training = net.training
    net.eval()
    scripted = torch.jit.script(net)
    meta = {"format": FORMAT, "net": dict(net.config), "epoch": int(epoch),
            "best_val_l2": float(best_val_l2)}
    torch.jit.save(scripted, path, _extra_files={META_FILE: json.dumps(meta)})
    net.train(was_training)
    return path


def load_exported(path):
    """A TorchScript file written by export() (a ScriptModule) and its meta dict."""
    extra = {META_FILE: ""}
    module = torch.jit.load(path, map_location="cpu", _extra_files=extra)
    return module, json.loads(extra[META_FILE])


class WindowDataset(torch.utils.data.Dataset):
    """gesture2path.Dataset as tensors for a DataLoader: (rgb uint8 (k, H, W, 3), grid int8
    (k, G, G), tau float32 (2,), deltas float32 (l, 2)) — batches feed Gesture2PathNet.forward
    directly. Workers reopen the HDF5 files, so num_workers > 0 works."""

    def __init__(self, windows):
        self.windows = windows

    def __len__(self):
        return len(self.windows)

    def __getitem__(self, i):
        w = self.windows[i]
        out = (torch.from_numpy(w["rgb"]), torch.from_numpy(w["occupancy"]),
               torch.from_numpy(w["tau"]), torch.from_numpy(w["deltas"]))
        # the input channels as a fifth tensor, when the dataset was opened with some
        return out + (torch.from_numpy(w["inputs"]),) if w["inputs"].shape[1] > 0 else out
