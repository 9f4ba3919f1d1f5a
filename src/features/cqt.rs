//! The constant-Q transform behind `librosa.feature.chroma_cqt`.
//!
//! librosa computes the CQT one octave at a time, from the top, halving the
//! sample rate as it goes down. Its hop of 882 samples is only divisible by
//! two once, so six of its seven octaves run at 11,025 Hz with FFTs of up to
//! 32,768 points. Here octave `i` (0 the top) runs at its own rate,
//! 22,050 / 2^(i+1) Hz, just above twice its highest bin (4.1 kHz / 2^i), so
//! every octave's kernels fit an FFT of 512 points; frame `t` of octave `i`
//! is centred on sample `round(t * 882 / 2^(i+1))` of that octave's signal.
//! The kernels, their normalisation and sparsity are librosa's.

use rayon::prelude::*;
use realfft::num_complex::Complex;
use rustfft::FftPlanner;

use super::stft::{FrameFft, hann_periodic};
use super::{HOP, Matrix, frame_count};
use crate::audio::SAMPLE_RATE;

/// Bins per octave (`bins_per_octave` of `chroma_cqt`).
pub const BINS_PER_OCTAVE: usize = 36;

/// Octaves analysed (`n_octaves`).
pub const N_OCTAVES: usize = 7;

/// The lowest bin's frequency before tuning: C1, in Hz.
pub const FMIN: f64 = 32.703_195_662_574_83;

/// Share of each kernel's magnitude dropped to make it sparse (`sparsity`).
pub const SPARSITY: f32 = 0.01;

/// The CQT's quality factor: `1 / alpha` with the relative bandwidth
/// `alpha = (2^(2/B) - 1) / (2^(2/B) + 1)` for `B` bins per octave
/// (filter_scale 1).
pub fn quality() -> f64 {
    let r = 2f64.powf(2.0 / BINS_PER_OCTAVE as f64);
    (r + 1.0) / (r - 1.0)
}

/// The centre frequency of bin `k` in Hz: `FMIN * 2^((tuning + k) / B)`.
pub fn bin_frequency(k: usize, tuning: f64) -> f64 {
    FMIN * 2f64.powf((tuning + k as f64) / BINS_PER_OCTAVE as f64)
}

/// One octave's filters in the frequency domain. Each row keeps the span
/// from its first to its last non-zero bin after sparsifying (the zeros
/// between them add nothing), as `(first bin, weights)`.
struct OctaveKernels {
    n_fft: usize,
    rows: Vec<(usize, Vec<Complex<f32>>)>,
}

impl OctaveKernels {
    /// librosa's `__vqt_filter_fft` for `bins` at rate `sr`: Hann-windowed
    /// complex exponentials of length `L_k = Q sr / f_k`, L1-normalised,
    /// centred in a power-of-two FFT, scaled by `L_k / n_fft`, transformed,
    /// sparsified and scaled by `sqrt(22050 / sr)` for the lowered rate.
    fn new(bins: std::ops::Range<usize>, tuning: f64, sr: f64) -> Self {
        let q = quality();
        let lengths: Vec<f64> = bins
            .clone()
            .map(|k| q * sr / bin_frequency(k, tuning))
            .collect();
        let longest = lengths.iter().cloned().fold(0.0, f64::max);
        let n_fft = (longest.log2().ceil().exp2()) as usize;
        let fft = FftPlanner::<f64>::new().plan_fft_forward(n_fft);
        let rate_scale = (f64::from(SAMPLE_RATE) / sr).sqrt();
        let rows = bins
            .zip(&lengths)
            .map(|(k, &len)| {
                let freq = bin_frequency(k, tuning);
                let (start, end) = ((-len / 2.0).floor() as i64, (len / 2.0).floor() as i64);
                let m = (end - start) as usize;
                let window = hann_periodic(m);
                let mut buf = vec![Complex::new(0.0f64, 0.0); n_fft];
                let offset = (n_fft - m) / 2;
                let mut l1 = 0.0;
                for (i, n) in (start..end).enumerate() {
                    let phase = 2.0 * std::f64::consts::PI * freq * n as f64 / sr;
                    let v = Complex::from_polar(f64::from(window[i]), phase);
                    l1 += v.norm();
                    buf[offset + i] = v;
                }
                let scale = len / n_fft as f64 / l1;
                buf.iter_mut().for_each(|v| *v *= scale);
                fft.process(&mut buf);
                buf.truncate(n_fft / 2 + 1);
                let kept = sparsify(&buf);
                let first = kept.first().map_or(0, |&(j, _)| j);
                let last = kept.last().map_or(0, |&(j, _)| j);
                let mut span = vec![Complex::new(0.0f32, 0.0); last + 1 - first];
                for (j, v) in kept {
                    span[j - first] =
                        Complex::new((v.re * rate_scale) as f32, (v.im * rate_scale) as f32);
                }
                (first, span)
            })
            .collect();
        Self { n_fft, rows }
    }
}

/// librosa's `sparsify_rows`: keep the entries whose magnitude is at least
/// the one where the ascending cumulative share of magnitude first reaches
/// [`SPARSITY`].
fn sparsify(row: &[Complex<f64>]) -> Vec<(usize, Complex<f64>)> {
    let mags: Vec<f64> = row.iter().map(|v| v.norm()).collect();
    let total: f64 = mags.iter().sum();
    let mut sorted = mags.clone();
    sorted.sort_by(f64::total_cmp);
    let mut cumulative = 0.0;
    let mut threshold = sorted.last().copied().unwrap_or(0.0);
    for &m in &sorted {
        cumulative += m / total;
        if cumulative >= f64::from(SPARSITY) {
            threshold = m;
            break;
        }
    }
    row.iter()
        .enumerate()
        .filter(|&(j, _)| mags[j] >= threshold)
        .map(|(j, &v)| (j, v))
        .collect()
}

