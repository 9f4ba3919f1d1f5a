//! Resampling a capture's points to the dataset's 25 fps: each point's
//! world position is interpolated linearly between the two captured frames
//! around every instant k / 25 s, from the first frame to the last (never
//! past it).
//!
//! Linear interpolation of positions, rather than slerp of the joints'
//! rotations and forward kinematics again, keeps every point on the
//! captured path and needs no rotations; at capture rates of 30 fps and
//! more a step lasts at most 1/30 s, over which a joint's arc departs from
//! its chord by v² dt² / 8r: 0.1 mm for a joint 60 cm from its pivot at the
//! dataset's mean joint speed (68 cm/s), 2 mm at 3 m/s.

use glam::DVec3;

use crate::skeleton::joint::POINTS;

/// The output frame rate.
pub const FPS: f64 = 25.0;

/// How far, relative, a file's frame rate may be from a whole number of
/// frames a second and be taken as that whole number.
const WHOLE_RATE_TOLERANCE: f64 = 1e-4;

/// The frame time a file means: exporters round it (Blender writes six
/// decimals, 0.033333 for 30 fps, which would lose the last frame of a
/// 2 s take at 25 fps), so a rate within 0.01 % of a whole number of frames
/// a second is taken as that number.
pub fn frame_time(declared: f64) -> f64 {
    let rate = 1.0 / declared;
    let whole = rate.round();
    if whole >= 1.0 && (rate - whole).abs() <= WHOLE_RATE_TOLERANCE * whole {
        1.0 / whole
    } else {
        declared
    }
}

/// The frames at k / [`FPS`] for every k with k / FPS within the capture
/// (`frame_time` seconds a frame).
pub fn to_25fps(frames: &[[DVec3; POINTS]], frame_time: f64) -> Vec<[DVec3; POINTS]> {
    let Some(last) = frames.len().checked_sub(1) else {
        return Vec::new();
    };
    let duration = last as f64 * frame_time;
    let steps = (duration * FPS + 1e-6).floor() as usize;
    (0..=steps)
        .map(|k| {
            let u = (k as f64 / FPS / frame_time).min(last as f64);
            let i = (u.floor() as usize).min(last);
            let t = u - i as f64;
            let (a, b) = (&frames[i], &frames[(i + 1).min(last)]);
            std::array::from_fn(|j| a[j].lerp(b[j], t))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixty_to_twenty_five() {
        let frames: Vec<[DVec3; POINTS]> =
            (0..61).map(|i| [DVec3::splat(i as f64); POINTS]).collect();
        let out = to_25fps(&frames, 1.0 / 60.0);
        assert_eq!(out.len(), 26);
        assert!((out[1][0].x - 2.4).abs() < 1e-9);
        assert!((out[25][22].x - 60.0).abs() < 1e-9);
        assert_eq!(to_25fps(&frames[..1], 1.0 / 60.0).len(), 1);
    }

    #[test]
    fn rounded_frame_times_mean_whole_rates() {
        assert_eq!(frame_time(0.033333), 1.0 / 30.0);
        assert_eq!(frame_time(0.0083333), 1.0 / 120.0);
        assert_eq!(frame_time(0.0416667), 1.0 / 24.0);
        assert_eq!(frame_time(1.0 / 29.97), 1.0 / 29.97);
    }
}
