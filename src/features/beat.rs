//! Global tempo and beat tracking (`librosa.feature.tempo`,
//! `librosa.beat.beat_track`).

use super::FPS;
use super::tempogram::mean_tempogram;

/// The tempo prior's centre in BPM (`start_bpm`).
pub const START_BPM: f64 = 120.0;

/// Frames a beat lasts at `bpm`, or at [`START_BPM`] where `bpm` is not
/// positive (a song without a beat): every grid's fallback.
pub fn period_at(bpm: f64) -> f64 {
    60.0 * FPS / if bpm > 0.0 { bpm } else { START_BPM }
}

/// The fastest tempo considered, in BPM (`max_tempo`).
pub const MAX_TEMPO: f64 = 320.0;

/// The tempogram window for tempo estimation: `floor(8 s * 22050) / 882` =
/// 200 frames (`ac_size = 8`).
pub const TEMPO_WIN: usize = 200;

/// How strictly beats keep to the tempo (`tightness`).
pub const TIGHTNESS: f64 = 100.0;

/// The song's tempo in BPM, as `librosa.feature.tempo(onset_envelope=env,
/// sr=22050, hop_length=882)`: the tempogram over 200 frames is averaged over
/// time to `tg[k]`, and the lag `k` (at least the one of 320 BPM) maximising
/// `ln(1 + 1e6 tg[k]) - 0.5 (log2(bpm_k) - log2(120))^2` is chosen, where
/// `bpm_k = 60 * 25 / k`. The grid is coarse: 136.4, 125, 115.4, ... BPM.
pub fn tempo(onset: &[f32]) -> f64 {
    let tg = mean_tempogram(onset, TEMPO_WIN);
    let mut best = (f64::NEG_INFINITY, START_BPM);
    for (k, &value) in tg.iter().enumerate().skip(1) {
        let bpm = 60.0 * FPS / k as f64;
        if bpm >= MAX_TEMPO {
            continue;
        }
        let prior = -0.5 * (bpm.log2() - START_BPM.log2()).powi(2);
        let score = (1e6 * value).ln_1p() + prior;
        if score > best.0 {
            best = (score, bpm);
        }
    }
    best.1
}

/// Beat frames, as `librosa.beat.beat_track(onset_envelope=env, sr=22050,
/// hop_length=882, tightness=100, trim=True)` given the song's `bpm`.
///
/// Ellis's dynamic programme: the envelope, divided by its standard
/// deviation, is smoothed by a Gaussian of width `period / 32` around the
/// beat period (the local score); each frame's cumulative score is its local
/// score plus the best predecessor's between half a period and two periods
/// back, penalised by `tightness * ln(gap / period)^2`. The last beat is the
/// last cumulative-score peak above half the peaks' median, followed back.
/// Leading and trailing beats whose local score is at most half the RMS of
/// the smoothed beat strengths are dropped. A silent envelope has no beats.
pub fn beat_track(onset: &[f32], bpm: f64) -> Vec<usize> {
    let n = onset.len();
    if n == 0 || onset.iter().all(|&v| v == 0.0) || bpm <= 0.0 {
        return Vec::new();
    }
    let period = (60.0 * FPS / bpm).round_ties_even().max(1.0) as usize;
    let local = local_score(&normalise(onset), period);
    let (cumulative, backlink) = dynamic_programme(&local, period);
    let mut beats = vec![false; n];
    let mut b = last_beat(&cumulative) as isize;
    while b >= 0 {
        beats[b as usize] = true;
        b = backlink[b as usize];
    }
    trim(&local, &mut beats);
    (0..n).filter(|&i| beats[i]).collect()
}

fn normalise(onset: &[f32]) -> Vec<f64> {
    let n = onset.len() as f64;
    let mean = onset.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = onset
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0).max(1.0);
    let std = var.sqrt() + f64::from(f32::MIN_POSITIVE);
    onset.iter().map(|&v| f64::from(v) / std).collect()
}

fn local_score(o: &[f64], period: usize) -> Vec<f64> {
    let k_len = 2 * period + 1;
    let window: Vec<f64> = (0..k_len)
        .map(|k| {
            let x = (k as f64 - period as f64) * 32.0 / period as f64;
            (-0.5 * x * x).exp()
        })
        .collect();
    let n = o.len();
    let half = k_len / 2;
    (0..n)
        .map(|i| {
            let lo = (i + half + 1).saturating_sub(n);
            let hi = (i + half).min(k_len);
            (lo..hi).map(|k| window[k] * o[i + half - k]).sum()
        })
        .collect()
}

fn dynamic_programme(local: &[f64], period: usize) -> (Vec<f64>, Vec<isize>) {
    let n = local.len();
    let threshold = 0.01 * local.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let mut cumulative = vec![0.0; n];
    let mut backlink = vec![-1isize; n];
    let nearest = (period as f64 / 2.0).round_ties_even() as isize;
    let ln_period = (period as f64).ln();
    let mut first_beat = true;
    for i in 0..n {
        let mut best = f64::NEG_INFINITY;
        let mut location = -1isize;
        let mut loc = i as isize - nearest;
        while loc >= 0 && loc > i as isize - 2 * period as isize - 1 {
            let gap = (i as isize - loc) as f64;
            let score = cumulative[loc as usize] - TIGHTNESS * (gap.ln() - ln_period).powi(2);
            if score > best {
                best = score;
                location = loc;
            }
            loc -= 1;
        }
        cumulative[i] = if location >= 0 {
            local[i] + best
        } else {
            local[i]
        };
        if first_beat && local[i] < threshold {
            backlink[i] = -1;
        } else {
            backlink[i] = location;
            first_beat = false;
        }
    }
    (cumulative, backlink)
}

fn last_beat(cumulative: &[f64]) -> usize {
    let n = cumulative.len();
    let is_peak = |i: usize| {
        i > 0
            && cumulative[i] > cumulative[i - 1]
            && (i + 1 == n || cumulative[i] >= cumulative[i + 1])
    };
    let mut peaks: Vec<f64> = (0..n)
        .filter(|&i| is_peak(i))
        .map(|i| cumulative[i])
        .collect();
    let Some(median) = crate::stats::median(&mut peaks) else {
        return n - 1;
    };
    let threshold = 0.5 * median;
    (0..n)
        .rev()
        .find(|&i| is_peak(i) && cumulative[i] >= threshold)
        .unwrap_or(n - 1)
}

fn trim(local: &[f64], beats: &mut [bool]) {
    let n = local.len();
    let strengths: Vec<f64> = (0..n).filter(|&i| beats[i]).map(|i| local[i]).collect();
    // Full convolution with the 5-point Hann window [0, .5, 1, .5, 0], taken
    // from index 2 on (librosa's slice for 'same' mode).
    let w = [0.0, 0.5, 1.0, 0.5, 0.0];
    let full_len = strengths.len() + w.len() - 1;
    let smooth: Vec<f64> = (2..full_len.min(n + 2))
        .map(|m| {
            (0..w.len())
                .filter(|&j| m >= j && m - j < strengths.len())
                .map(|j| w[j] * strengths[m - j])
                .sum()
        })
        .collect();
    if smooth.is_empty() {
        return;
    }
    let rms = (smooth.iter().map(|v| v * v).sum::<f64>() / smooth.len() as f64).sqrt();
    let threshold = 0.5 * rms;
    let mut i = 0;
    while i < n && local[i] <= threshold {
        beats[i] = false;
        i += 1;
    }
    let mut i = n;
    while i > 0 && local[i - 1] <= threshold {
        beats[i - 1] = false;
        i -= 1;
    }
}
