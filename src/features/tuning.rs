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
    TuningStream::new(sr).finish(samples, bins_per_octave)
}

/// [`estimate_tuning`] computed while a song is still arriving: each call to
/// [`TuningStream::advance`] collects the peaks of the frames the samples so
/// far cover; [`TuningStream::finish`] does the rest.
pub struct TuningStream {
    finder: PeakFinder,
    pitches: Vec<(f32, f32)>,
    done: usize,
}

impl TuningStream {
    /// A stream at `sr` Hz with no frames yet.
    pub fn new(sr: f64) -> Self {
        Self {
            finder: PeakFinder::new(sr),
            pitches: Vec::new(),
            done: 0,
        }
    }

    /// Collects the peaks of the frames that `samples`, the song so far, now
    /// completes.
    pub fn advance(&mut self, samples: &[f32]) {
        let ready = super::mel::complete_frames(samples.len(), TUNING_HOP, N_FFT);
        if ready > self.done {
            self.finder
                .peaks(samples, self.done..ready, &mut self.pitches);
            self.done = ready;
        }
    }

    /// The tuning of the whole song `samples`, at `bins_per_octave`.
    pub fn finish(mut self, samples: &[f32], bins_per_octave: usize) -> f64 {
        let frames = 1 + samples.len() / TUNING_HOP;
        let rest = frames.saturating_sub(self.done);
        let per_task = rest.div_ceil(rayon::current_num_threads()).max(1);
        let (sr, done) = (self.finder.sr, self.done);
        let more: Vec<Vec<(f32, f32)>> = (0..rest.div_ceil(per_task))
            .into_par_iter()
            .map(|task| {
                let start = done + task * per_task;
                let mut found = Vec::new();
                PeakFinder::new(sr).peaks(
                    samples,
                    start..(start + per_task).min(frames),
                    &mut found,
                );
                found
            })
            .collect();
        self.pitches.extend(more.into_iter().flatten());
        pitch_tuning(&self.pitches, bins_per_octave)
    }
}

/// Finds the spectral peaks of tuning frames; holds its FFT and buffers.
struct PeakFinder {
    sr: f64,
    window: Vec<f32>,
    fft: FrameFft,
    mag: Vec<f32>,
}

impl PeakFinder {
    fn new(sr: f64) -> Self {
        Self {
            sr,
            window: hann_periodic(N_FFT),
            fft: FrameFft::new(N_FFT),
            mag: vec![0.0; N_FFT / 2 + 1],
        }
    }

    /// Appends the interpolated (pitch, magnitude) of every counted peak of
    /// the frames in `frames` to `out`.
    fn peaks(
        &mut self,
        samples: &[f32],
        frames: std::ops::Range<usize>,
        out: &mut Vec<(f32, f32)>,
    ) {
        let bins = N_FFT / 2 + 1;
        let lo = (PITCH_RANGE.0 * N_FFT as f64 / self.sr).ceil() as usize;
        let hi = ((PITCH_RANGE.1 * N_FFT as f64 / self.sr).ceil() as usize).min(bins);
        let mag = &mut self.mag;
        for t in frames {
            let spectrum = self
                .fft
                .centred(samples, t * TUNING_HOP, Some(&self.window));
            for (m, c) in mag.iter_mut().zip(spectrum) {
                *m = c.norm_sqr().sqrt();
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
                let pitch = (j as f32 + shift) * self.sr as f32 / N_FFT as f32;
                out.push((pitch, mag[j] + 0.5 * shift * slope));
            }
        }
    }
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