/// The CQT magnitude, frames x (7 x 36) bins from C1 (shifted by `tuning`
/// bins), as `np.abs(librosa.cqt(y, sr=22050, hop_length=882, fmin=C1,
/// n_bins=252, bins_per_octave=36, tuning=tuning))`, including its
/// `scale=True` division by `sqrt(L_k)`.
pub fn cqt_magnitude(samples: &[f32], tuning: f64) -> Matrix {
    let frames = frame_count(samples.len());
    let n_bins = BINS_PER_OCTAVE * N_OCTAVES;
    let mut out = Matrix::zeros(frames, n_bins);
    let q = quality();
    let mut signal = halve(samples);
    for octave in 0..N_OCTAVES {
        let factor = 2usize << octave;
        let sr = f64::from(SAMPLE_RATE) / factor as f64;
        let top = n_bins - BINS_PER_OCTAVE * octave;
        let bins = top - BINS_PER_OCTAVE..top;
        let kernels = OctaveKernels::new(bins.clone(), tuning, sr);
        let norms: Vec<f32> = bins
            .clone()
            .map(|k| (1.0 / (q * f64::from(SAMPLE_RATE) / bin_frequency(k, tuning)).sqrt()) as f32)
            .collect();
        let rows_per_task = frames.div_ceil(rayon::current_num_threads()).max(1);
        out.as_mut_slice()
            .par_chunks_mut(rows_per_task * n_bins)
            .enumerate()
            .for_each(|(task, rows)| {
                let mut fft = FrameFft::new(kernels.n_fft);
                for (i, row) in rows.chunks_exact_mut(n_bins).enumerate() {
                    let t = task * rows_per_task + i;
                    let centre = ((t * HOP) as f64 / factor as f64).round() as usize;
                    let spectrum = fft.centred(&signal, centre, None);
                    for ((o, kernel), norm) in
                        row[bins.clone()].iter_mut().zip(&kernels.rows).zip(&norms)
                    {
                        let (first, weights) = kernel;
                        let bins = &spectrum[*first..*first + weights.len()];
                        let acc: Complex<f32> = weights.iter().zip(bins).map(|(w, x)| w * x).sum();
                        *o = acc.norm_sqr().sqrt() * norm;
                    }
                }
            });
        if octave + 1 < N_OCTAVES {
            signal = halve(&signal);
        }
    }
    out
}

/// Taps on each side of the centre of the half-band filter used to halve
/// the rate between octaves.
const HALF_TAPS: usize = 23;

/// A half-band low-pass for 2:1 decimation: a sinc cut off at a quarter of
/// the rate under a Blackman window, `2 * HALF_TAPS + 1` taps, unit gain at
/// 0 Hz. Every other tap but the centre is zero. It passes what the next
/// octave's kernels use (below 0.19 of the input rate) and stops what would
/// alias onto it (above 0.31) by about 75 dB.
///
/// The signal is halved once before the top octave and once more before
/// each octave below.
fn half_band() -> Vec<f32> {
    let n = 2 * HALF_TAPS + 1;
    let taps: Vec<f64> = (0..n)
        .map(|i| {
            let k = i as f64 - HALF_TAPS as f64;
            let sinc = if k == 0.0 {
                0.5
            } else {
                (std::f64::consts::FRAC_PI_2 * k).sin() / (std::f64::consts::PI * k)
            };
            let x = std::f64::consts::TAU * i as f64 / (n - 1) as f64;
            sinc * (0.42 - 0.5 * x.cos() + 0.08 * (2.0 * x).cos())
        })
        .collect();
    let sum: f64 = taps.iter().sum();
    taps.iter().map(|t| (t / sum) as f32).collect()
}

/// Halves the sample rate: the [`half_band`] low-pass, every second sample
/// kept (sample `k` of the output is centred on input sample `2k`), scaled
/// by `sqrt(2)` to keep the energy, as librosa's `resample(scale=True)`
/// does.
fn halve(signal: &[f32]) -> Vec<f32> {
    let taps = half_band();
    // The non-zero taps beside the centre: offsets 1, 3, 5, ...
    let side: Vec<(usize, f32)> = (1..=HALF_TAPS)
        .step_by(2)
        .map(|j| (j, taps[HALF_TAPS + j]))
        .collect();
    let centre = taps[HALF_TAPS];
    let gain = std::f32::consts::SQRT_2;
    let len = signal.len();
    let at = |i: isize| {
        if i >= 0 && (i as usize) < len {
            signal[i as usize]
        } else {
            0.0
        }
    };
    let output = |k: usize| -> f32 {
        let c = 2 * k;
        let mut acc = centre * signal[c];
        if c >= HALF_TAPS && c + HALF_TAPS < len {
            for &(j, w) in &side {
                acc += w * (signal[c + j] + signal[c - j]);
            }
        } else {
            for &(j, w) in &side {
                acc += w * (at((c + j) as isize) + at(c as isize - j as isize));
            }
        }
        acc * gain
    };
    (0..len.div_ceil(2))
        .into_par_iter()
        .with_min_len(1 << 15)
        .map(output)
        .collect()
}
