//! The dancers' own period: how often captured motion repeats, read from the
//! motion alone, so that the tempo heard in the music can be checked against
//! the dancers without any beat tracker.
//!
//! Ballroom figures repeat at the bar: a waltz rises and falls once a bar,
//! and the 4/4 dances' steps (two feet, a rumba's "quick, quick, slow", a
//! cha-cha's "two, three, cha-cha-cha") make a pattern a bar long. So the
//! measure ([`bar_period`]) takes one signal of the motion (for a waltz the
//! hips' height, [`super::timing::pelvis_height`]; for the others the feet's
//! speed over the floor, [`feet_speed`]), removes its slow drift (a moving
//! mean over [`DRIFT_SECONDS`]), and finds the lag at which it best matches
//! itself: the highest local maximum of its autocorrelation between
//! [`SHORTEST_BAR_SECONDS`] and [`LONGEST_BAR_SECONDS`] ([`repeat_period`]).
//!
//! [`beats_a_repeat`] states the result in beats of a tempo: the dancers
//! repeat every so many of its beats, which is the style's beats a bar when
//! the tempo counts the dancers' beat, and 2, 4 or 6 beats off a bar when it
//! counts half or double time, or a 3/4 beat in a 4/4 dance.

use crate::features::FPS;
use crate::motion::Style;
use crate::skeleton::Joints;
use crate::skeleton::joint::{ANKLE_LEFT, ANKLE_RIGHT};

use super::timing::pelvis_height;

/// Span (s) of the moving mean taken off a signal before its period is
/// read: two waltz bars, so a dancer's travel and a slow change of level do
/// not count as a period.
pub const DRIFT_SECONDS: f64 = 4.0;

/// The shortest bar (s) a ballroom dance has: a quickstep or jive at 50 bars
/// a minute.
pub const SHORTEST_BAR_SECONDS: f64 = 1.2;

/// The longest bar (s) looked for: 17 bars a minute, below the slowest
/// competition dance (a rumba at 25) with room for slow music.
pub const LONGEST_BAR_SECONDS: f64 = 3.6;

/// The feet's speed over the floor per frame: both ankles' horizontal
/// displacement from the frame before, summed (cm a frame; 0 for the first
/// frame).
pub fn feet_speed(poses: &[Joints]) -> Vec<f64> {
    let mut speed = vec![0.0; poses.len()];
    for t in 1..poses.len() {
        speed[t] = [ANKLE_LEFT, ANKLE_RIGHT]
            .iter()
            .map(|&j| {
                let (a, b) = (poses[t - 1][j], poses[t][j]);
                f64::from(b[0] - a[0]).hypot(f64::from(b[2] - a[2]))
            })
            .sum();
    }
    speed
}

/// The signal whose period is the bar for a dance of `style` (a waltz's
/// hips, as [`super::timing::events`] reads its bars, or the feet).
pub fn bar_signal(poses: &[Joints], style: Style) -> Vec<f64> {
    if style == Style::WALTZ {
        pelvis_height(poses)
    } else {
        feet_speed(poses)
    }
}

/// The dancers' bar (s) in `poses` of `style` (see the module); `None` when
/// the motion is too short or does not repeat within the range.
pub fn bar_period(poses: &[Joints], style: Style) -> Option<f64> {
    repeat_period(
        &bar_signal(poses, style),
        SHORTEST_BAR_SECONDS,
        LONGEST_BAR_SECONDS,
    )
}

