//! Spur removal: the paper's 4-frame sliding window, which replaces a marker
//! glitch by the linear interpolation between the frames around it.
//!
//! A window is 4 consecutive frames `t, t+1, t+2, t+3`. Its *deviation* is the
//! largest distance, over the 21 joints and the two inner frames, between an
//! inner frame's joint and the straight line from the window's previous frame
//! (`t`) to its next frame (`t+3`), taken at 1/3 and 2/3 of the way. When the
//! deviation exceeds [`THRESHOLD_CM`] the two inner frames are replaced by that
//! interpolation (all 23 points, so the hand-direction points follow).
//! Windows are repaired worst first, choosing among the windows near it the
//! repair that leaves the least deviation, so that a spike is cut by a
//! window holding it rather than spread by a window that only ends on it.
//!
//! The paper measures frames by the sum of the joints' distances; here the
//! largest joint distance is used, because a spur is one marker jumping, and
//! in the sum a single 30 cm jump hides under the ordinary motion of the other
//! 20 joints (that sum reaches 204 cm at its 99.99th percentile in the dataset).

use super::facing::Frame;
use crate::skeleton::joint::JOINTS;

/// Deviation (cm) above which a window is taken for a spur.
///
/// Derived from the data: the 99.95th percentile of the window deviation
/// over all 63,827 windows of the 40 sequences (facing-normalised) is
/// 24.8 cm, rounded up to the next whole centimetre. For comparison the
/// median is 2.0 cm and the 99.9th percentile 21.7 cm; the largest deviation
/// in any waltz is 12.8 cm, in cha-cha 24.8 cm, in rumba 20.3 cm, and only
/// tango exceeds the threshold (up to 49.5 cm, where the left hand jumps
/// 70 cm in one frame). An isolated 30 cm jump of one joint gives a deviation
/// of about 30 cm. The tests recompute this percentile from the dataset.
pub const THRESHOLD_CM: f32 = 25.0;

/// Percentile of the window deviations that [`THRESHOLD_CM`] is derived from.
pub const THRESHOLD_PERCENTILE: f64 = 99.95;

/// Number of frames in a window.
pub const WINDOW: usize = 4;

fn lerp(a: [f32; 3], b: [f32; 3], s: f32) -> [f32; 3] {
    [
        a[0] + (b[0] - a[0]) * s,
        a[1] + (b[1] - a[1]) * s,
        a[2] + (b[2] - a[2]) * s,
    ]
}

fn distance(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Deviation (cm) of the window starting at frame `t`: the largest distance of
/// an inner frame's joint (0 to 20) from the line between frames `t` and `t+3`.
pub fn deviation(frames: &[Frame], t: usize) -> f32 {
    let (first, last) = (&frames[t], &frames[t + 3]);
    let mut worst = 0.0f32;
    for k in 1..=2 {
        let s = k as f32 / 3.0;
        for j in 0..JOINTS {
            worst = worst.max(distance(frames[t + k][j], lerp(first[j], last[j], s)));
        }
    }
    worst
}

/// Deviations of every window of a sequence, window `t` covering frames
/// `t..t+4` (empty when there are fewer than 4 frames).
pub fn deviations(frames: &[Frame]) -> Vec<f32> {
    (0..frames.len().saturating_sub(WINDOW - 1))
        .map(|t| deviation(frames, t))
        .collect()
}

/// Replaces the two inner frames of the window starting at `t` by the linear
/// interpolation between its first and last frames (all 23 points).
fn repair(frames: &mut [Frame], t: usize) {
    let (first, last) = (frames[t], frames[t + 3]);
    for k in 1..=2 {
        let s = k as f32 / 3.0;
        for (j, p) in frames[t + k].iter_mut().enumerate() {
            *p = lerp(first[j], last[j], s);
        }
    }
}

/// Windows whose deviation changes when the inner frames of window `t` do.
fn neighbours(t: usize, windows: usize) -> std::ops::Range<usize> {
    t.saturating_sub(2)..(t + 3).min(windows)
}

/// The largest deviation around window `t` if it were repaired.
fn peak_after_repair(frames: &mut [Frame], t: usize, windows: usize) -> f32 {
    let saved = [frames[t + 1], frames[t + 2]];
    repair(frames, t);
    let peak = neighbours(t, windows)
        .map(|u| deviation(frames, u))
        .fold(0.0, f32::max);
    frames[t + 1] = saved[0];
    frames[t + 2] = saved[1];
    peak
}

/// Removes the spurs from a sequence of frames in place, with windows whose
/// deviation exceeds `threshold` (cm; [`THRESHOLD_CM`] for the dataset).
/// Returns the indices of the frames it replaced, sorted, each once.
///
/// The worst window is dealt with first; of the windows over the threshold
/// that start within two frames of it, the one whose repair leaves the
/// lowest deviation around it is repaired. So a one-frame spike is cut by a window
/// holding it inside, not smeared by one that ends on it.
pub fn remove_spurs(frames: &mut [Frame], threshold: f32) -> Vec<usize> {
    let mut dev = deviations(frames);
    let windows = dev.len();
    let mut touched = vec![false; frames.len()];
    // Each repair zeroes its own window; the cap only guards against
    // repairs that keep feeding each other.
    for _ in 0..frames.len() {
        let Some((worst, &d)) = dev.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)) else {
            break;
        };
        if d <= threshold {
            break;
        }
        let mut best = (worst, f32::INFINITY);
        for t in neighbours(worst, windows) {
            if dev[t] > threshold {
                let peak = peak_after_repair(frames, t, windows);
                if peak < best.1 {
                    best = (t, peak);
                }
            }
        }
        let t = best.0;
        repair(frames, t);
        touched[t + 1] = true;
        touched[t + 2] = true;
        for u in neighbours(t, windows) {
            dev[u] = deviation(frames, u);
        }
    }
    touched
        .iter()
        .enumerate()
        .filter_map(|(i, &t)| t.then_some(i))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::joint::POINTS;

    /// Every point moving along a straight line, 2 cm a frame.
    fn straight(frames: usize) -> Vec<Frame> {
        (0..frames)
            .map(|t| {
                std::array::from_fn(|j| [2.0 * t as f32 + j as f32, 10.0 * j as f32, -(t as f32)])
            })
            .collect()
    }

    #[test]
    fn clean_straight_motion_is_left_alone() {
        let mut frames = straight(40);
        let clean = frames.clone();
        assert!(remove_spurs(&mut frames, THRESHOLD_CM).is_empty());
        assert_eq!(frames, clean);
    }

    #[test]
    fn a_30_cm_spike_is_cut_back_to_the_line() {
        let clean = straight(40);
        for joint in [0, 6, 20] {
            let mut frames = clean.clone();
            frames[17][joint][1] += 30.0;
            let touched = remove_spurs(&mut frames, THRESHOLD_CM);
            assert!(touched.contains(&17), "{touched:?}");
            assert!(touched.len() <= 2, "{touched:?}");
            for (f, c) in frames.iter().zip(&clean) {
                for p in 0..POINTS {
                    assert!(distance(f[p], c[p]) < 1e-4);
                }
            }
        }
    }

    #[test]
    fn a_spike_under_the_threshold_stays() {
        let mut frames = straight(40);
        frames[17][3][0] += 0.5 * THRESHOLD_CM;
        assert!(remove_spurs(&mut frames, THRESHOLD_CM).is_empty());
    }
}
