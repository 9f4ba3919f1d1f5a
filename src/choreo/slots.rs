//! The slots a choreography fills: the song's bars at the dance's beat.
//!
//! The song's bar grid ([`crate::hearing::bars`]) counts the music's beats.
//! A dancer keeps to their own step rate, though: a waltz step takes about
//! 0.7 s whether the band plays 88 or 176 BPM. So the grid is re-counted at
//! the beat closest to the library's ([`cut`]): while the song's beat
//! is more than √2 times the units' median beat, each beat is split in two
//! (double time: two steps a beat); while it is less than 1/√2 times, every
//! other beat is dropped (half time: a step every two beats). Each slot is
//! then `beats_per_bar` of those beats, from a downbeat of the song's grid.

use std::f64::consts::SQRT_2;

use crate::hearing::bars::Bars;

/// One bar to dance: its beats, from its downbeat to the next slot's, as
/// fractional frames of the song.
#[derive(Clone, Debug, PartialEq)]
pub struct Slot {
    /// The beats (`beats_per_bar + 1` of them).
    pub beats: Vec<f64>,
}

impl Slot {
    /// The first frame of the slot.
    pub fn start(&self) -> f64 {
        self.beats[0]
    }

    /// The frame where the next slot starts.
    pub fn end(&self) -> f64 {
        *self.beats.last().unwrap_or(&0.0)
    }
}

/// How the song's beats were re-counted for the dance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Time {
    /// One dance beat a music beat.
    Normal,
    /// Each music beat split into this many dance beats (2, 4, ...).
    Double(usize),
    /// A dance beat every this many music beats (2, 4, ...).
    Half(usize),
}

/// The song's bars re-counted at the dance's beat, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct DanceGrid {
    /// The slots, covering the song.
    pub slots: Vec<Slot>,
    /// How the beats were re-counted.
    pub time: Time,
}

/// The song's bars re-counted for units whose median beat is `unit_beat`
/// frames (see the module's introduction), in slots of `beats_per_bar`
/// beats.
pub fn cut(bars: &Bars, unit_beat: f64, beats_per_bar: usize) -> DanceGrid {
    let per_bar = beats_per_bar.max(1);
    let song_beat = bars.beat_period();
    let mut beats = bars.beats.clone();
    let mut time = Time::Normal;
    let mut ratio = song_beat / unit_beat.max(1e-9);
    while ratio > SQRT_2 && beats.len() >= 2 {
        beats = split(&beats);
        ratio /= 2.0;
        time = match time {
            Time::Double(n) => Time::Double(2 * n),
            _ => Time::Double(2),
        };
    }
    while ratio < 1.0 / SQRT_2 && beats.len() > 2 * per_bar {
        beats = beats.iter().copied().step_by(2).collect();
        ratio *= 2.0;
        time = match time {
            Time::Half(n) => Time::Half(2 * n),
            _ => Time::Half(2),
        };
    }
    // The grid starts on a downbeat; carry it on to a whole number of slots.
    let gap = match beats.as_slice() {
        [.., a, b] => b - a,
        _ => unit_beat,
    };
    while !(beats.len() - 1).is_multiple_of(per_bar) {
        let last = *beats.last().unwrap_or(&0.0);
        beats.push(last + gap);
    }
    let slots = beats
        .windows(per_bar + 1)
        .step_by(per_bar)
        .map(|w| Slot { beats: w.to_vec() })
        .collect();
    DanceGrid { slots, time }
}

/// Every beat split in two at its midpoint.
fn split(beats: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * beats.len());
    for w in beats.windows(2) {
        out.push(w[0]);
        out.push(0.5 * (w[0] + w[1]));
    }
    out.extend(beats.last());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hearing::bars::Downbeat;

    fn grid(period: f64, count: usize, per_bar: usize) -> Bars {
        Bars {
            beats: (0..count).map(|k| k as f64 * period - 3.0).collect(),
            beats_per_bar: per_bar,
            downbeat: Downbeat::FirstBeat,
        }
    }

    #[test]
    fn a_song_at_the_units_tempo_keeps_its_bars() {
        let g = cut(&grid(17.0, 31, 3), 17.0, 3);
        assert_eq!(g.time, Time::Normal);
        assert_eq!(g.slots.len(), 10);
        assert_eq!(g.slots[1].beats, [48.0, 65.0, 82.0, 99.0]);
        assert!(g.slots.windows(2).all(|w| w[0].end() == w[1].start()));
    }

    #[test]
    fn slow_music_is_danced_in_double_time_and_fast_in_half() {
        // 40 BPM (37.5 frames a beat) for units at 12.5 frames: split twice.
        let g = cut(&grid(37.5, 21, 4), 12.5, 4);
        assert_eq!(g.time, Time::Double(4));
        assert!((g.slots[0].beats[1] - g.slots[0].beats[0] - 9.375).abs() < 1e-9);
        assert!(g.slots.len() >= 20);
        // 220 BPM (6.8 frames) for units at 13: every other beat.
        let g = cut(&grid(6.8, 41, 4), 13.0, 4);
        assert_eq!(g.time, Time::Half(2));
        assert!((g.slots[0].beats[1] - g.slots[0].beats[0] - 13.6).abs() < 1e-9);
        assert_eq!(g.slots.len(), 5);
    }

    #[test]
    fn a_grid_that_does_not_divide_is_carried_on_to_whole_slots() {
        let g = cut(&grid(10.0, 12, 4), 10.0, 4);
        assert_eq!(g.slots.len(), 3);
        assert_eq!(g.slots[2].beats, [77.0, 87.0, 97.0, 107.0, 117.0]);
    }
}
