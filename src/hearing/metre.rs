//! The metre: how long a bar lasts and how many beats it holds, heard from
//! the music's own repetitions, not from the style.
//!
//! Music repeats itself bar by bar: the harmony changes on the bar line, a
//! bar's timbre comes back in the next bar, and its rhythm recurs. So a
//! song's bar is the lag at which it is most like itself (the recurrence
//! idea of Gouyon and Herrera, AES 2003, on frames instead of beat
//! segments, which spares it the beat tracker's errors). Three curves, one
//! value per lag from 1 to [`MAX_LAG`] frames, each with its slow trend
//! removed (less the mean of [`DETREND`] lags either side) and scaled to
//! unit spread over the lags, are summed: the autocorrelation of the
//! *chroma novelty* (the cosine distance between the chroma of the
//! quarter second before and after each frame; weighted twice, as chord
//! changes mark the bar most plainly) and the self-similarity of the chroma
//! and of the timbre (MFCC 1 to 12), each a mean cosine between frames a lag
//! apart. The bar is the lag `P` between [`BAR_FRAMES`] (1.4 to 4 s) whose
//! curve, at `P` and `2P` (bars come in pairs), is highest.
//!
//! How many beats fill that bar is read from the onset autocorrelation (the
//! mean tempogram, detrended and scaled alike): a bar of 3 beats has pulses
//! at a third and a sixth of it, one of 4 beats at a quarter and an eighth.
//! Whichever pair is stronger gives the metre; how much stronger (in the
//! curve's spreads) than the best rival, the other pair or a bar of 5 (a
//! fifth and a tenth), is the pulses' confidence, `1 - exp(-margin)`. The
//! bar's own confidence is how much more the music recurs at the bar than at
//! the bar of the other metre on the same beat (4/3 of a triple bar, 3/4 of
//! a duple one), `1 - exp(-margin / 2)`: a click track recurs at every
//! beat alike. The metre's confidence is their product. A recurrence
//! of two bars (a phrase) keeps the metre and gives a beat slower than
//! [`SLOWEST_BEAT`]; the bar is then halved. No weights are learned.
//!
//! How well this agrees with a published downbeat tracker (madmom) on the
//! dataset and on music it was not tuned on: docs/features.md.

use crate::features::chroma::N_CHROMA;
use crate::features::{Analysis, FPS, Matrix};
use std::ops::RangeInclusive;

/// The longest lag the curves are computed to: two of the longest bars.
pub const MAX_LAG: usize = 2 * *BAR_FRAMES.end();

/// The lengths a bar may have, frames (1.4 to 4 s: from a fast 2/4 to a
/// slow rumba's 4/4 at 60 BPM).
pub const BAR_FRAMES: RangeInclusive<usize> = 35..=100;

/// Lags either side whose mean is the trend a curve's peaks stand on.
pub const DETREND: usize = 9;

/// The slowest beat a dancer counts, BPM: a bar whose beat would be slower
/// was two bars.
pub const SLOWEST_BEAT: f64 = 70.0;

/// Frames either side of each frame whose chroma [`chroma_novelty`]
/// compares (a quarter second).
pub const CHANGE_HALF_WINDOW: usize = 6;

/// The fewest frames a metre is heard in: the longest lag and 2 s more.
pub const MIN_FRAMES: usize = MAX_LAG + 50;

/// Frames over which the confidence reaches its full value (30 s); a
/// shorter song's confidence is scaled down in proportion.
pub const FULL_CONFIDENCE_FRAMES: usize = 750;

/// A metre at or above this confidence is called sure.
pub const SURE: f64 = 0.5;

/// The beats a bar the metre can hear.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Three beats a bar (3/4, and 6/8 counted in its eighths' threes).
    Triple,
    /// Two or four beats a bar (2/4 and 4/4 both come out as 4).
    Duple,
}