/// `signal` (one value a frame at [`FPS`]) less its moving mean over
/// [`DRIFT_SECONDS`], the window cut short at the ends.
pub fn without_drift(signal: &[f64]) -> Vec<f64> {
    let n = signal.len();
    let half = (DRIFT_SECONDS * FPS / 2.0).round() as usize;
    let mut prefix = vec![0.0; n + 1];
    for (t, v) in signal.iter().enumerate() {
        prefix[t + 1] = prefix[t] + v;
    }
    (0..n)
        .map(|t| {
            let (a, b) = (t.saturating_sub(half), (t + half).min(n));
            signal[t] - (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// The lag (s) between `shortest` and `longest` at which `signal` (one value
/// a frame at [`FPS`]) best matches itself once its drift is removed: the
/// highest local maximum of the autocorrelation there, refined between
/// frames by a parabola. `None` when there is none (a signal too short, flat,
/// or falling all through the range).
pub fn repeat_period(signal: &[f64], shortest: f64, longest: f64) -> Option<f64> {
    let x = without_drift(signal);
    let first = ((shortest * FPS).floor() as usize).max(1);
    let last = (longest * FPS).ceil() as usize;
    if x.len() < 2 * (last + 1) {
        return None;
    }
    let energy: f64 = x.iter().map(|v| v * v).sum();
    if energy <= 0.0 {
        return None;
    }
    let r: Vec<f64> = (0..=last + 1)
        .map(|k| x.iter().zip(&x[k..]).map(|(a, b)| a * b).sum::<f64>() / energy)
        .collect();
    let k = (first..=last)
        .filter(|&k| r[k] >= r[k - 1] && r[k] >= r[k + 1])
        .max_by(|&a, &b| r[a].total_cmp(&r[b]))?;
    let shift = crate::stats::parabolic_peak(r[k - 1], r[k], r[k + 1]);
    Some((k as f64 + shift) / FPS)
}

/// How many beats of `tempo` (BPM) a repeat of `period` seconds spans,
/// rounded to the nearest beat; `None` without a tempo.
pub fn beats_a_repeat(period: f64, tempo: f64) -> Option<usize> {
    (tempo > 0.0 && period.is_finite()).then(|| (period * tempo / 60.0).round() as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::joint::{JOINTS, WAIST_LEFT, WAIST_RIGHT};

    /// A dancer whose hips rise and fall every `bar` seconds and whose feet
    /// step (move forward, then stand) twice a bar, over a slow drift.
    fn dancing(seconds: f64, bar: f64) -> Vec<Joints> {
        let frames = (seconds * FPS) as usize;
        (0..frames)
            .map(|t| {
                let s = t as f64 / FPS;
                let phase = (s / bar).fract();
                let mut p = [[0.0f32; 3]; JOINTS];
                let hips = 95.0 + 4.0 * (std::f64::consts::TAU * phase).cos() + 0.5 * s;
                p[WAIST_LEFT][1] = hips as f32;
                p[WAIST_RIGHT][1] = hips as f32;
                // The left foot steps in the first half bar, the right in
                // the second: each travels 30 cm in its first quarter bar.
                let travelled = |start: f64| {
                    let steps = (s / bar).floor() * 30.0;
                    let within = ((phase - start) * 4.0).clamp(0.0, 1.0);
                    (steps + 30.0 * within) as f32
                };
                p[ANKLE_LEFT][0] = travelled(0.0);
                p[ANKLE_RIGHT][0] = travelled(0.5);
                p
            })
            .collect()
    }

    #[test]
    fn the_bar_is_read_from_the_hips_and_from_the_feet() {
        let poses = dancing(60.0, 2.04);
        let waltz = bar_period(&poses, Style::WALTZ).unwrap();
        assert!((waltz - 2.04).abs() < 0.03, "waltz bar {waltz}");
        let rumba = bar_period(&poses, Style::RUMBA).unwrap();
        assert!((rumba - 2.04).abs() < 0.03, "rumba bar {rumba}");
        // A waltz bar at 88 BPM is 3 of its beats, 4 of a 117 BPM tracker's.
        assert_eq!(beats_a_repeat(waltz, 88.2), Some(3));
        assert_eq!(beats_a_repeat(waltz, 117.6), Some(4));
        assert_eq!(beats_a_repeat(waltz, 0.0), None);
    }

    #[test]
    fn still_or_short_motion_has_no_period() {
        let still = vec![[[0.0f32; 3]; JOINTS]; 500];
        assert_eq!(bar_period(&still, Style::WALTZ), None);
        assert_eq!(bar_period(&dancing(5.0, 2.0), Style::WALTZ), None);
    }
}
