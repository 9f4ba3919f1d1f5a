//! The dance's beat grid: the beat tracker's beats where their tempo fits
//! the style, else beats tracked again at the style's tempo.
//!
//! The tracker (librosa's algorithm, kept for the paper's features) picks
//! the strongest periodicity near 120 BPM, and on ballroom music that is
//! often not the dancer's beat: an 88 BPM waltz comes out at 115, 125 or
//! 167. Once the style is known, its competition tempo says which beat a
//! dancer counts (WDSF, in bars a minute: waltz 28-30, tango 31-33, cha-cha
//! 30-32, rumba 25-27). Where the tracker's tempo, or half of it above
//! [`super::bars::HALVE_ABOVE`] (which [`super::bars`] already counts in
//! halves), is faster than that range widened by [`SLACK`], the tracker
//! counted another beat than the dancer's, and the grid takes the strongest
//! period of the song's tempogram within the range and tracks the beats
//! again at that tempo. Otherwise the tracker's beats stand: in the range, or below it,
//! where the song is slow for the style and the choreography dances it in
//! double time. Styles without a known tempo (a studio's own) keep the
//! tracker's beats.

use super::bars::{Bars, bars_of, counted_tempo};
use super::rhythm::mean_tempogram;
use crate::features::{Analysis, FPS, beat::beat_track};
use crate::motion::Style;

/// How far outside the competition range a tempo may lie and still be the
/// style's (a fraction of the range's ends): dance music is played a little
/// off the competition tempos (the dataset's rumbas at 88-107 BPM).
pub const SLACK: f64 = 0.15;

/// A style's competition tempo in bars a minute, if it has one.
pub fn bars_per_minute(style: Style) -> Option<(f64, f64)> {
    match style {
        s if s == Style::WALTZ => Some((28.0, 30.0)),
        s if s == Style::TANGO => Some((31.0, 33.0)),
        s if s == Style::CHA_CHA => Some((30.0, 32.0)),
        s if s == Style::RUMBA => Some((25.0, 27.0)),
        _ => None,
    }
}

/// The beats a minute a dancer of `style` counts, widened by [`SLACK`].
pub fn beat_range(style: Style) -> Option<(f64, f64)> {
    let (lo, hi) = bars_per_minute(style)?;
    let per_bar = style.default_beats_per_bar() as f64;
    Some((lo * per_bar * (1.0 - SLACK), hi * per_bar * (1.0 + SLACK)))
}

/// The beats a dance is danced to.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Beat frames.
    pub beats: Vec<usize>,
    /// Their tempo, BPM (0 for a song with no beat).
    pub tempo: f64,
    /// Why the grid is not the tracker's, when it is not.
    pub reason: Option<String>,
}

/// The grid a song of `style` is danced to (see the module).
pub fn dance_grid(analysis: &Analysis, style: Style) -> Grid {
    let tracker = Grid {
        beats: analysis.beats.clone(),
        tempo: analysis.tempo,
        reason: None,
    };
    let Some((lo, hi)) = beat_range(style) else {
        return tracker;
    };
    // Below the range the song is slow for the style, and the
    // choreography dances it in double time (`choreo::slots`).
    if analysis.beats.is_empty() || tracker.counted_tempo() <= hi {
        return tracker;
    }
    let Some(tempo) = strongest_tempo(&mean_tempogram(&analysis.tempogram), lo, hi) else {
        return tracker;
    };
    let beats = beat_track(&analysis.onset, tempo);
    if beats.len() < 2 {
        return tracker;
    }
    Grid {
        reason: Some(format!(
            "the tracker's {:.1} BPM is faster than the {style}'s {lo:.0} to {hi:.0} BPM; {tempo:.1} BPM is the song's strongest beat in that range",
            analysis.tempo
        )),
        beats,
        tempo,
    }
}

impl Grid {
    /// The tempo a dancer counts on this grid: half the beats' above
    /// [`super::bars::HALVE_ABOVE`], as [`bars_of`] counts them.
    pub fn counted_tempo(&self) -> f64 {
        counted_tempo(self.tempo)
    }

    /// The bars of this grid in the song of `analysis`, `beats_per_bar`
    /// beats a bar ([`bars_of`]).
    pub fn bars(&self, analysis: &Analysis, beats_per_bar: usize) -> Bars {
        bars_of(
            &analysis.onset,
            &analysis.chroma,
            &self.beats,
            self.tempo,
            beats_per_bar,
        )
    }
}

/// The bars of the grid of [`dance_grid`], `beats_per_bar` beats a bar.
pub fn dance_bars(analysis: &Analysis, style: Style, beats_per_bar: usize) -> Bars {
    dance_grid(analysis, style).bars(analysis, beats_per_bar)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthesised tune at `bpm`, analysed.
    fn tune(bpm: f64) -> Analysis {
        use crate::audio::{Audio, SAMPLE_RATE, synth};
        let tune = synth::Tune {
            bpm,
            seconds: 20.0,
            sample_rate: SAMPLE_RATE,
            ..synth::Tune::default()
        };
        crate::features::analyze(&Audio::from_samples(synth::synthesize(&tune))).unwrap()
    }

    #[test]
    fn a_waltz_on_a_fast_count_is_tracked_again_and_the_rest_kept() {
        let fast = tune(125.0);
        assert!((fast.tempo - 125.0).abs() < 1.0, "{}", fast.tempo);
        // 125 BPM is a cha-cha's tempo: the tracker's beats stand.
        let kept = dance_grid(&fast, Style::CHA_CHA);
        assert_eq!(
            (kept.beats.as_slice(), kept.reason.as_ref()),
            (fast.beats.as_slice(), None)
        );
        // Too fast for a waltz: tracked again inside the waltz's range.
        let waltz = dance_grid(&fast, Style::WALTZ);
        let (lo, hi) = beat_range(Style::WALTZ).unwrap();
        assert!((lo..=hi).contains(&waltz.tempo), "{}", waltz.tempo);
        assert!(
            waltz
                .reason
                .as_deref()
                .unwrap()
                .contains("faster than the waltz")
        );
        assert!(
            waltz.beats.len() < fast.beats.len(),
            "{} beats",
            waltz.beats.len()
        );
        // A style of one's own keeps the tracker's beats.
        let own = dance_grid(&fast, Style::new("foxtrot").unwrap());
        assert_eq!(own.beats, fast.beats);
        // A slow song for the style is left to the double time.
        let rate = crate::audio::SAMPLE_RATE as usize;
        let period = rate * 60 / 50;
        let clicks: Vec<f32> = (0..rate * 30)
            .map(|i| if i % period < 300 { 0.8 } else { 0.0 })
            .collect();
        let slow = crate::features::analyze(&crate::audio::Audio::from_samples(clicks)).unwrap();
        assert!(
            slow.tempo < beat_range(Style::RUMBA).unwrap().0,
            "{}",
            slow.tempo
        );
        assert_eq!(dance_grid(&slow, Style::RUMBA).beats, slow.beats);
    }

    #[test]
    fn the_ranges_are_the_competition_tempos_widened() {
        let (lo, hi) = beat_range(Style::WALTZ).unwrap();
        assert!((lo - 71.4).abs() < 1e-9 && (hi - 103.5).abs() < 1e-9);
        let (lo, hi) = beat_range(Style::RUMBA).unwrap();
        assert!(lo < 88.0 && hi > 108.0);
        assert!(beat_range(Style::new("foxtrot").unwrap()).is_none());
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