impl Kind {
    /// Beats a bar: 3 or 4.
    pub fn beats_per_bar(self) -> usize {
        match self {
            Kind::Triple => 3,
            Kind::Duple => 4,
        }
    }
}

/// A metre heard in a song.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Metre {
    /// Three or four beats a bar.
    pub kind: Kind,
    /// The bar's length, frames.
    pub bar: f64,
    /// 0 to 1: how clearly the pulses speak for this metre over the other,
    /// scaled down for songs under 30 s.
    pub confidence: f64,
    /// The pulse strength at a third and a sixth of the bar.
    pub triple: f64,
    /// The pulse strength at a quarter and an eighth of it.
    pub duple: f64,
    /// The pulse strength at a fifth and a tenth of it: music in 5 has
    /// neither metre.
    pub quintuple: f64,
    /// How much more the music recurs at the bar than at the other metre's
    /// bar on the same beat.
    pub recurs: f64,
}

impl Metre {
    /// Beats a bar: 3 or 4.
    pub fn beats_per_bar(&self) -> usize {
        self.kind.beats_per_bar()
    }

    /// The beat a dancer counts, frames.
    pub fn beat(&self) -> f64 {
        self.bar / self.beats_per_bar() as f64
    }

    /// The counted tempo, BPM.
    pub fn tempo(&self) -> f64 {
        60.0 * FPS / self.beat()
    }

    /// Whether the confidence reaches [`SURE`].
    pub fn sure(&self) -> bool {
        self.confidence >= SURE
    }
}

/// A metre heard, in words for the user: "4 beats a bar (0.93 sure)",
/// with ", a guess" under [`SURE`], or why there is none.
pub fn describe(heard: Option<Metre>) -> String {
    match heard {
        Some(m) if m.sure() => {
            format!(
                "{} beats a bar ({:.2} sure)",
                m.beats_per_bar(),
                m.confidence
            )
        }
        Some(m) => format!(
            "{} beats a bar, a guess ({:.2} sure)",
            m.beats_per_bar(),
            m.confidence
        ),
        None => "4 beats a bar, a guess (too short to hear a metre)".to_string(),
    }
}

/// The metre of a song, or `None` when it is shorter than [`MIN_FRAMES`].
pub fn metre(analysis: &Analysis) -> Option<Metre> {
    let frames = analysis.chroma.rows();
    if frames < MIN_FRAMES || analysis.mfcc.rows() < frames {
        return None;
    }
    let change = unit_spread(&detrended(&autocorrelation(&chroma_novelty(
        &analysis.chroma,
    ))));
    let chroma = unit_spread(&detrended(&self_similarity(&analysis.chroma, 0..N_CHROMA)));
    let timbre = unit_spread(&detrended(&self_similarity(&analysis.mfcc, 1..13)));
    let curve: Vec<f64> = (0..=MAX_LAG)
        .map(|l| 2.0 * change[l] + chroma[l] + timbre[l])
        .collect();
    let bar = BAR_FRAMES
        .map(|p| (p, curve[p] + curve[2 * p]))
        .fold((0, f64::MIN), |b, (p, s)| if s > b.1 { (p, s) } else { b })
        .0 as f64;
    let pulse = unit_spread(&detrended(&super::rhythm::mean_tempogram(
        &analysis.tempogram,
    )));
    let triple = near(&pulse, bar / 3.0) + near(&pulse, bar / 6.0);
    let duple = near(&pulse, bar / 4.0) + near(&pulse, bar / 8.0);
    let quintuple = near(&pulse, bar / 5.0) + near(&pulse, bar / 10.0);
    let kind = if triple > duple {
        Kind::Triple
    } else {
        Kind::Duple
    };
    let margin = triple.max(duple) - triple.min(duple).max(quintuple);
    let other_bar = match kind {
        Kind::Triple => bar * 4.0 / 3.0,
        Kind::Duple => bar * 3.0 / 4.0,
    };
    let recurs = near(&curve, bar) - near(&curve, other_bar);
    let short = (frames as f64 / FULL_CONFIDENCE_FRAMES as f64).min(1.0);
    let pulses = 1.0 - (-margin.max(0.0)).exp();
    let bars = 1.0 - (-recurs.max(0.0) / 2.0).exp();
    let mut heard = Metre {
        kind,
        bar,
        confidence: short * pulses * bars,
        triple,
        duple,
        quintuple,
        recurs,
    };
    if heard.tempo() < SLOWEST_BEAT {
        heard.bar /= 2.0;
    }
    Some(heard)
}

