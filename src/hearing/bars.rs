//! Bars: where every bar of a song starts, on a beat grid that covers the
//! whole song.
//!
//! The counted beats ([`super::count`]) say where the beats are; the metre
//! ([`super::metre`]) says how many make a bar.
//! What is left is the downbeat, the first beat of each bar. Two cues mark
//! it: the harmony changes on it (chords last whole bars), and it is the
//! most accented beat. Per beat, the *harmonic change* is the cosine
//! distance between the mean chroma of the beat before and of the beat
//! after it, and the *accent* the onset peak at it
//! ([`accents`]). Each cue is folded by the bar length, each
//! phase's mean taken relative to the mean of the phases in standard
//! deviations of the cue's per-beat values, and the two summed; the phase
//! with the largest sum starts the bar ([`downbeat_phase`]). A cue that does
//! not repeat with the bar (the chroma of a click track) adds little, since
//! its phase means differ only by noise.
//!
//! On the dataset's waltzes the cues were checked against the dancers, whose
//! hips sink once a bar at a fixed point of it: of the 17 waltzes whose
//! dance keeps to the tracked beats, the harmonic change alone puts the
//! downbeat where the dancers do in 15, the accent alone in 12, the sum in
//! 15 (`docs/choreography.md`).
//!
//! Two corrections make that a grid to dance on:
//!
//! - **The whole song.** The tracker drops weak beats at the start and end;
//!   the grid carries on before the first and after the last beat with the
//!   median gap, so every frame lies in some bar (bars may start before
//!   frame 0 and end after the last frame).
//! - **Too few beats.** With fewer than [`MIN_BEATS`] counted
//!   beats the fold says nothing: the first beat is taken as the downbeat
//!   ([`Downbeat::FirstBeat`]). With fewer than two beats there is no gap to
//!   carry on with, and the grid is the tempo's (or 120 BPM) from the first
//!   beat or frame 0 ([`Downbeat::TempoGrid`]).

use crate::features::Matrix;
use crate::features::beat::period_at;
use crate::features::chroma::N_CHROMA;
use crate::stats::median_gap;

/// The fewest counted beats whose accents are folded for the downbeat: two
/// rounds of the longest fold (8 beats, two bars of 4).
pub const MIN_BEATS: usize = 16;

/// How the downbeat was chosen.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Downbeat {
    /// The phase where the cues ([`downbeat_phase`]) stand highest;
    /// `contrast` is how far, in their standard deviations.
    Accents {
        /// The cues' summed contrast.
        contrast: f64,
    },
    /// Too few beats to fold: the first beat starts a bar.
    FirstBeat,
    /// No beat to follow: a grid at the tempo.
    TempoGrid,
}

/// A song's bars on its beat grid.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bars {
    /// The beat grid (frames, fractional where carried on past the tracked
    /// beats; the first may be negative and the last past the song's end),
    /// increasing, covering every frame of the song.
    pub beats: Vec<f64>,
    /// Beats per bar: bar `i` spans beats `i * beats_per_bar ..= (i + 1) *
    /// beats_per_bar`, so the grid starts on a downbeat and ends on one.
    pub beats_per_bar: usize,
    /// How the downbeat was found.
    pub downbeat: Downbeat,
}

impl Bars {
    /// Number of whole bars on the grid.
    pub fn count(&self) -> usize {
        self.beats.len().saturating_sub(1) / self.beats_per_bar
    }

    /// The beats of bar `i`, from its downbeat to the next bar's
    /// (`beats_per_bar + 1` frames).
    pub fn bar(&self, i: usize) -> &[f64] {
        let from = i * self.beats_per_bar;
        &self.beats[from..=from + self.beats_per_bar]
    }

    /// The frame where each bar starts.
    pub fn starts(&self) -> Vec<f64> {
        (0..self.count()).map(|i| self.bar(i)[0]).collect()
    }

    /// The median gap between beats (frames).
    pub fn beat_period(&self) -> f64 {
        median_gap(&self.beats).unwrap_or_else(|| period_at(0.0))
    }
}

