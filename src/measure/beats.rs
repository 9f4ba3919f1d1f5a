//! Beat alignment: kinematic beats (local minima of the joint speed) against
//! the music's beats, in Bailando's definition and in FACT's.
//!
//! Both scores are `mean exp(-d² / (2 σ²))` with [`SIGMA_SECONDS`] = 50 ms;
//! they differ in what the mean runs over and how the kinematic beats are
//! found:
//!
//! - **Bailando** ([`bas_bailando`]): the speed envelope is the mean joint
//!   speed, smoothed with a Gaussian of [`SMOOTH_FRAMES`] frames; kinematic
//!   beats are its strict local minima; the mean runs over the **music**
//!   beats, `d` being the distance to the nearest kinematic beat.
//! - **FACT** ([`bas_fact`]): the envelope is the summed joint speed, not
//!   smoothed; kinematic beats are minima over ±[`FACT_ORDER`] frames; the
//!   mean runs over the **kinematic** beats, `d` being the distance to the
//!   nearest music beat.
//!
//! The two are not comparable with each other.

use crate::features::FPS;

use crate::skeleton::Joints;

/// The σ of the alignment Gaussian: 50 ms (Bailando's 3 frames at 60 fps).
pub const SIGMA_SECONDS: f64 = 0.05;

/// The σ (frames) of the Gaussian smoothing the speed envelope in Bailando's
/// definition: its 5 frames at 60 fps are 83 ms, 2 frames at 25 fps.
pub const SMOOTH_FRAMES: f64 = 2.0;

/// The half-width (frames) of FACT's local-minimum test: its 10 frames at
/// 60 fps are 167 ms, 4 frames at 25 fps.
pub const FACT_ORDER: usize = 4;

/// Mean speed (cm/s) of the joints from frame `t` to `t + 1`, one value per
/// step (one fewer than the frames).
pub fn mean_joint_speed(poses: &[Joints]) -> Vec<f64> {
    poses
        .windows(2)
        .map(|w| {
            let sum: f64 = w[0].iter().zip(&w[1]).map(|(a, b)| distance(a, b)).sum();
            sum * FPS / w[0].len().max(1) as f64
        })
        .collect()
}