/// Per frame, the cosine distance between the summed chroma of the
/// [`CHANGE_HALF_WINDOW`] frames before it and of those from it on (0 at
/// the song's ends and where either side is silent).
pub fn chroma_novelty(chroma: &Matrix) -> Vec<f64> {
    let n = chroma.rows();
    let w = CHANGE_HALF_WINDOW;
    let mut sums = vec![[0.0f64; N_CHROMA]; n + 1];
    for t in 0..n {
        let mut next = sums[t];
        for (s, &c) in next.iter_mut().zip(chroma.row(t)) {
            *s += f64::from(c);
        }
        sums[t + 1] = next;
    }
    let side = |from: usize, to: usize| -> [f64; N_CHROMA] {
        std::array::from_fn(|k| sums[to][k] - sums[from][k])
    };
    (0..n)
        .map(|t| {
            if t < w || t + w > n {
                return 0.0;
            }
            cosine_distance(&side(t - w, t), &side(t, t + w))
        })
        .collect()
}

fn cosine_distance(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let denom = norm(a) * norm(b);
    if denom > 1e-9 { 1.0 - dot / denom } else { 0.0 }
}

/// The autocorrelation of a standardised series at lags 0 to [`MAX_LAG`]:
/// the mean product of values a lag apart (0 for a constant series).
pub fn autocorrelation(x: &[f64]) -> Vec<f64> {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let z: Vec<f64> = if sd > 1e-12 {
        x.iter().map(|v| (v - mean) / sd).collect()
    } else {
        vec![0.0; x.len()]
    };
    (0..=MAX_LAG)
        .map(|l| mean_product(&z[..z.len().saturating_sub(l)], &z[l.min(z.len())..]))
        .collect()
}

fn mean_product(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>() / a.len() as f64
}

/// The mean cosine between frames a lag apart, at lags 0 to [`MAX_LAG`],
/// of the columns `cols` of `features`, each standardised over the frames
/// first (so a loud column does not outweigh the others).
pub fn self_similarity(features: &Matrix, cols: std::ops::Range<usize>) -> Vec<f64> {
    let n = features.rows();
    let dims = cols.len();
    let mut z = vec![0.0f64; n * dims];
    for (j, c) in cols.enumerate() {
        let column = features.column(c);
        let mean = column.iter().map(|&v| f64::from(v)).sum::<f64>() / n as f64;
        let var = column
            .iter()
            .map(|&v| (f64::from(v) - mean).powi(2))
            .sum::<f64>()
            / n as f64;
        let sd = var.sqrt().max(1e-9);
        for (t, &v) in column.iter().enumerate() {
            z[t * dims + j] = (f64::from(v) - mean) / sd;
        }
    }
    for row in z.chunks_mut(dims) {
        let norm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 1e-9 {
            row.iter_mut().for_each(|v| *v /= norm);
        }
    }
    (0..=MAX_LAG)
        .map(|l| {
            if l >= n {
                return 0.0;
            }
            let pairs = n - l;
            let sum: f64 = (0..pairs)
                .map(|t| {
                    let (a, b) = (&z[t * dims..][..dims], &z[(t + l) * dims..][..dims]);
                    a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>()
                })
                .sum();
            sum / pairs as f64
        })
        .collect()
}

