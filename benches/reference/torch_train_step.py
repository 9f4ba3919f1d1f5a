"""Times one training step of dance2gltf's models in PyTorch on the CPU.

The networks mirror src/model/networks.rs layer for layer: every stage is a
dense layer (ReLU) over its input concatenated with the control signal, LSTM
layers that each also read the control signal, and a linear dense output.
The loss is Eq. 9 of the paper with E_th = 0.45 plus the dynamics term of
src/model/loss.rs (weight 1), the optimiser Adam at 1e-4 (epsilon 1e-8), the
batch 20 windows of random data.

usage: python torch_train_step.py VARIANT WINDOW HIDDEN [STEPS] [THREADS]
prints one JSON line: {"variant", "window", "hidden", "threads", "median_ms", "params"}
"""

import json
import sys
import time

import torch
from torch import nn

ACOUSTIC, CONTROL, MOTION = 16, 7, 67
CODE, CODE_HIDDEN, LAYERS, BATCH, E_TH = 8, 64, 3, 20, 0.45


class Stage(nn.Module):
    def __init__(self, d_in, hidden, layers, d_out):
        super().__init__()
        self.dense_in = nn.Linear(d_in + CONTROL, hidden)
        self.lstm = nn.ModuleList(
            nn.LSTM(hidden + CONTROL, hidden, batch_first=True) for _ in range(layers)
        )
        self.dense_out = nn.Linear(hidden, d_out)

    def forward(self, x, control):
        h = torch.relu(self.dense_in(torch.cat([x, control], -1)))
        for layer in self.lstm:
            h, _ = layer(torch.cat([h, control], -1))
        return self.dense_out(h)


class Network(nn.Module):
    def __init__(self, variant, hidden):
        super().__init__()
        self.variant = variant
        if variant == "lstm":
            self.predictor = Stage(ACOUSTIC, hidden, LAYERS, MOTION)
        else:
            self.encoder = Stage(ACOUSTIC, CODE_HIDDEN, 1, CODE)
            self.decoder = Stage(CODE, CODE_HIDDEN, 1, ACOUSTIC)
            self.predictor = Stage(CODE, hidden, LAYERS, MOTION)

    def forward(self, acoustic, control):
        if self.variant == "lstm":
            return self.predictor(acoustic, control), None
        z = self.encoder(acoustic, control)
        if self.variant == "ae-mask":
            z = z * control[..., 1:2]
        return self.predictor(z, control), self.decoder(z, control)


def rms(a, b):
    return ((a - b) ** 2).mean().sqrt()


def movement(m):
    """Per window and channel: spread over time, mean absolute change, rms of the second difference."""
    spread = ((m - m.mean(1, keepdim=True)) ** 2).mean(1, keepdim=True).add(1e-6).sqrt()
    velocity = m[:, 1:] - m[:, :-1]
    accel = velocity[:, 1:] - velocity[:, :-1]
    change = velocity.abs().mean(1, keepdim=True)
    return spread, change, (accel ** 2).mean(1, keepdim=True).add(1e-6).sqrt()


def dynamics(pred, real, change_scale, accel_scale):
    (s, c, a), (rs, rc, ra) = movement(pred), movement(real)
    rms = lambda t: (t ** 2).mean().add(1e-6).sqrt()  # noqa: E731
    return rms(s - rs) + rms((c - rc) / change_scale) + rms((a - ra) / accel_scale)


def main():
    variant, window, hidden = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    steps = int(sys.argv[4]) if len(sys.argv) > 4 else 30
    threads = int(sys.argv[5]) if len(sys.argv) > 5 else 1
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    net = Network(variant, hidden)
    optim = torch.optim.Adam(net.parameters(), lr=1e-4, eps=1e-8)
    acoustic = torch.randn(BATCH, window, ACOUSTIC)
    control = torch.rand(BATCH, window, CONTROL)
    motion = torch.randn(BATCH, window, MOTION)
    scale = torch.ones(1, 1, MOTION)
    times = []
    for i in range(steps + 3):
        start = time.perf_counter()
        pred, rebuilt = net(acoustic, control)
        loss = rms(pred, motion) + dynamics(pred, motion, scale, scale)
        if rebuilt is not None:
            loss = torch.clamp(rms(rebuilt, acoustic), min=E_TH) + loss
        optim.zero_grad()
        loss.backward()
        optim.step()
        if i >= 3:
            times.append(time.perf_counter() - start)
    times.sort()
    print(json.dumps({
        "variant": variant,
        "window": window,
        "hidden": hidden,
        "threads": threads,
        "median_ms": 1000 * times[len(times) // 2],
        "params": sum(p.numel() for p in net.parameters()),
    }))


if __name__ == "__main__":
    main()
