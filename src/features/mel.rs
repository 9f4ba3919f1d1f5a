//! The Slaney mel spectrogram in decibels (`librosa.feature.melspectrogram`
//! followed by `librosa.power_to_db`).

use rayon::prelude::*;

use super::stft::{FrameFft, N_FFT, hann_periodic};
use super::{HOP, Matrix, frame_count};
use crate::audio::SAMPLE_RATE;

/// Mel bands (librosa's `n_mels` default).
pub const N_MELS: usize = 128;

/// Floor of the power before the logarithm (`amin`).
pub const AMIN: f32 = 1e-10;

/// Dynamic range kept below the song's loudest value, in dB (`top_db`).
pub const TOP_DB: f32 = 80.0;

const F_SP: f64 = 200.0 / 3.0;
const MIN_LOG_HZ: f64 = 1000.0;
const MIN_LOG_MEL: f64 = MIN_LOG_HZ / F_SP;

fn log_step() -> f64 {
    6.4f64.ln() / 27.0
}

/// Hz to mel on the Slaney scale: linear below 1 kHz (`f / (200/3)`),
/// logarithmic above (`15 + ln(f / 1000) / (ln 6.4 / 27)`).
pub fn hz_to_mel(hz: f64) -> f64 {
    if hz < MIN_LOG_HZ {
        hz / F_SP
    } else {
        MIN_LOG_MEL + (hz / MIN_LOG_HZ).ln() / log_step()
    }
}

/// The inverse of [`hz_to_mel`].
pub fn mel_to_hz(mel: f64) -> f64 {
    if mel < MIN_LOG_MEL {
        mel * F_SP
    } else {
        MIN_LOG_HZ * (log_step() * (mel - MIN_LOG_MEL)).exp()
    }
}

/// A triangular mel filterbank with Slaney area normalisation
/// (`librosa.filters.mel(sr, n_fft, n_mels, fmin=0, fmax=sr/2, norm="slaney")`).
///
/// Band `i` rises from edge `m_i` to `m_{i+1}` and falls to `m_{i+2}`, where
/// the `n_mels + 2` edges are evenly spaced in mel from 0 to `sr / 2`; it is
/// scaled by `2 / (m_{i+2} - m_i)` so each band has unit area.
pub struct MelFilterbank {
    /// Per band: its first FFT bin and its non-zero weights from there on.
    bands: Vec<(usize, Vec<f32>)>,
}

impl MelFilterbank {
    /// The filterbank for `n_mels` bands over an FFT of `n_fft` at `sr` Hz.
    pub fn slaney(sr: f64, n_fft: usize, n_mels: usize) -> Self {
        let max_mel = hz_to_mel(sr / 2.0);
        let edges: Vec<f64> = (0..n_mels + 2)
            .map(|i| mel_to_hz(max_mel * i as f64 / (n_mels + 1) as f64))
            .collect();
        let bins = n_fft / 2 + 1;
        let bands = (0..n_mels)
            .map(|i| {
                let (lo, mid, hi) = (edges[i], edges[i + 1], edges[i + 2]);
                let norm = 2.0 / (hi - lo);
                let weights: Vec<(usize, f32)> = (0..bins)
                    .filter_map(|j| {
                        let f = j as f64 * sr / n_fft as f64;
                        let w = ((f - lo) / (mid - lo)).min((hi - f) / (hi - mid)).max(0.0);
                        (w > 0.0).then_some((j, (w * norm) as f32))
                    })
                    .collect();
                let start = weights.first().map_or(0, |&(j, _)| j);
                (start, weights.into_iter().map(|(_, w)| w).collect())
            })
            .collect();
        Self { bands }
    }

    /// The number of bands.
    pub fn len(&self) -> usize {
        self.bands.len()
    }

    /// Whether there are no bands.
    pub fn is_empty(&self) -> bool {
        self.bands.is_empty()
    }

    /// Writes the band energies of one power spectrum into `out`.
    pub fn apply(&self, power: &[f32], out: &mut [f32]) {
        for ((start, weights), o) in self.bands.iter().zip(out) {
            *o = weights
                .iter()
                .zip(&power[*start..])
                .map(|(w, p)| w * p)
                .sum();
        }
    }
}

/// The power mel spectrogram, frames x [`N_MELS`]: `|STFT|^2` (n_fft 2048,
/// periodic Hann, centred with zero padding, hop 882) through
/// [`MelFilterbank::slaney`].
pub fn mel_power(samples: &[f32]) -> Matrix {
    MelStream::new().finish(samples)
}

/// [`mel_power`] computed while a song is still arriving: each call to
/// [`MelStream::advance`] handles the frames whose window the samples so far
/// cover; [`MelStream::finish`] does the rest.
pub struct MelStream {
    bank: MelFilterbank,
    window: Vec<f32>,
    fft: FrameFft,
    rows: Vec<f32>,
    done: usize,
}

impl Default for MelStream {
    fn default() -> Self {
        Self::new()
    }
}