/// A song's bars with `beats_per_bar` beats a bar, from the parts of its
/// analysis they read: the onset strength, the chroma (frames x 12; its rows
/// give the song's length), the counted beats ([`super::count`]) and their
/// tempo (BPM, 0 if none).
pub fn bars_of(
    onset: &[f32],
    chroma: &Matrix,
    beats: &[usize],
    tempo: f64,
    beats_per_bar: usize,
) -> Bars {
    let frames = chroma.rows().max(onset.len());
    let per_bar = beats_per_bar.max(1);
    let counted = beats;
    let (phase, downbeat) = if counted.len() < 2 {
        (0, Downbeat::TempoGrid)
    } else if counted.len() < MIN_BEATS {
        (0, Downbeat::FirstBeat)
    } else {
        let (phase, contrast) = downbeat_phase(
            &[accents(onset, counted), harmonic_change(chroma, counted)],
            per_bar,
        );
        (phase, Downbeat::Accents { contrast })
    };
    let period = if counted.len() >= 2 {
        median_gap(&counted.iter().map(|&b| b as f64).collect::<Vec<_>>())
            .unwrap_or_else(|| period_at(0.0))
    } else {
        period_at(tempo)
    };
    let anchor = counted.first().map_or(0.0, |&b| b as f64);
    let tracked: Vec<f64> = if counted.is_empty() {
        vec![anchor]
    } else {
        counted.iter().map(|&b| b as f64).collect()
    };
    // Carry the grid on before the first beat until a downbeat falls at or
    // before frame 0 (tracked beat `j` is a downbeat when `j ≡ phase`).
    let mut grid = Vec::new();
    let mut t = tracked[0];
    let mut k = 0usize;
    while t > 0.0 || !(k + phase).is_multiple_of(per_bar) {
        t -= period;
        k += 1;
        grid.push(t);
    }
    grid.reverse();
    grid.extend_from_slice(&tracked);
    // And after the last, until a whole bar ends at or after the last frame.
    let end = frames.saturating_sub(1) as f64;
    while *grid.last().unwrap_or(&0.0) < end || !(grid.len() - 1).is_multiple_of(per_bar) {
        let last = *grid.last().unwrap_or(&0.0);
        grid.push(last + period);
    }
    Bars {
        beats: grid,
        beats_per_bar: per_bar,
        downbeat,
    }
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

/// Per beat, the cosine distance between the mean chroma from the beat
/// before to this one and from this one to the next (0 to 1; `NaN` for the
/// first and last beat, which lack a side).
pub fn harmonic_change(chroma: &Matrix, beats: &[usize]) -> Vec<f64> {
    let mean = |lo: usize, hi: usize| {
        let mut m = [0.0f64; N_CHROMA];
        for t in lo..hi.min(chroma.rows()) {
            for (v, &c) in m.iter_mut().zip(chroma.row(t)) {
                *v += f64::from(c);
            }
        }
        m
    };
    (0..beats.len())
        .map(|k| {
            if k == 0 || k + 1 >= beats.len() {
                return f64::NAN;
            }
            let (a, b) = (mean(beats[k - 1], beats[k]), mean(beats[k], beats[k + 1]));
            let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let denom = norm(&a) * norm(&b);
            if denom > 1e-12 {
                1.0 - dot / denom
            } else {
                0.0
            }
        })
        .collect()
}

/// The downbeat's phase from per-beat cues (higher on a downbeat; `NaN`
/// where unknown), folded by `period`: per cue and phase, the phase's mean
/// less the mean of the phases, in standard deviations of the cue's values;
/// summed over the cues. Gives the phase with the largest sum and that sum
/// (the contrast; 0 for cues that do not vary).
pub fn downbeat_phase(cues: &[Vec<f64>], period: usize) -> (usize, f64) {
    let mut score = vec![0.0f64; period];
    for cue in cues {
        let known: Vec<(usize, f64)> = cue
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .collect();
        if known.is_empty() {
            continue;
        }
        let n = known.len() as f64;
        let mean = known.iter().map(|(_, v)| v).sum::<f64>() / n;
        let sd = (known.iter().map(|(_, v)| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
        if sd <= 1e-12 {
            continue;
        }
        let mut sums = vec![(0.0, 0usize); period];
        for &(k, v) in &known {
            sums[k % period].0 += v;
            sums[k % period].1 += 1;
        }
        let means: Vec<f64> = sums
            .iter()
            .map(|&(s, c)| if c > 0 { s / c as f64 } else { mean })
            .collect();
        let phase_mean = means.iter().sum::<f64>() / period as f64;
        for (sc, m) in score.iter_mut().zip(&means) {
            *sc += (m - phase_mean) / sd;
        }
    }
    score
        .iter()
        .copied()
        .enumerate()
        .fold((0, f64::MIN), |b, (j, m)| if m > b.1 { (j, m) } else { b })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An onset envelope with a beat every `gap` frames from frame `from`,
    /// the beats with index ≡ `down` (mod `per_bar`) twice as strong, and a
    /// chroma that does not change.
    fn song(
        per_bar: usize,
        beats: usize,
        gap: usize,
        from: usize,
        down: usize,
    ) -> (Vec<f32>, Matrix, Vec<usize>) {
        let b: Vec<usize> = (0..beats).map(|k| from + gap * k).collect();
        let mut onset = vec![0.1f32; from + gap * beats + gap];
        for (k, &f) in b.iter().enumerate() {
            onset[f] = if k % per_bar == down { 2.0 } else { 1.0 };
        }
        let chroma = Matrix::zeros(onset.len(), N_CHROMA);
        (onset, chroma, b)
    }

    /// Whether tracked beat `k` (of beats `gap` apart from `from`) starts a
    /// bar.
    fn starts_a_bar(bars: &Bars, from: usize, gap: usize, k: usize) -> bool {
        bars.starts().contains(&((from + gap * k) as f64))
    }

    #[test]
    fn the_loudest_beat_starts_the_bar() {
        for down in 0..3 {
            let (onset, chroma, beats) = song(3, 30, 17, 20, down);
            let bars = bars_of(&onset, &chroma, &beats, 88.0, 3);
            assert!(matches!(bars.downbeat, Downbeat::Accents { .. }));
            for k in 0..30 {
                assert_eq!(starts_a_bar(&bars, 20, 17, k), k % 3 == down, "beat {k}");
            }
        }
    }

    #[test]
    fn a_chord_change_starts_the_bar() {
        // Even accents; the chord changes every 4 beats, on beats 2, 6, 10...
        let (mut onset, mut chroma, beats) = song(4, 40, 12, 30, 0);
        for &b in &beats {
            onset[b] = 1.0;
        }
        for t in 0..chroma.rows() {
            let bar = (t + 2 * 4 * 12 - 30 - 2 * 12) / (4 * 12);
            chroma.row_mut(t)[(bar * 5) % N_CHROMA] = 1.0;
        }
        let bars = bars_of(&onset, &chroma, &beats, 125.0, 4);
        for k in 0..40 {
            assert_eq!(starts_a_bar(&bars, 30, 12, k), k % 4 == 2, "beat {k}");
        }
    }

    #[test]
    fn the_grid_covers_the_song_in_whole_bars() {
        let (onset, _, beats) = song(4, 40, 12, 30, 1);
        let chroma = Matrix::zeros(onset.len() + 50, N_CHROMA);
        let bars = bars_of(&onset, &chroma, &beats, 125.0, 4);
        let starts = bars.starts();
        assert!(starts[0] <= 0.0, "{starts:?}");
        let last = bars.bar(bars.count() - 1);
        assert!(*last.last().unwrap() >= (chroma.rows() - 1) as f64);
        assert_eq!((bars.beats.len() - 1) % 4, 0);
        // Carried-on beats keep the gap, and the tracked ones are on the grid.
        assert!(
            bars.beats
                .windows(2)
                .all(|w| (w[1] - w[0] - 12.0).abs() < 1e-9)
        );
        assert!(beats.iter().all(|&b| bars.beats.contains(&(b as f64))));
        for k in 0..40 {
            assert_eq!(starts_a_bar(&bars, 30, 12, k), k % 4 == 1, "beat {k}");
        }
    }

    #[test]
    fn the_accent_is_the_peak_next_to_the_beat() {
        let onset = [0.0, 3.0, 1.0, 0.0, 0.0, 5.0];
        assert_eq!(accents(&onset, &[2, 4]), [3.0, 5.0]);
    }

    #[test]
    fn few_beats_take_the_first_and_none_a_tempo_grid() {
        let (onset, chroma, beats) = song(4, 6, 12, 30, 2);
        let b = bars_of(&onset, &chroma, &beats, 125.0, 4);
        assert_eq!(b.downbeat, Downbeat::FirstBeat);
        assert!(b.starts().contains(&30.0));
        let b = bars_of(&[0.0; 200], &Matrix::zeros(200, N_CHROMA), &[], 0.0, 3);
        assert_eq!(b.downbeat, Downbeat::TempoGrid);
        assert!((b.beat_period() - 12.5).abs() < 1e-9);
        assert!(b.count() >= 200 / 37);
        assert!(b.starts()[0] <= 0.0);
        assert!(*b.beats.last().unwrap() >= 199.0);
    }
}
