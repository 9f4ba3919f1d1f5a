//! Tuning deviation from A440 (`librosa.estimate_tuning`).

use rayon::prelude::*;

use super::stft::{FrameFft, N_FFT, hann_periodic};

/// The hop of the tuning STFT (librosa's default, not the feature hop).
pub const TUNING_HOP: usize = 512;

/// The lowest and highest peak frequencies counted, in Hz (piptrack's
/// `fmin`, `fmax`).
pub const PITCH_RANGE: (f64, f64) = (150.0, 4000.0);

/// The tuning offset in fractions of a bin at `bins_per_octave`, in
/// [-0.5, 0.5), as `librosa.estimate_tuning(y, sr, bins_per_octave)`.
///
/// From `|STFT|` (n_fft 2048, hop 512, periodic Hann, centred), every
/// spectral peak above a tenth of its frame's maximum with a frequency in
/// [150, 4000) Hz is refined by parabolic interpolation (`shift = -b/a`,
/// with `a = S[j+1] + S[j-1] - 2 S[j]`, `b = (S[j+1] - S[j-1]) / 2`, and 0
/// where `|b| >= |a|`) to a pitch `(j + shift) sr / n_fft` and magnitude
/// `S[j] + shift * (S[j+1] - S[j-1]) / 4`. Pitches whose magnitude is at
/// least the median are kept; their deviations
/// `frac(bins_per_octave * log2(f / 27.5))` (wrapped to [-0.5, 0.5)) go into
/// a histogram of 100 bins over [-0.5, 0.5], and the left edge of the
/// fullest bin is the answer. No peaks give 0.
pub fn estimate_tuning(samples: &[f32], sr: f64, bins_per_octave: usize) -> f64 {
    let frames = 1 + samples.len() / TUNING_HOP;
    let tasks = rayon::current_num_threads().max(1);
    let per_task = frames.div_ceil(tasks).max(1);
    let pitches: Vec<(f32, f32)> = (0..frames.div_ceil(per_task))
        .into_par_iter()
        .flat_map_iter(|task| {
            let range = task * per_task..((task + 1) * per_task).min(frames);
            frame_peaks(samples, sr, range)
        })
        .collect();
    pitch_tuning(&pitches, bins_per_octave)
}

/// The interpolated (pitch, magnitude) of every counted peak in `frames`.
fn frame_peaks(samples: &[f32], sr: f64, frames: std::ops::Range<usize>) -> Vec<(f32, f32)> {
    let window = hann_periodic(N_FFT);
    let mut fft = FrameFft::new(N_FFT);
    let bins = N_FFT / 2 + 1;
    let lo = (PITCH_RANGE.0 * N_FFT as f64 / sr).ceil() as usize;
    let hi = ((PITCH_RANGE.1 * N_FFT as f64 / sr).ceil() as usize).min(bins);
    let mut mag = vec![0.0f32; bins];
    let mut pitches = Vec::new();
    for t in frames {
        let spectrum = fft.centred(samples, t * TUNING_HOP, Some(&window));
        for (m, c) in mag.iter_mut().zip(spectrum) {
            *m = c.norm();
        }
        let reference = 0.1 * mag.iter().cloned().fold(0.0f32, f32::max);
        let gated = |j: usize| if mag[j] > reference { mag[j] } else { 0.0 };
        for j in lo.max(1)..hi {
            let x = gated(j);
            let is_peak = x > gated(j - 1) && (j + 1 == bins || x >= gated(j + 1));
            if !is_peak {
                continue;
            }
            let (shift, slope) = if j + 1 < bins {
                let a = mag[j + 1] + mag[j - 1] - 2.0 * mag[j];
                let b = (mag[j + 1] - mag[j - 1]) / 2.0;
                (if b.abs() >= a.abs() { 0.0 } else { -b / a }, b)
            } else {
                (0.0, mag[j] - mag[j - 1])
            };
            let pitch = (j as f32 + shift) * sr as f32 / N_FFT as f32;
            pitches.push((pitch, mag[j] + 0.5 * shift * slope));
        }
    }
    pitches
}

fn pitch_tuning(pitches: &[(f32, f32)], bins_per_octave: usize) -> f64 {
    let positive: Vec<(f32, f32)> = pitches.iter().copied().filter(|&(p, _)| p > 0.0).collect();
    if positive.is_empty() {
        return 0.0;
    }
    let mut mags: Vec<f32> = positive.iter().map(|&(_, m)| m).collect();
    mags.sort_by(f32::total_cmp);
    let k = mags.len();
    let median = if k % 2 == 1 {
        mags[k / 2]
    } else {
        0.5 * (mags[k / 2 - 1] + mags[k / 2])
    };
    const BINS: usize = 100;
    let mut counts = [0usize; BINS];
    for &(pitch, m) in &positive {
        if m < median {
            continue;
        }
        let octaves = (f64::from(pitch) / 27.5).log2();
        let mut residual = (bins_per_octave as f64 * octaves).rem_euclid(1.0);
        if residual >= 0.5 {
            residual -= 1.0;
        }
        let bin = (((residual + 0.5) * BINS as f64).floor() as usize).min(BINS - 1);
        counts[bin] += 1;
    }
    let best = (0..BINS).fold(0, |b, i| if counts[i] > counts[b] { i } else { b });
    -0.5 + best as f64 / BINS as f64
}
