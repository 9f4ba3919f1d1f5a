//! What a dancer counts: the one place the beat tracker's beats become the
//! beats and bars a song is danced, built from and judged on.
//!
//! The features keep librosa's tracker (it feeds the paper's temporal
//! indexes), which picks the strongest pulse near 120 BPM: on ballroom
//! music often not the dancer's beat (an 87 BPM waltz comes out at 115, 125
//! or 167). The metre ([`super::metre`]) hears the bar and its beat from the
//! music itself; [`count`] then decides, once, what to count:
//!
//! - the tracker's beats, where their tempo is within [`AGREES`] of the
//!   heard beat's, or within the danced style's beat range
//!   ([`crate::motion::Style::beat_range`]) ([`Counting::Tracker`]);
//! - every other tracked beat, where the tracker counted halves (its tempo
//!   twice the heard one; the set with the larger mean accent is kept)
//!   ([`Counting::Halved`]);
//! - else the beats tracked again at the song's strongest tempo within
//!   [`AGREES`] of the heard beat ([`Counting::TrackedAgain`]).
//!
//! A tracker tempo the style is danced at stands even where the bar heard
//! says another beat: DANCE_R_5, an 80 BPM rumba by its bar (and by madmom),
//! tracked at 107, danced worse at 80 than at 107 on most of the
//! evaluation's rows, the units of the library's rumbas being cut at 88 to 94
//! BPM (docs/choreography.md, "The counted beat").
//!
//! A song too short for a metre (under [`super::metre::MIN_FRAMES`]), or
//! whose metre is unsure, keeps the tracker's beats, halved above
//! [`HALVE_ABOVE`] BPM ([`tracked`]). The
//! bars on the counted beats come from [`Count::bars`]: the library build,
//! the dance and the evaluation all cut their bars there. The library build
//! counts its captures with [`tracked`]: cutting them on the beats heard
//! took five waltzes into the library whose feet then skated more
//! (docs/choreography.md).

use super::bars::{Bars, MIN_BEATS, accents, bars_of};
use super::metre::Metre;
use super::rhythm::{mean_tempogram, strongest_tempo};
use crate::features::{Analysis, beat::beat_track};
use crate::motion::Style;

/// How far (a fraction) the tracker's tempo, or half of it, may lie from the
/// heard beat's and still be the beat the dancer counts.
pub const AGREES: f64 = 0.12;

/// Without a metre, tracker tempos above this (BPM) are taken to count half
/// beats: the fastest ballroom beat (a quickstep or jive, 50 bars a minute)
/// is about 200 BPM, while waltzes come out of the tracker at 167.
pub const HALVE_ABOVE: f64 = 160.0;

/// Which beats are counted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Counting {
    /// The tracker's.
    Tracker,
    /// Every other one of the tracker's.
    Halved,
    /// Beats tracked again at the heard tempo.
    TrackedAgain,
}

/// What a dancer counts in a song.
#[derive(Debug, Clone, PartialEq)]
pub struct Count {
    /// The metre heard, if the song is long enough for one.
    pub metre: Option<Metre>,
    /// The counted beats, frames.
    pub beats: Vec<usize>,
    /// Their tempo, BPM (0 for a song with no beat).
    pub tempo: f64,
    /// Where they come from.
    pub counting: Counting,
    /// Why they are not the tracker's, when they are not.
    pub reason: Option<String>,
}

/// The beats a dancer counts in a song whose metre is `heard`
/// ([`super::metre::metre`]), danced as `style` when it is known (see the
/// module).
pub fn count(analysis: &Analysis, heard: Option<Metre>, style: Option<Style>) -> Count {
    let tracker = analysis.tempo;
    let beats = &analysis.beats;
    let halves =
        |heard_tempo: f64| beats.len() >= 2 * MIN_BEATS && agrees(tracker / 2.0, heard_tempo);
    let kept = |counting: Counting, beats: Vec<usize>, tempo: f64| Count {
        metre: heard,
        beats,
        tempo,
        counting,
        reason: None,
    };
    let Some(m) = heard.filter(|m| m.sure() && !beats.is_empty()) else {
        return Count {
            metre: heard,
            ..tracked(analysis)
        };
    };
    let target = m.tempo();
    let danced = style
        .and_then(Style::beat_range)
        .is_some_and(|(lo, hi)| (lo..=hi).contains(&tracker));
    if agrees(tracker, target) || danced {
        return kept(Counting::Tracker, beats.clone(), tracker);
    }
    if halves(target) {
        return Count {
            reason: Some(format!(
                "the tracker's {tracker:.1} BPM counts half beats of the {target:.1} BPM beat heard in the music"
            )),
            ..kept(Counting::Halved, on_beats(analysis), tracker / 2.0)
        };
    }
    let again = strongest_tempo(
        &mean_tempogram(&analysis.tempogram),
        target * (1.0 - AGREES),
        target * (1.0 + AGREES),
    )
    .map(|tempo| (tempo, beat_track(&analysis.onset, tempo)))
    .filter(|(_, b)| b.len() >= 2);
    let Some((tempo, again)) = again else {
        return kept(Counting::Tracker, beats.clone(), tracker);
    };
    Count {
        reason: Some(format!(
            "the tracker's {tracker:.1} BPM is not the {target:.1} BPM beat of the {:.1} s bar heard in the music; tracked again at {tempo:.1} BPM",
            m.bar / crate::features::FPS
        )),
        metre: heard,
        beats: again,
        tempo,
        counting: Counting::TrackedAgain,
    }
}

