//! Acoustic features, beats and temporal indexes, matching librosa 0.11.
//!
//! Every feature runs at librosa's default sample rate (22,050 Hz) with a hop
//! of [`HOP`] = 882 samples, which gives the paper's 25 frames per second. A
//! song of `N` samples has [`frame_count`]`(N) = 1 + N / 882` frames, the
//! count librosa gives for every one of these features.
//!
//! One function a feature, each documenting its defaults and formula:
//! [`mel::mel_db`], [`mfcc::mfcc`], [`delta::delta`], [`chroma::chroma_cqt`],
//! [`onset::onset_strength`], [`tempogram::tempogram`], [`beat::tempo`],
//! [`beat::beat_track`], [`temporal::temporal_indexes`]. [`analyze`] runs
//! them all on a song, and [`Analysis`] assembles the model's input vectors.

pub mod analysis;
pub mod beat;
pub mod chroma;
pub mod cqt;
pub mod delta;
mod matrix;
pub mod mel;
pub mod mfcc;
pub mod onset;
pub mod stft;
pub mod tempogram;
pub mod temporal;
pub mod tuning;

pub use analysis::{Analysis, Analyzer, FeatureError, SongError, Width, analyze, analyze_file};
pub use matrix::Matrix;

/// Frames per second of every feature: 22,050 / 882.
pub const FPS: f64 = 25.0;

/// The hop between frames, in samples at 22,050 Hz.
pub const HOP: usize = 882;

/// The number of frames librosa gives for `n_samples` samples at hop [`HOP`]
/// with centred frames.
pub fn frame_count(n_samples: usize) -> usize {
    1 + n_samples / HOP
}
