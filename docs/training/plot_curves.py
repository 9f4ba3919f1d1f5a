"""Plots the loss curves that `dance2gltf train --curve FILE.csv` wrote.

usage: python plot_curves.py OUT.png LABEL=FILE.csv [LABEL=FILE.csv ...]

Left: the training loss (Eq. 9, plus the dynamics term where the run had
one; Eq. 8 for the plain LSTM) against steps. Middle: the motion loss (Eq. 8)
alone, which all runs share. Right: the validation metric (Eq. 10 per frame,
cm) where it was measured.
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
    pred = [float(r["pred"]) for r in rows]
    val = [(int(r["step"]), float(r["validation_cm"])) for r in rows if r["validation_cm"]]
    return steps, loss, pred, val


def main():
    out, runs = sys.argv[1], sys.argv[2:]
    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(15, 5))
    for run in runs:
        label, path = run.split("=", 1)
        steps, loss, pred, val = read(path)
        left.plot(steps, loss, label=label, linewidth=1)
        middle.plot(steps, pred, label=label, linewidth=1)
        if val:
            right.plot([s for s, _ in val], [v for _, v in val], marker="o", label=label)
    left.set_xlabel("training step")
    left.set_ylabel("loss (Eq. 9, + dynamics)")
    left.set_title("training loss")
    middle.set_xlabel("training step")
    middle.set_ylabel("motion loss (Eq. 8)")
    middle.set_title("motion loss")
    right.set_xlabel("training step")
    right.set_ylabel("Eq. 10 per frame (cm)")
    right.set_title("validation")
    # One legend for the three panels, below them, so that it hides no curve.
    handles, labels = left.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(4, len(labels)))
    rows = (len(labels) + 3) // 4
    fig.tight_layout(rect=(0, 0.07 * rows, 1, 1))
    fig.savefig(out, dpi=100)


if __name__ == "__main__":
    main()
