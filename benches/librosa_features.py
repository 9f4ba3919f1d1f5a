"""The paper's features with librosa, as a fresh process would compute them.

Usage: python librosa_features.py SONG

The baseline that benches/features.sh times against `dance2gltf features`:
load at 22050 Hz, MFCC and deltas, chroma_cqt, onset strength, tempogram,
tempo and beats, at hop 882 (25 frames per second).
"""

import sys

import librosa
import numpy as np

SR, HOP = 22050, 882

y, _ = librosa.load(sys.argv[1], sr=SR)
mfcc = librosa.feature.mfcc(y=y, sr=SR, hop_length=HOP)
delta = librosa.feature.delta(mfcc)
chroma = librosa.feature.chroma_cqt(y=y, sr=SR, hop_length=HOP)
onset = librosa.onset.onset_strength(y=y, sr=SR, hop_length=HOP)
tempogram = librosa.feature.tempogram(onset_envelope=onset, sr=SR, hop_length=HOP)
tempo, beats = librosa.beat.beat_track(onset_envelope=onset, sr=SR, hop_length=HOP)
print(f"frames {mfcc.shape[1]}, tempo {np.atleast_1d(tempo)[0]:.1f}, beats {len(beats)}")
