//! A song's rhythm signature: how strongly its onsets repeat at each period
//! from a sixth of a second to four seconds, the input of the style
//! classifier ([`super::classifier`]).
//!
//! The signature is the song's tempogram averaged over all its frames (each
//! frame is the onset envelope's local autocorrelation, 1 at lag 0), read in
//! [`BINS`] bands of lags spaced evenly on a log scale from [`FIRST_LAG`] to
//! [`LAST_LAG`] frames, each band the mean of its lags. It needs no beat
//! tracker, so a tracker counting half or double time does not move it: a
//! waltz shows its bar at three beats, a rumba its four-beat bar and
//! half-beat pulse, whatever tempo the tracker reports.

use crate::features::{FPS, Matrix};

/// Bands of lags in the signature (before equal rounded edges merge).
pub const BINS: usize = 30;

/// The shortest lag read, in frames (0.16 s at 25 fps; 375 BPM).
pub const FIRST_LAG: f64 = 4.0;

/// The longest lag read, in frames (4 s at 25 fps: two bars of a slow
/// rumba).
pub const LAST_LAG: f64 = 100.0;

/// The bands' edges in frames of lag: the rounded log-spaced points, equal
/// neighbours merged; band `i` holds lags `edges[i] .. edges[i + 1]`.
pub fn edges() -> Vec<usize> {
    let ratio = (LAST_LAG / FIRST_LAG).ln() / BINS as f64;
    let mut edges: Vec<usize> = (0..=BINS)
        .map(|i| (FIRST_LAG * (ratio * i as f64).exp()).round() as usize)
        .collect();
    edges.dedup();
    edges
}

/// How many values [`signature`] gives.
pub fn len() -> usize {
    edges().len() - 1
}

/// A tempogram's mean over its frames, one value per lag (0 for none).
pub fn mean_tempogram(tempogram: &Matrix) -> Vec<f64> {
    let mut mean = vec![0.0f64; tempogram.cols()];
    for row in tempogram.iter_rows() {
        for (m, &v) in mean.iter_mut().zip(row) {
            *m += f64::from(v);
        }
    }
    let n = tempogram.rows().max(1) as f64;
    mean.iter_mut().for_each(|m| *m /= n);
    mean
}

/// The tempo (BPM) of the largest value of a mean tempogram (one value per
/// lag in frames) between `lo` and `hi` BPM, refined between lags by a
/// parabola through the peak and its neighbours; `None` when the range
/// holds no lag with neighbours inside the tempogram.
pub fn strongest_tempo(mean: &[f64], lo: f64, hi: f64) -> Option<f64> {
    let per_minute = 60.0 * FPS;
    let first = ((per_minute / hi).ceil() as usize).max(1);
    let last = ((per_minute / lo).floor() as usize).min(mean.len().saturating_sub(2));
    let k = (first..=last).max_by(|&a, &b| mean[a].total_cmp(&mean[b]))?;
    let shift = crate::stats::parabolic_peak(mean[k - 1], mean[k], mean[k + 1]);
    Some((per_minute / (k as f64 + shift)).clamp(lo, hi))
}

/// A mean tempogram (one value per lag in frames) as the same song would
/// give played `rate` times as fast: what repeated every `L` frames then
/// repeats every `L / rate`, so lag `L` reads the original at lag
/// `L * rate`, linearly between lags (the last lag held past the end);
/// `rate` is positive ([`super::songs::PLAYED_AT`]).
pub fn played_at(mean: &[f64], rate: f64) -> Vec<f64> {
    let Some(&last) = mean.last() else {
        return Vec::new();
    };
    (0..mean.len())
        .map(|lag| {
            let at = lag as f64 * rate;
            let below = at.floor() as usize;
            match (mean.get(below), mean.get(below + 1)) {
                (Some(&a), Some(&b)) => a + (b - a) * (at - below as f64),
                (Some(&a), None) => a,
                _ => last,
            }
        })
        .collect()
}

/// The rhythm signature of a song's tempogram (frames x lags, as
/// [`crate::features::Analysis::tempogram`]): the mean over frames, scaled
/// to its peak, averaged within each band of [`edges`]. All zeros for a
/// song with no frames or no onsets.
pub fn signature(tempogram: &Matrix) -> Vec<f64> {
    signature_of_mean(&mean_tempogram(tempogram))
}

