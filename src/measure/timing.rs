//! Timing at the bar: does the dance keep to the music's bars?
//!
//! Ballroom dancers are locked to their music at the bar, not at the beat
//! (`docs/quality.md`): a waltz rises and falls once a bar, and the 4/4
//! dances plant their feet on a pattern that repeats every bar. So the
//! measure ([`bar_lock`]) takes the dance's events, locates each one in the
//! song's beat grid folded by the bar length (its *phase*, 0 to 1 over a
//! bar) and asks how much the phases agree: the phase-locking value
//! `R = |mean exp(2πi phase)|` ([`Circular`]), 1 when every event falls at
//! the same point of the bar, about `1/√n` for `n` events at random.
//!
//! The events ([`events`]):
//! - **waltz**: the hips' low points, local minima of the pelvis height
//!   (smoothed by a Gaussian of [`SMOOTH_FRAMES`]) that lie in the lowest
//!   [`LOW_SHARE`] of the heights within [`LOW_WINDOW_SECONDS`] around them
//!   (so the dips between two steps of one bar do not count);
//! - **the 4/4 styles**: the foot plants, frames where a foot becomes
//!   planted ([`super::feet::planted`]).

use std::f64::consts::TAU;

use crate::features::FPS;
use crate::motion::Style;
use crate::skeleton::joint::{WAIST_LEFT, WAIST_RIGHT};

use super::beats::gaussian_smooth;
use super::feet::planted;
use crate::skeleton::Joints;

/// σ (frames) of the Gaussian smoothing the pelvis height: 80 ms, which
/// keeps a step's dip (a third of a 2 s waltz bar) and drops marker jitter.
pub const SMOOTH_FRAMES: f64 = 2.0;

/// Span (s) around a low point within which it must be among the lowest:
/// two waltz bars at 88 BPM.
pub const LOW_WINDOW_SECONDS: f64 = 4.0;

/// Share of the heights within [`LOW_WINDOW_SECONDS`] a low point must lie
/// in.
pub const LOW_SHARE: f64 = 0.3;

/// The phase-locking value from which a dance keeps to a grid of bars:
/// twice the value of events at random over a song's 25 or so bars
/// (1/√25).
pub const KEEPS_TO_THE_BAR: f64 = 0.4;

/// The mean direction and concentration of phases on a circle.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Circular {
    /// The mean phase, 0 to 1 (0 without phases).
    pub mean: f64,
    /// The phase-locking value `|mean exp(2πi phase)|`, 0 to 1 (0 without
    /// phases).
    pub r: f64,
    /// How many phases.
    pub n: usize,
}

impl Circular {
    /// The circular mean and concentration of phases given in turns (0 to 1
    /// is once round).
    pub fn of(phases: impl IntoIterator<Item = f64>) -> Circular {
        let (mut c, mut s, mut n) = (0.0, 0.0, 0usize);
        for p in phases {
            c += (TAU * p).cos();
            s += (TAU * p).sin();
            n += 1;
        }
        if n == 0 {
            return Circular::default();
        }
        let (c, s) = (c / n as f64, s / n as f64);
        Circular {
            mean: (s.atan2(c) / TAU).rem_euclid(1.0),
            r: c.hypot(s),
            n,
        }
    }

    /// The circular standard deviation in turns, `√(−2 ln R) / 2π`
    /// (infinite for R = 0).
    pub fn spread(&self) -> f64 {
        (-2.0 * self.r.ln()).sqrt() / TAU
    }
}

/// The phase (0 to 1) of frame `t` in the beat grid `beats` (increasing
/// frames) folded by `per_bar` beats, counting the bar from the grid's first
/// beat; `None` outside the grid.
pub fn phase(t: f64, beats: &[f64], per_bar: usize) -> Option<f64> {
    let k = beats.partition_point(|&b| b <= t);
    if k == 0 || k >= beats.len() {
        return None;
    }
    let (b0, b1) = (beats[k - 1], beats[k]);
    let frac = (t - b0) / (b1 - b0);
    Some((((k - 1) % per_bar) as f64 + frac) / per_bar as f64)
}

/// The bar events of a dance in `style` (see the module's introduction).
pub fn events(poses: &[Joints], style: Style) -> Vec<usize> {
    if style == Style::WALTZ {
        hip_lows(poses)
    } else {
        foot_plants(poses)
    }
}

/// How well a dance in `style` keeps to the bar of the music beats `beats`
/// (frames of the dance): the phases of its [`events`] in the grid folded by
/// the style's [`Style::default_beats_per_bar`].
pub fn bar_lock(poses: &[Joints], beats: &[usize], style: Style) -> Circular {
    let grid: Vec<f64> = beats.iter().map(|&b| b as f64).collect();
    bar_lock_in(poses, &grid, style.default_beats_per_bar(), style)
}

