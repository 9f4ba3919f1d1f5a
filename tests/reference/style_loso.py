"""The style classifier's leave-one-song-out, again with scikit-learn.

Usage: python style_loso.py [SONGS_CSV]

Reads the songs' rhythm signatures (default assets/styles/songs.csv, which
`dance2gltf analyze-styles --write` makes) and classifies each song with a
multinomial logistic regression on standardised inputs trained on the
other songs, two ways:

  plain   at C = 0.3, the regularisation the shipped classifier uses;
  nested  with C picked, inside each fold, among 0.01 to 10 by the
          leave-one-out count on that fold's other songs alone, so that the
          left-out song has no say in C either.

Prints each song picked wrongly and the count right. The interpreter needs
numpy and scikit-learn (the librosa venv of tests/setup/librosa.sh has
both). The nested count takes about two minutes on two cores.
"""

import csv
import pathlib
import sys
import warnings

import numpy as np
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

SHIPPED_C = 0.3
CHOICES = [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0]


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))[1:]
    names = [r[0] for r in rows]
    styles = np.array([r[1] for r in rows])
    signatures = np.array([[float(v) for v in r[2:]] for r in rows])
    return names, styles, signatures


def fit(x, y, c):
    model = make_pipeline(StandardScaler(), LogisticRegression(C=c, max_iter=5000))
    return model.fit(x, y)


def left_out(x, y, c):
    """The style picked for each song by a model of the others."""
    picked = []
    for i in range(len(y)):
        rest = np.arange(len(y)) != i
        picked.append(fit(x[rest], y[rest], c).predict(x[i : i + 1])[0])
    return np.array(picked)


def nested(x, y):
    """The style picked for each song, C chosen without it; and the Cs."""
    picked, chosen = [], []
    for i in range(len(y)):
        rest = np.arange(len(y)) != i
        counts = [(left_out(x[rest], y[rest], c) == y[rest]).sum() for c in CHOICES]
        c = CHOICES[int(np.argmax(counts))]
        chosen.append(c)
        picked.append(fit(x[rest], y[rest], c).predict(x[i : i + 1])[0])
    return np.array(picked), chosen


def report(what, names, styles, picked):
    for name, style, p in zip(names, styles, picked):
        if style != p:
            print(f"{what}: {name} ({style}) picked as {p}")
    print(f"{what}: {(picked == styles).sum()} of {len(styles)} right")


def main():
    warnings.filterwarnings("ignore")
    root = pathlib.Path(__file__).resolve().parents[2]
    path = sys.argv[1] if len(sys.argv) > 1 else root / "assets" / "styles" / "songs.csv"
    names, styles, signatures = read(path)
    report(f"plain, C = {SHIPPED_C}", names, styles, left_out(signatures, styles, SHIPPED_C))
    picked, chosen = nested(signatures, styles)
    report("nested", names, styles, picked)
    counts = ", ".join(f"{c}: {chosen.count(c)}" for c in CHOICES if chosen.count(c))
    print(f"nested: C chosen per fold ({counts})")


if __name__ == "__main__":
    main()