/// The rhythm signature of a mean tempogram ([`mean_tempogram`]): scaled
/// to its peak, averaged within each band of [`edges`].
pub fn signature_of_mean(mean: &[f64]) -> Vec<f64> {
    let peak = mean.iter().copied().fold(0.0, f64::max);
    let scale = if peak > 0.0 { 1.0 / peak } else { 0.0 };
    edges()
        .windows(2)
        .map(|band| {
            let lags = band[0].min(mean.len())..band[1].min(mean.len());
            let n = lags.len();
            if n == 0 {
                return 0.0;
            }
            mean[lags].iter().sum::<f64>() * scale / n as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bands_cover_the_lags_in_order() {
        let e = edges();
        assert_eq!(e[0], 4);
        assert_eq!(*e.last().unwrap(), 100);
        assert!(e.windows(2).all(|w| w[0] < w[1]), "{e:?}");
        assert_eq!(len(), e.len() - 1);
        assert!(len() > 20, "{e:?}");
    }

    #[test]
    fn a_pulse_shows_in_its_band_and_the_scale_is_the_peak() {
        // Every frame: 2 at lag 0, 1 at lag 17 (an 88 BPM beat), 0 elsewhere.
        let mut m = Matrix::zeros(10, 384);
        for t in 0..10 {
            m.row_mut(t)[0] = 2.0;
            m.row_mut(t)[17] = 1.0;
        }
        let s = signature(&m);
        let e = edges();
        let band = e
            .windows(2)
            .position(|w| (w[0]..w[1]).contains(&17))
            .unwrap();
        let width = (e[band + 1] - e[band]) as f64;
        assert!((s[band] - 0.5 / width).abs() < 1e-12, "{s:?}");
        assert!(s.iter().enumerate().all(|(i, &v)| i == band || v == 0.0));
        assert!(signature(&Matrix::zeros(0, 384)).iter().all(|&v| v == 0.0));
    }

    #[test]
    fn a_song_played_faster_repeats_at_shorter_lags() {
        // A beat every 20 frames, played 5 % faster: every 19.05 frames.
        let mut mean = vec![0.0; 100];
        mean[0] = 1.0;
        mean[20] = 1.0;
        let faster = played_at(&mean, 1.05);
        let peak = (1..100)
            .max_by(|&a, &b| faster[a].total_cmp(&faster[b]))
            .unwrap();
        assert_eq!(peak, 19, "{faster:?}");
        // Lag 19 reads the original at 19.95, most of the way to its peak.
        assert!((faster[19] - 0.95).abs() < 1e-12, "{}", faster[19]);
        assert_eq!(faster[0], 1.0);
        // Past the original's last lag, that lag is held.
        mean[99] = 0.5;
        let fast = played_at(&mean, 1.5);
        assert_eq!((fast.len(), fast[70], fast[99]), (100, 0.5, 0.5));
        // Slower: the beat moves out to 20 / 0.95 = 21.05 frames.
        let slower = played_at(&mean, 0.95);
        assert!(slower[21] > 0.9 && slower[20] < 0.1, "{slower:?}");
        assert_eq!(played_at(&mean, 1.0), mean);
        assert!(played_at(&[], 1.05).is_empty());
    }

    #[test]
    fn the_strongest_tempo_is_found_between_lags() {
        // A peak at lag 17 with a slightly larger neighbour at 18: between.
        let mut mean = vec![0.1; 384];
        mean[17] = 1.0;
        mean[18] = 0.8;
        mean[16] = 0.4;
        let t = strongest_tempo(&mean, 71.4, 103.5).unwrap();
        assert!(t < 1500.0 / 17.0 && t > 1500.0 / 18.0, "{t}");
        // A stronger peak outside the range (lag 12, 125 BPM) is not taken.
        mean[12] = 2.0;
        let t = strongest_tempo(&mean, 71.4, 103.5).unwrap();
        assert!((80.0..90.0).contains(&t), "{t}");
        assert_eq!(strongest_tempo(&[1.0; 3], 71.4, 103.5), None);
    }
}
