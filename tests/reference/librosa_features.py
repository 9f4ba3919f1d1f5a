"""Reference features from librosa 0.11 for the parity tests.

Usage: python librosa_features.py SONG OUTDIR

Writes one .npy per feature into OUTDIR, computed the way the paper's
authors used librosa, at sr 22050 and hop 882 (25 frames per second), with
every other parameter at librosa's default:

  y.npy          the loaded, resampled mono signal (float32)
  mfcc.npy       librosa.feature.mfcc, 20 x T
  delta.npy      librosa.feature.delta of the MFCC, 20 x T
  chroma.npy     librosa.feature.chroma_cqt, 12 x T
  onset.npy      librosa.onset.onset_strength, T
  tempogram.npy  librosa.feature.tempogram of that onset envelope, 384 x T
  tempo.npy      librosa.feature.tempo of that onset envelope, (1,)
  beats.npy      librosa.beat.beat_track of that onset envelope, frame indices
  tuning.npy     librosa.estimate_tuning(y, bins_per_octave=36), (1,)
"""

import pathlib
import sys

import librosa
import numpy as np

SR = 22050
HOP = 882


def main(song: str, outdir: str) -> None:
    out = pathlib.Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    y, _ = librosa.load(song, sr=SR)
    mfcc = librosa.feature.mfcc(y=y, sr=SR, hop_length=HOP)
    onset = librosa.onset.onset_strength(y=y, sr=SR, hop_length=HOP)
    tempo = librosa.feature.tempo(onset_envelope=onset, sr=SR, hop_length=HOP)
    _, beats = librosa.beat.beat_track(onset_envelope=onset, sr=SR, hop_length=HOP)
    features = {
        "y": y,
        "mfcc": mfcc,
        "delta": librosa.feature.delta(mfcc),
        "chroma": librosa.feature.chroma_cqt(y=y, sr=SR, hop_length=HOP),
        "onset": onset,
        "tempogram": librosa.feature.tempogram(onset_envelope=onset, sr=SR, hop_length=HOP),
        "tempo": np.atleast_1d(tempo).astype(np.float64),
        "beats": np.asarray(beats, dtype=np.int64),
        "tuning": np.atleast_1d(librosa.estimate_tuning(y=y, sr=SR, bins_per_octave=36)),
    }
    for name, value in features.items():
        np.save(out / f"{name}.npy", np.ascontiguousarray(value))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
