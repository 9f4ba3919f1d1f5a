//! The metre: how many beats make a bar, estimated from which beats are
//! accented.
//!
//! Each beat's accent is the strongest onset within one frame of it. If
//! the song has `P` beats to a bar, the accents repeat every `P` beats (the
//! downbeat is louder than the other beats) and often every `2P` (dance
//! music phrases in pairs of bars). So the accents are folded by a period
//! (beat `k` goes to phase `k mod period`), and the fold's *contrast* is how
//! far its loudest phase stands above the mean of the phases, in standard
//! deviations of the accents. A waltz folds cleanly by 3 or 6 and smears by
//! 4 and 8; a 4/4 song the other way round. Folding by 6 also catches a
//! waltz whose beat tracker counts half beats.

/// The folds that speak for a triple metre.
pub const TRIPLE: [usize; 2] = [3, 6];

/// The folds that speak for a duple metre.
pub const DUPLE: [usize; 2] = [4, 8];

/// The fewest beats [`metre`] decides on: two rounds of the longest fold.
pub const MIN_BEATS: usize = 16;

/// A metre estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metre {
    /// Beats per bar: 3 for a triple metre, 4 for a duple one (2/4 and 4/4
    /// both come out as 4).
    pub beats_per_bar: usize,
    /// The larger contrast of the [`TRIPLE`] folds ([`contrast`]).
    pub triple: f64,
    /// The larger contrast of the [`DUPLE`] folds.
    pub duple: f64,
}

/// Estimates the metre from the onset strength envelope and the beat frames,
/// or `None` when there are fewer than [`MIN_BEATS`] beats.
pub fn metre(onset: &[f32], beats: &[usize]) -> Option<Metre> {
    if beats.len() < MIN_BEATS {
        return None;
    }
    let accents = accents(onset, beats);
    let best = |folds: [usize; 2]| {
        folds
            .iter()
            .map(|&p| contrast(&accents, p))
            .fold(0.0, f64::max)
    };
    let (triple, duple) = (best(TRIPLE), best(DUPLE));
    Some(Metre {
        beats_per_bar: if triple > duple { 3 } else { 4 },
        triple,
        duple,
    })
}

/// Each beat's accent: the largest onset strength from the frame before the
/// beat to the frame after it.
pub fn accents(onset: &[f32], beats: &[usize]) -> Vec<f64> {
    beats
        .iter()
        .map(|&b| {
            let lo = b.saturating_sub(1);
            let hi = (b + 2).min(onset.len());
            onset
                .get(lo..hi)
                .into_iter()
                .flatten()
                .fold(0.0f64, |m, &v| m.max(f64::from(v)))
        })
        .collect()
}

/// How far the loudest phase of the accents folded by `period` stands above
/// the mean phase, in standard deviations of the accents; 0 when the accents
/// are all equal.
pub fn contrast(accents: &[f64], period: usize) -> f64 {
    let n = accents.len() as f64;
    let mean = accents.iter().sum::<f64>() / n;
    let sd = (accents.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n).sqrt();
    if sd <= 1e-12 {
        return 0.0;
    }
    let phases: Vec<f64> = (0..period)
        .map(|j| {
            let phase: Vec<f64> = accents.iter().skip(j).step_by(period).copied().collect();
            phase.iter().sum::<f64>() / phase.len() as f64
        })
        .collect();
    let phase_mean = phases.iter().sum::<f64>() / period as f64;
    let loudest = phases.iter().copied().fold(f64::MIN, f64::max);
    (loudest - phase_mean) / sd
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An onset envelope with a beat every 10 frames, the first of every
    /// `per_bar` beats twice as strong.
    fn song(per_bar: usize, bars: usize) -> (Vec<f32>, Vec<usize>) {
        let beats: Vec<usize> = (0..per_bar * bars).map(|k| 5 + 10 * k).collect();
        let mut onset = vec![0.1f32; 10 * per_bar * bars + 10];
        for (k, &b) in beats.iter().enumerate() {
            onset[b] = if k % per_bar == 0 { 2.0 } else { 1.0 };
        }
        (onset, beats)
    }

    #[test]
    fn a_waltz_is_triple_and_a_march_duple() {
        let (onset, beats) = song(3, 16);
        let m = metre(&onset, &beats).unwrap();
        assert_eq!(m.beats_per_bar, 3, "{m:?}");
        let (onset, beats) = song(4, 16);
        let m = metre(&onset, &beats).unwrap();
        assert_eq!(m.beats_per_bar, 4, "{m:?}");
    }

    #[test]
    fn even_beats_have_no_contrast_and_too_few_beats_no_metre() {
        assert_eq!(contrast(&[1.0; 12], 3), 0.0);
        let (onset, beats) = song(4, 3);
        assert_eq!(metre(&onset, &beats), None);
        let (onset, beats) = song(4, 4);
        assert!(metre(&onset, &beats).is_some());
    }

    #[test]
    fn the_accent_is_the_peak_next_to_the_beat() {
        let onset = [0.0, 3.0, 1.0, 0.0, 0.0, 5.0];
        assert_eq!(accents(&onset, &[2, 4]), [3.0, 5.0]);
    }
}
