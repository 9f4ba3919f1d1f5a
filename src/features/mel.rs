//! The Slaney mel spectrogram in decibels (`librosa.feature.melspectrogram`
//! followed by `librosa.power_to_db`).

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
    let frames = frame_count(samples.len());
    let window = hann_periodic(N_FFT);
    let bank = MelFilterbank::slaney(f64::from(SAMPLE_RATE), N_FFT, N_MELS);
    let mut fft = FrameFft::new(N_FFT);
    let mut power = vec![0.0f32; N_FFT / 2 + 1];
    let mut out = Matrix::zeros(frames, N_MELS);
    for t in 0..frames {
        let spectrum = fft.centred(samples, t * HOP, Some(&window));
        for (p, c) in power.iter_mut().zip(spectrum) {
            *p = c.norm_sqr();
        }
        bank.apply(&power, out.row_mut(t));
    }
    out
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
