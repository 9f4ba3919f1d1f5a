"""Plots the loss curves that `dance2gltf train --curve FILE.csv` wrote.

usage: python plot_curves.py OUT.png LABEL=FILE.csv [LABEL=FILE.csv ...]

Left: the training loss (Eq. 9; Eq. 8 for the plain LSTM) against steps.
Right: the validation metric (Eq. 10 per frame, cm) where it was measured.
"""

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    rows = list(csv.DictReader(open(path)))
    steps = [int(r["step"]) for r in rows]
    loss = [float(r["loss"]) for r in rows]
    val = [(int(r["step"]), float(r["validation_cm"])) for r in rows if r["validation_cm"]]
    return steps, loss, val


def main():
    out, runs = sys.argv[1], sys.argv[2:]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    for run in runs:
        label, path = run.split("=", 1)
        steps, loss, val = read(path)
        left.plot(steps, loss, label=label, linewidth=1)
        if val:
            right.plot([s for s, _ in val], [v for _, v in val], marker="o", label=label)
    left.set_xlabel("training step")
    left.set_ylabel("loss (Eq. 9)")
    left.set_title("training loss")
    left.legend()
    right.set_xlabel("training step")
    right.set_ylabel("Eq. 10 per frame (cm)")
    right.set_title("validation")
    right.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=100)


if __name__ == "__main__":
    main()