/// A curve less its trend: each lag's value less the mean of the lags
/// [`DETREND`] either side (lag 0 left out, being 1 by definition).
pub fn detrended(curve: &[f64]) -> Vec<f64> {
    (0..curve.len())
        .map(|l| {
            let lo = l.saturating_sub(DETREND).max(1);
            let hi = (l + DETREND + 1).min(curve.len());
            if lo >= hi {
                return 0.0;
            }
            curve[l] - curve[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
        })
        .collect()
}

/// A curve over its standard deviation at lags 8 to [`MAX_LAG`] (the
/// lags a beat or bar can have), cut to lags 0 to [`MAX_LAG`].
pub fn unit_spread(curve: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = curve.iter().copied().take(MAX_LAG + 1).collect();
    out.resize(MAX_LAG + 1, 0.0);
    let span = &out[8..];
    let n = span.len() as f64;
    let mean = span.iter().sum::<f64>() / n;
    let sd = (span.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    if sd > 1e-12 {
        out.iter_mut().for_each(|v| *v /= sd);
    }
    out
}

/// The curve's largest value within one lag of `lag`, read between lags by
/// straight lines.
fn near(curve: &[f64], lag: f64) -> f64 {
    (0..=8)
        .map(|k| lag - 1.0 + f64::from(k) / 4.0)
        .map(|x| {
            let i = x.floor().max(0.0) as usize;
            let f = x - i as f64;
            match (curve.get(i), curve.get(i + 1)) {
                (Some(a), Some(b)) => a * (1.0 - f) + b * f,
                _ => 0.0,
            }
        })
        .fold(f64::MIN, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::audio::{Audio, SAMPLE_RATE, synth};

    fn tune(bpm: f64, beats_per_bar: usize, seconds: f64) -> Analysis {
        let tune = synth::Tune {
            bpm,
            beats_per_bar,
            seconds,
            sample_rate: SAMPLE_RATE,
        };
        crate::features::analyze(&Audio::from_samples(synth::synthesize(&tune))).unwrap()
    }

    #[test]
    fn synthesised_waltzes_are_triple_and_marches_duple_at_their_tempo() {
        for (bpm, per_bar) in [(90.0, 3), (125.0, 4), (100.0, 4), (80.0, 4)] {
            let m = metre(&tune(bpm, per_bar, 40.0)).unwrap();
            assert_eq!(m.beats_per_bar(), per_bar, "{bpm} BPM in {per_bar}: {m:?}");
            assert!((m.tempo() / bpm - 1.0).abs() < 0.05, "{bpm}: {m:?}");
            assert!(m.sure(), "{m:?}");
        }
    }

    #[test]
    fn a_short_clip_has_no_metre_and_a_shorter_one_less_confidence() {
        assert_eq!(metre(&tune(125.0, 4, 8.0)), None);
        let short = metre(&tune(125.0, 4, 20.0)).unwrap();
        let long = metre(&tune(125.0, 4, 40.0)).unwrap();
        assert!(short.confidence < long.confidence, "{short:?} {long:?}");
    }

    #[test]
    fn a_chord_change_is_a_peak_of_chroma_novelty() {
        let mut chroma = Matrix::zeros(100, N_CHROMA);
        for t in 0..100 {
            chroma.row_mut(t)[(t / 25) * 3] = 1.0;
        }
        let change = chroma_novelty(&chroma);
        assert_eq!(change[50], 1.0);
        assert_eq!(change[40], 0.0);
        assert_eq!(change[2], 0.0);
    }

    #[test]
    fn curves_peak_at_their_period() {
        let x: Vec<f64> = (0..600).map(|t| f64::from(t % 40 == 0)).collect();
        let curve = unit_spread(&detrended(&autocorrelation(&x)));
        let top = (30..=MAX_LAG).max_by(|&a, &b| curve[a].total_cmp(&curve[b]));
        assert!(matches!(top, Some(40 | 80 | 120 | 160 | 200)), "{top:?}");
        assert_eq!(autocorrelation(&[1.0; 50])[10], 0.0);
        assert!(near(&curve, 40.5) >= curve[40]);
    }
}