/// Euclidean distance of two points (cm).
pub(super) fn distance(a: &[f32; 3], b: &[f32; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| f64::from(q - p).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// A signal convolved with a Gaussian of `sigma` samples, truncated at 4 σ,
/// the edges extended by reflection (`d c b a | a b c d`).
pub fn gaussian_smooth(x: &[f64], sigma: f64) -> Vec<f64> {
    if x.is_empty() || sigma <= 0.0 {
        return x.to_vec();
    }
    let radius = (4.0 * sigma + 0.5) as isize;
    let kernel: Vec<f64> = (-radius..=radius)
        .map(|k| (-(k * k) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let norm: f64 = kernel.iter().sum();
    let n = x.len() as isize;
    let at = |i: isize| {
        // Reflect until the index lies inside (a short signal may need
        // several reflections).
        let period = 2 * n;
        let m = i.rem_euclid(period);
        let j = if m < n { m } else { period - 1 - m };
        x[j as usize]
    };
    (0..n)
        .map(|t| {
            kernel
                .iter()
                .zip(-radius..=radius)
                .map(|(w, k)| w * at(t + k))
                .sum::<f64>()
                / norm
        })
        .collect()
}

/// Indexes `t` where `x[t]` is strictly below every value within `order`
/// samples on both sides (neighbours past the ends are clipped to the ends,
/// so the first and last samples are never minima).
pub fn local_minima(x: &[f64], order: usize) -> Vec<usize> {
    let n = x.len();
    (0..n)
        .filter(|&t| {
            (1..=order.max(1)).all(|k| {
                let lo = t.saturating_sub(k);
                let hi = (t + k).min(n - 1);
                x[t] < x[lo] && x[t] < x[hi]
            })
        })
        .collect()
}

/// Bailando's kinematic beats (frame indexes): strict local minima of the
/// Gaussian-smoothed [`mean_joint_speed`].
pub fn kinematic_beats(poses: &[Joints]) -> Vec<usize> {
    local_minima(&gaussian_smooth(&mean_joint_speed(poses), SMOOTH_FRAMES), 1)
}

/// FACT's kinematic beats (frame indexes): minima over ±[`FACT_ORDER`]
/// frames of the summed joint speed into each frame (frame 0 has speed 0),
/// not smoothed.
pub fn fact_kinematic_beats(poses: &[Joints]) -> Vec<usize> {
    let Some(first) = poses.first() else {
        return Vec::new();
    };
    let mut envelope = vec![0.0];
    envelope.extend(
        mean_joint_speed(poses)
            .into_iter()
            .map(|v| v * first.len() as f64),
    );
    local_minima(&envelope, FACT_ORDER)
}

/// The mean over `from` of `exp(-d² / (2 σ²))`, `d` (s) being the distance
/// of each frame to the nearest frame of `to`; 0 when `from` is empty, and a
/// frame of `from` with nothing in `to` counts 0.
pub fn alignment(from: &[usize], to: &[usize]) -> f64 {
    if from.is_empty() {
        return 0.0;
    }
    let sigma_frames = SIGMA_SECONDS * FPS;
    let total: f64 = from
        .iter()
        .map(|&f| {
            to.iter()
                .map(|&t| f.abs_diff(t) as f64)
                .min_by(f64::total_cmp)
                .map_or(0.0, |d| {
                    (-d * d / (2.0 * sigma_frames * sigma_frames)).exp()
                })
        })
        .sum();
    total / from.len() as f64
}

/// The smoothed mean joint speed (as for Bailando's kinematic beats) `k`
/// frames after the music beats, for `k` from `-radius` to `radius`, each
/// over its mean over the whole dance: the dance's speed around a beat. A
/// value below 1 at `k = 0` means the dance slows down on the beats, as BAS
/// rewards; 1 (no change) where there are no beats or no motion.
pub fn beat_profile(poses: &[Joints], music_beats: &[usize], radius: usize) -> Vec<f64> {
    let envelope = gaussian_smooth(&mean_joint_speed(poses), SMOOTH_FRAMES);
    let mean = envelope.iter().sum::<f64>() / envelope.len().max(1) as f64;
    (-(radius as isize)..=radius as isize)
        .map(|k| {
            let at: Vec<f64> = music_beats
                .iter()
                .filter_map(|&b| envelope.get(usize::try_from(b as isize + k).ok()?).copied())
                .collect();
            if at.is_empty() || mean <= 0.0 {
                1.0
            } else {
                at.iter().sum::<f64>() / at.len() as f64 / mean
            }
        })
        .collect()
}

/// [`beat_profile`] on the beats themselves.
pub fn speed_at_beats(poses: &[Joints], music_beats: &[usize]) -> f64 {
    beat_profile(poses, music_beats, 0)[0]
}

/// Bailando's beat alignment score of a dance to music beats (frame
/// indexes of the dance's own frames): averaged over the music beats.
pub fn bas_bailando(poses: &[Joints], music_beats: &[usize]) -> f64 {
    alignment(music_beats, &kinematic_beats(poses))
}

/// FACT's beat alignment score: averaged over the kinematic beats.
pub fn bas_fact(poses: &[Joints], music_beats: &[usize]) -> f64 {
    alignment(&fact_kinematic_beats(poses), music_beats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::joint::JOINTS;

    /// A dance whose joints all move along x by `1.5 - cos(2π (t - phase) /
    /// period)` cm per frame: its speed is lowest exactly at the frames
    /// `phase + k · period`, and symmetric about them.
    fn pulsing(frames: usize, period: f64, phase: f64) -> Vec<Joints> {
        let mut x = 0.0f64;
        (0..frames)
            .map(|t| {
                let pose = [[x as f32, 100.0, 0.0]; JOINTS];
                let step = 1.5 - (std::f64::consts::TAU * (t as f64 - phase) / period).cos();
                x += step;
                pose
            })
            .collect()
    }

    #[test]
    fn speed_minima_on_the_beats_score_one() {
        let dance = pulsing(200, 10.0, 5.0);
        let beats: Vec<usize> = (15..190).step_by(10).collect();
        let kinematic = kinematic_beats(&dance);
        for b in &beats {
            assert!(kinematic.contains(b), "{b} not in {kinematic:?}");
        }
        assert!((bas_bailando(&dance, &beats) - 1.0).abs() < 1e-12);
        // FACT's envelope is the speed into a frame, so its minima come one
        // frame later.
        let later: Vec<usize> = (6..200).step_by(10).collect();
        assert!((bas_fact(&dance, &later) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_beat_one_frame_off_scores_the_gaussian_of_40_ms() {
        let dance = pulsing(200, 10.0, 5.0);
        let beats: Vec<usize> = (16..190).step_by(10).collect();
        let expected = (-(0.04f64.powi(2)) / (2.0 * SIGMA_SECONDS.powi(2))).exp();
        assert!((bas_bailando(&dance, &beats) - expected).abs() < 1e-12);
        // Half of the beats on, half one frame off: the mean of 1 and it.
        let mixed: Vec<usize> = (15..195).step_by(10).map(|b| b + (b / 10) % 2).collect();
        let score = bas_bailando(&dance, &mixed);
        assert!((score - 0.5 * (1.0 + expected)).abs() < 1e-12, "{score}");
    }

    #[test]
    fn bailando_averages_over_music_beats_and_fact_over_kinematic_ones() {
        let dance = pulsing(200, 10.0, 5.0);
        // One music beat, on a kinematic beat: Bailando's score is 1; FACT's
        // is the share of kinematic beats near it (one of them, the others
        // being 10 frames or more away, which scores below 1e-40).
        let beats = [106];
        assert!((bas_bailando(&dance, &[105]) - 1.0).abs() < 1e-12);
        let fact = bas_fact(&dance, &beats);
        let kinematic = fact_kinematic_beats(&dance).len() as f64;
        assert!(kinematic > 15.0);
        assert!(
            (fact - 1.0 / kinematic).abs() < 1e-12,
            "{fact} vs 1/{kinematic}"
        );
        assert_eq!(bas_bailando(&dance, &[]), 0.0);
    }

    #[test]
    fn slowing_on_the_beats_shows_below_one_and_speeding_up_above() {
        let dance = pulsing(200, 10.0, 5.0);
        let on_minima: Vec<usize> = (15..190).step_by(10).collect();
        let on_maxima: Vec<usize> = (10..190).step_by(10).collect();
        // The smoothing (σ = 2 frames) keeps 45% of the 10-frame pulse: about
        // 0.7 and 1.3.
        assert!(speed_at_beats(&dance, &on_minima) < 0.75);
        assert!(speed_at_beats(&dance, &on_maxima) > 1.25);
        assert_eq!(speed_at_beats(&dance, &[]), 1.0);
        // Around beats on the minima, the speed peaks half a period away.
        let profile = beat_profile(&dance, &on_minima, 5);
        assert_eq!(profile.len(), 11);
        assert!((profile[0] - speed_at_beats(&dance, &on_maxima)).abs() < 1e-12);
        assert!(profile[5] < profile[3] && profile[3] < profile[1]);
    }

    #[test]
    fn smoothing_keeps_a_constant_and_reflects_at_the_edges() {
        let x = vec![3.0; 7];
        assert!(
            gaussian_smooth(&x, 2.0)
                .iter()
                .all(|v| (v - 3.0).abs() < 1e-12)
        );
        let ramp: Vec<f64> = (0..5).map(f64::from).collect();
        let s = gaussian_smooth(&ramp, 1.0);
        assert!(s[0] > 0.0 && s[4] < 4.0 && (s[2] - 2.0).abs() < 1e-12);
        assert_eq!(local_minima(&[3.0, 1.0, 2.0, 0.5, 0.5, 4.0], 1), [1]);
    }
}