/// [`bar_lock`] in a grid of beats at any frames of the dance (before its
/// start too, as a song's beats are) folded by `per_bar` beats.
pub fn bar_lock_in(poses: &[Joints], grid: &[f64], per_bar: usize, style: Style) -> Circular {
    Circular::of(
        events(poses, style)
            .into_iter()
            .filter_map(|t| phase(t as f64, grid, per_bar)),
    )
}

/// The pelvis height per frame: the mean height of the two waist sides.
pub fn pelvis_height(poses: &[Joints]) -> Vec<f64> {
    poses
        .iter()
        .map(|p| 0.5 * f64::from(p[WAIST_LEFT][1] + p[WAIST_RIGHT][1]))
        .collect()
}

/// The hips' low points: frames where the smoothed [`pelvis_height`] is a
/// strict local minimum and among the lowest [`LOW_SHARE`] of the heights
/// within [`LOW_WINDOW_SECONDS`] around it.
pub fn hip_lows(poses: &[Joints]) -> Vec<usize> {
    let h = gaussian_smooth(&pelvis_height(poses), SMOOTH_FRAMES);
    let n = h.len();
    let half = (LOW_WINDOW_SECONDS * FPS / 2.0).round() as usize;
    (1..n.saturating_sub(1))
        .filter(|&t| h[t] < h[t - 1] && h[t] <= h[t + 1])
        .filter(|&t| {
            let window = &h[t.saturating_sub(half)..(t + half + 1).min(n)];
            let below = window.iter().filter(|&&v| v < h[t]).count();
            (below as f64) < LOW_SHARE * window.len() as f64
        })
        .collect()
}

/// Foot plants: frames where either foot becomes planted after a frame
/// where it was not.
pub fn foot_plants(poses: &[Joints]) -> Vec<usize> {
    let planted = planted(poses);
    (1..planted.len())
        .filter(|&t| (0..2).any(|f| planted[t][f] && !planted[t - 1][f]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::joint::JOINTS;

    #[test]
    fn phases_that_agree_lock_and_spread_ones_do_not() {
        let locked = Circular::of([0.1, 0.12, 0.08, 0.1]);
        assert!(
            locked.r > 0.98 && (locked.mean - 0.1).abs() < 1e-3,
            "{locked:?}"
        );
        let even = Circular::of((0..12).map(|k| k as f64 / 12.0));
        assert!(even.r < 1e-9, "{even:?}");
        // Across 0: 0.95 and 0.05 average to 0, not 0.5.
        let wrap = Circular::of([0.95, 0.05]);
        assert!(wrap.mean < 1e-9 || wrap.mean > 1.0 - 1e-9, "{wrap:?}");
        assert!(Circular::of([0.3; 5]).spread() < 1e-6);
    }

    #[test]
    fn a_frame_has_a_phase_in_the_folded_grid() {
        let grid = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0];
        assert_eq!(phase(0.0, &grid, 3), Some(0.0));
        assert_eq!(phase(15.0, &grid, 3), Some(0.5));
        assert!((phase(35.0, &grid, 3).unwrap() - 0.5 / 3.0).abs() < 1e-12);
        assert_eq!(phase(-1.0, &grid, 3), None);
        assert_eq!(phase(60.0, &grid, 3), None);
    }

    /// A dancer whose pelvis dips once every `bar` frames, at `offset`, and a
    /// little between.
    fn bobbing(frames: usize, bar: f64, offset: f64) -> Vec<Joints> {
        (0..frames)
            .map(|t| {
                let x = TAU * (t as f64 - offset) / bar;
                let y = 90.0 - 6.0 * (0.5 + 0.5 * x.cos()) - 1.0 * (3.0 * x).cos();
                let mut p = [[0.0, 50.0, 0.0]; JOINTS];
                p[WAIST_LEFT][1] = y as f32;
                p[WAIST_RIGHT][1] = y as f32;
                p
            })
            .collect()
    }

    #[test]
    fn a_dancer_dipping_once_a_bar_is_locked_to_it() {
        // 88 BPM: a beat is 17.05 frames, a bar 51.1.
        let beat = 60.0 * FPS / 88.0;
        let beats: Vec<usize> = (0..60)
            .map(|k| (k as f64 * beat).round() as usize)
            .collect();
        let poses = bobbing(beats[59], 3.0 * beat, 0.0);
        let lows = hip_lows(&poses);
        // One low a bar (the small dips between do not count).
        let bars = beats[59] as f64 / (3.0 * beat);
        assert!(
            (lows.len() as f64 - bars).abs() <= 2.0,
            "{} lows, {bars} bars",
            lows.len()
        );
        let lock = bar_lock(&poses, &beats, Style::WALTZ);
        assert!(lock.r > 0.95, "{lock:?}");
        // Dipping once every 2.5 beats drifts through the bar.
        let drifting = bobbing(beats[59], 2.5 * beat, 0.0);
        assert!(bar_lock(&drifting, &beats, Style::WALTZ).r < 0.3);
    }
}
