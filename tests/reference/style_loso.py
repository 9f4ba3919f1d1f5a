"""The style classifier's leave-one-song-out, again with scikit-learn.

Usage: python style_loso.py [SONGS_CSV]

Reads the songs' rhythm signatures (default assets/styles/songs.csv, which
`dance2gltf analyze-styles --write` makes: one row per song and tempo, each
song at its own tempo and 5 % slower and faster) and classifies each song,
at each of those tempos, with a multinomial logistic regression on
standardised inputs trained on the other songs, three ways:

  plain        at C = 0.3, the regularisation the shipped classifier uses,
               trained on the other songs at every tempo (as it ships);
  own tempo    the same trained on the other songs at their own tempo
               alone (the classifier before it learned the other tempos);
  nested       as plain, with C picked, inside each fold, among 0.01 to 10
               by the leave-one-out count on that fold's other songs alone,
               so that the left-out song has no say in C either.

Prints each song picked wrongly at its own tempo and the counts right at
each tempo. The interpreter needs numpy and scikit-learn (the librosa venv
of tests/setup/librosa.sh has both). The nested count takes about ten
minutes on two cores.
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
    """Song names, the rows' song indexes, tempos, styles and signatures."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))[1:]
    names = list(dict.fromkeys(r[0] for r in rows))
    song = np.array([names.index(r[0]) for r in rows])
    played_at = np.array([float(r[2]) for r in rows])
    styles = np.array([r[1] for r in rows])
    signatures = np.array([[float(v) for v in r[3:]] for r in rows])
    return names, song, played_at, styles, signatures


def fit(x, y, c):
    model = make_pipeline(StandardScaler(), LogisticRegression(C=c, max_iter=5000))
    return model.fit(x, y)


def left_out(table, songs, c, own_tempo_only=False):
    """Per song of `songs`, its rows' picks by a model of the other songs."""
    _, song, played_at, styles, x = table
    picked = {}
    for i in songs:
        train = np.isin(song, songs) & (song != i)
        if own_tempo_only:
            train &= played_at == 1.0
        model = fit(x[train], styles[train], c)
        own = song == i
        picked[i] = dict(zip(played_at[own], model.predict(x[own])))
    return picked


def nested(table, songs):
    """As left_out at SHIPPED_C, C chosen without the song; and the Cs."""
    _, song, played_at, styles, _ = table
    picked, chosen = {}, []
    for i in songs:
        rest = [j for j in songs if j != i]
        counts = [right(table, left_out(table, rest, c), 1.0) for c in CHOICES]
        c = CHOICES[int(np.argmax(counts))]
        chosen.append(c)
        picked[i] = left_out(table, rest + [i], c)[i]
    return picked, chosen


def style_of(table, i):
    _, song, _, styles, _ = table
    return styles[song == i][0]


def right(table, picked, rate):
    return sum(p[rate] == style_of(table, i) for i, p in picked.items())


def report(what, table, picked):
    names, _, played_at, _, _ = table
    for i, p in picked.items():
        if p[1.0] != style_of(table, i):
            print(f"{what}: {names[i]} ({style_of(table, i)}) picked as {p[1.0]}")
    counts = ", ".join(
        f"{right(table, picked, r)} at {r:g}" for r in sorted(set(played_at))
    )
    print(f"{what}: of {len(picked)} songs, right: {counts}")


def main():
    warnings.filterwarnings("ignore")
    root = pathlib.Path(__file__).resolve().parents[2]
    path = sys.argv[1] if len(sys.argv) > 1 else root / "assets" / "styles" / "songs.csv"
    table = read(path)
    songs = list(range(len(table[0])))
    report(f"plain, C = {SHIPPED_C}", table, left_out(table, songs, SHIPPED_C))
    report("own tempo", table, left_out(table, songs, SHIPPED_C, own_tempo_only=True))
    picked, chosen = nested(table, songs)
    report("nested", table, picked)
    counts = ", ".join(f"{c}: {chosen.count(c)}" for c in CHOICES if chosen.count(c))
    print(f"nested: C chosen per fold ({counts})")


if __name__ == "__main__":
    main()
