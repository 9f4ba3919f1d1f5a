//! The constant-Q chromagram (`librosa.feature.chroma_cqt`).

use super::Matrix;
use super::cqt::{BINS_PER_OCTAVE, cqt_magnitude};
use super::tuning::estimate_tuning;
use crate::audio::SAMPLE_RATE;

/// Pitch classes, C first.
pub const N_CHROMA: usize = 12;

/// Names of the pitch classes, in column order.
pub const PITCH_CLASSES: [&str; N_CHROMA] = [
    "C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B",
];

/// The largest class below which a frame counts as silent and is not
/// normalised (about -120 dB below a full-scale tone's chroma).
pub const SILENT_FRAME: f32 = 1e-6;

/// The chromagram, frames x 12, and the tuning it was computed with, as
/// `librosa.feature.chroma_cqt(y, sr=22050, hop_length=882)` with its
/// defaults (7 octaves of 36 bins from C1, tuning estimated, norm inf).
///
/// The tuning comes from [`estimate_tuning`]; each pitch class sums the
/// [`cqt_magnitude`] of the three bins around it in every octave (bin `b`
/// goes to class `((b + 1) mod 36) / 3`); each frame is then divided by its
/// largest class. librosa skips that division only where the largest class
/// is below the smallest normal float, which in practice means frames of
/// exact digital silence; resampling and FFTs leave rounding noise of about
/// 1e-9 in such frames, so here frames whose largest class is below
/// [`SILENT_FRAME`] are left as they are instead of blowing that noise up to
/// a full-scale chroma vector.
pub fn chroma_cqt(samples: &[f32]) -> (Matrix, f64) {
    let tuning = estimate_tuning(samples, f64::from(SAMPLE_RATE), BINS_PER_OCTAVE);
    (chroma_tuned(samples, tuning), tuning)
}

/// [`chroma_cqt`] with the tuning given (in fractions of a 1/36-octave bin)
/// instead of estimated.
pub fn chroma_tuned(samples: &[f32], tuning: f64) -> Matrix {
    let cqt = cqt_magnitude(samples, tuning);
    let per_class = BINS_PER_OCTAVE / N_CHROMA;
    let mut chroma = Matrix::zeros(cqt.rows(), N_CHROMA);
    for t in 0..cqt.rows() {
        let row = chroma.row_mut(t);
        for (b, &v) in cqt.row(t).iter().enumerate() {
            row[((b + 1) % BINS_PER_OCTAVE) / per_class] += v;
        }
        let peak = row.iter().cloned().fold(0.0f32, f32::max);
        if peak >= SILENT_FRAME {
            row.iter_mut().for_each(|v| *v /= peak);
        }
    }
    chroma
}