/// The tracker's beats as counted without a metre: halved where its tempo
/// is above [`HALVE_ABOVE`] BPM (and it has at least twice [`MIN_BEATS`]
/// beats). What [`count`] falls back on, and what the unit library's
/// captures are cut on.
pub fn tracked(analysis: &Analysis) -> Count {
    let halved = analysis.tempo > HALVE_ABOVE && analysis.beats.len() >= 2 * MIN_BEATS;
    let (beats, tempo, counting) = if halved {
        (on_beats(analysis), analysis.tempo / 2.0, Counting::Halved)
    } else {
        (analysis.beats.clone(), analysis.tempo, Counting::Tracker)
    };
    Count {
        metre: None,
        beats,
        tempo,
        counting,
        reason: None,
    }
}

/// Whether `tempo` is within [`AGREES`] of `target`.
fn agrees(tempo: f64, target: f64) -> bool {
    (tempo / target - 1.0).abs() <= AGREES
}

/// Every other tracked beat: the set (odd or even) with the larger mean
/// accent.
fn on_beats(analysis: &Analysis) -> Vec<usize> {
    let accent = accents(&analysis.onset, &analysis.beats);
    let mean = |parity: usize| {
        let a: Vec<f64> = accent.iter().copied().skip(parity).step_by(2).collect();
        a.iter().sum::<f64>() / a.len().max(1) as f64
    };
    let parity = usize::from(mean(1) > mean(0));
    analysis
        .beats
        .iter()
        .copied()
        .skip(parity)
        .step_by(2)
        .collect()
}

impl Count {
    /// The song's bars on the counted beats, `beats_per_bar` beats a bar
    /// (the style's, which is the heard metre's unless a style of another
    /// metre was asked for).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::audio::{Audio, SAMPLE_RATE, synth};
    use crate::hearing::metre::metre;

    fn count_of(song: &Analysis, style: Option<Style>) -> Count {
        count(song, metre(song), style)
    }

    fn tune(bpm: f64, beats_per_bar: usize) -> Analysis {
        let tune = synth::Tune {
            bpm,
            beats_per_bar,
            seconds: 30.0,
            sample_rate: SAMPLE_RATE,
        };
        crate::features::analyze(&Audio::from_samples(synth::synthesize(&tune))).unwrap()
    }

    #[test]
    fn a_tracker_on_the_heard_beat_is_kept_and_off_it_tracked_again() {
        let song = tune(125.0, 4);
        let kept = count_of(&song, None);
        assert_eq!(kept.counting, Counting::Tracker, "{kept:?}");
        assert_eq!(kept.beats, song.beats);
        assert_eq!(kept.bars(&song, 4).beats_per_bar, 4);
        // The same song with the tracker's beats at 3/2 of the beat.
        let mut off = song.clone();
        off.tempo = 125.0 * 1.5;
        off.beats = (0..off.beats.len() * 3 / 2).map(|k| 5 + k * 8).collect();
        let again = count_of(&off, None);
        assert_eq!(again.counting, Counting::TrackedAgain, "{again:?}");
        assert!((again.tempo - 125.0).abs() < 125.0 * AGREES, "{again:?}");
        assert!(again.reason.unwrap().contains("tracked again"));
        // A tracker tempo the style is danced at stands: 187.5 BPM is no
        // cha-cha's, but a style of one's own has no range to keep it in.
        assert_eq!(
            count_of(&off, Some(Style::CHA_CHA)).counting,
            Counting::TrackedAgain
        );
        let mut fits = off.clone();
        fits.tempo = 140.0;
        assert_eq!(
            count_of(&fits, Some(Style::CHA_CHA)).counting,
            Counting::Tracker
        );
        assert_eq!(count_of(&fits, None).counting, Counting::TrackedAgain);
    }

    #[test]
    fn half_beats_are_halved() {
        let mut song = tune(90.0, 3);
        let beats = song.beats.clone();
        song.tempo = 180.0;
        song.beats = beats
            .windows(2)
            .flat_map(|w| [w[0], (w[0] + w[1]) / 2])
            .collect();
        let c = count_of(&song, Some(Style::WALTZ));
        assert_eq!(c.counting, Counting::Halved, "{c:?}");
        assert_eq!(c.metre.map(|m| m.beats_per_bar()), Some(3));
        assert!(c.beats.len() * 2 <= song.beats.len() + 1);
    }
}