impl MelStream {
    /// A stream at 22,050 Hz with no frames yet.
    pub fn new() -> Self {
        Self {
            bank: MelFilterbank::slaney(f64::from(SAMPLE_RATE), N_FFT, N_MELS),
            window: hann_periodic(N_FFT),
            fft: FrameFft::new(N_FFT),
            rows: Vec::new(),
            done: 0,
        }
    }

    /// Computes the frames that `samples`, the song so far, now completes.
    pub fn advance(&mut self, samples: &[f32]) {
        let ready = complete_frames(samples.len(), HOP, N_FFT);
        while self.done < ready {
            self.rows.resize((self.done + 1) * N_MELS, 0.0);
            let row = &mut self.rows[self.done * N_MELS..];
            band_energies(
                &mut self.fft,
                &self.window,
                &self.bank,
                samples,
                self.done * HOP,
                row,
            );
            self.done += 1;
        }
    }

    /// The power mel spectrogram of the whole song `samples`.
    pub fn finish(self, samples: &[f32]) -> Matrix {
        let frames = frame_count(samples.len());
        let Self {
            bank,
            window,
            mut rows,
            done,
            ..
        } = self;
        rows.resize(frames * N_MELS, 0.0);
        if done < frames {
            let rest = &mut rows[done * N_MELS..];
            let per_task = (frames - done)
                .div_ceil(rayon::current_num_threads())
                .max(1);
            rest.par_chunks_mut(per_task * N_MELS)
                .enumerate()
                .for_each(|(task, chunk)| {
                    let mut fft = FrameFft::new(N_FFT);
                    for (i, row) in chunk.chunks_exact_mut(N_MELS).enumerate() {
                        let t = done + task * per_task + i;
                        band_energies(&mut fft, &window, &bank, samples, t * HOP, row);
                    }
                });
        }
        Matrix::from_vec(frames, N_MELS, rows)
    }
}

/// How many centred frames of `n_fft` at `hop` lie wholly within the first
/// `available` samples (so that more samples cannot change them).
pub fn complete_frames(available: usize, hop: usize, n_fft: usize) -> usize {
    if available < n_fft / 2 {
        0
    } else {
        (available - n_fft / 2) / hop + 1
    }
}

fn band_energies(
    fft: &mut FrameFft,
    window: &[f32],
    bank: &MelFilterbank,
    samples: &[f32],
    centre: usize,
    out: &mut [f32],
) {
    let spectrum = fft.centred(samples, centre, Some(window));
    let mut power = [0.0f32; N_FFT / 2 + 1];
    for (p, c) in power.iter_mut().zip(spectrum) {
        *p = c.norm_sqr();
    }
    bank.apply(&power, out);
}

/// Power to decibels in place, as `librosa.power_to_db(S, ref=1, amin=1e-10,
/// top_db=80)`: `10 log10(max(amin, S))`, then everything below the maximum
/// of the whole matrix minus `top_db` is raised to that floor.
pub fn power_to_db(m: &mut Matrix) {
    let mut peak = f32::NEG_INFINITY;
    for v in m.as_mut_slice() {
        *v = 10.0 * v.max(AMIN).log10();
        peak = peak.max(*v);
    }
    let floor = peak - TOP_DB;
    for v in m.as_mut_slice() {
        *v = v.max(floor);
    }
}

/// The mel spectrogram in dB, frames x 128: [`mel_power`] then
/// [`power_to_db`]. MFCC and onset strength both start from it.
pub fn mel_db(samples: &[f32]) -> Matrix {
    let mut m = mel_power(samples);
    power_to_db(&mut m);
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slaney_scale_is_linear_then_logarithmic() {
        assert!((hz_to_mel(500.0) - 7.5).abs() < 1e-12);
        assert!((hz_to_mel(1000.0) - 15.0).abs() < 1e-12);
        assert!((hz_to_mel(6400.0) - 42.0).abs() < 1e-9);
        for hz in [0.0, 440.0, 999.0, 1000.0, 4000.0, 11025.0] {
            assert!((mel_to_hz(hz_to_mel(hz)) - hz).abs() < 1e-6);
        }
    }

    #[test]
    fn a_tone_lands_in_its_band() {
        let samples: Vec<f32> = (0..22050)
            .map(|i| (std::f32::consts::TAU * 1000.0 * i as f32 / 22050.0).sin())
            .collect();
        let m = mel_power(&samples);
        let row = m.row(10);
        let loudest = (0..N_MELS)
            .max_by(|&a, &b| row[a].total_cmp(&row[b]))
            .unwrap();
        // 1 kHz is mel 15; the band centres are 49.91 / 129 mel apart.
        let centre = mel_to_hz(hz_to_mel(11025.0) * (loudest + 1) as f64 / 129.0);
        assert!(
            (centre - 1000.0).abs() < 40.0,
            "band {loudest} centred at {centre} Hz"
        );
    }
}
