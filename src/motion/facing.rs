//! Facing normalisation: each frame turned about +Y so that the dancer faces
//! the audience.
//!
//! The facing of a frame comes from its waist-left to waist-right line (points
//! 7 and 16). Turning the frame by minus its [`yaw`] lays the horizontal part
//! of that line along +X; the line's vertical tilt (one hip higher than the
//! other) is left as it is, since only turns about +Y are taken out. The
//! dancer then looks along [`FORWARD`].

use glam::{DMat3, DVec3};

use crate::skeleton::joint::{POINTS, WAIST_LEFT, WAIST_RIGHT};

/// The direction the dancer faces after normalisation (towards the audience):
/// +Z. With waist-left to waist-right along +X and +Y up, heel to toe points
/// along +Z in the dataset (in 99.96% of all frames; the tests check it), so
/// the dataset's coordinates, taken with its left/right labels, are
/// left-handed: shown in a right-handed viewer such as glTF the dancer appears
/// mirrored unless X is negated (or left and right are swapped).
pub const FORWARD: [f32; 3] = [0.0, 0.0, 1.0];

/// One frame of the 23 points, in cm.
pub type Frame = [[f32; 3]; POINTS];

/// The turn about +Y (rad, right-handed, in (−π, π]) that carries +X onto the
/// horizontal part of the frame's waist-left to waist-right line. `None` when
/// that line is vertical, which leaves the facing undefined.
pub fn yaw(frame: &Frame) -> Option<f64> {
    let (l, r) = (frame[WAIST_LEFT], frame[WAIST_RIGHT]);
    let dx = f64::from(r[0]) - f64::from(l[0]);
    let dz = f64::from(r[2]) - f64::from(l[2]);
    // Ry(θ)·X = (cos θ, 0, −sin θ).
    (dx.hypot(dz) > 1e-9).then(|| (-dz).atan2(dx))
}

/// The yaw of every frame; a frame whose facing is undefined keeps the yaw of
/// the frame before it (0 for the first).
pub fn yaws(frames: &[Frame]) -> Vec<f64> {
    let mut last = 0.0;
    frames
        .iter()
        .map(|f| {
            last = yaw(f).unwrap_or(last);
            last
        })
        .collect()
}

/// Turns every point of a frame (of any number of points) by `angle` about +Y.
pub fn turn<const N: usize>(frame: &[[f32; 3]; N], angle: f64) -> [[f32; 3]; N] {
    let m = DMat3::from_rotation_y(angle);
    frame.map(|p| (m * DVec3::from(p.map(f64::from))).as_vec3().to_array())
}

/// Facing-normalised frames: frame `i` turned by `-yaws[i]`. The input is the
/// skeletons relative to the centre of mass, as the dataset stores them.
pub fn normalise<const N: usize>(frames: &[[[f32; 3]; N]], yaws: &[f64]) -> Vec<[[f32; 3]; N]> {
    frames.iter().zip(yaws).map(|(f, &a)| turn(f, -a)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_with_waist(left: [f32; 3], right: [f32; 3]) -> Frame {
        let mut f = [[0.0; 3]; POINTS];
        f[WAIST_LEFT] = left;
        f[WAIST_RIGHT] = right;
        f[0] = [3.0, 160.0, 4.0];
        f
    }

    #[test]
    fn yaw_and_normalise_lay_the_waist_line_along_x() {
        for angle in [0.0f64, 0.7, 2.0, -1.2, 3.1] {
            let right = [10.0 * angle.cos() as f32, 2.0, -10.0 * angle.sin() as f32];
            let left = right.map(|v| -v);
            let f = frame_with_waist(left, right);
            let yaw = yaw(&f).unwrap();
            assert!((yaw - angle).abs() < 1e-6, "{yaw} vs {angle}");
            let n = &normalise(&[f], &[yaw])[0];
            assert!((n[WAIST_RIGHT][0] - 10.0).abs() < 1e-5);
            assert!(n[WAIST_RIGHT][2].abs() < 1e-5);
            assert_eq!(n[WAIST_RIGHT][1], 2.0);
            // Height and distance from the vertical axis are kept.
            assert_eq!(n[0][1], 160.0);
            assert!((n[0][0].hypot(n[0][2]) - 5.0).abs() < 1e-5);
        }
    }

    #[test]
    fn an_undefined_facing_keeps_the_previous_yaw() {
        let turned = frame_with_waist([0.0, 0.0, 5.0], [0.0, 0.0, -5.0]);
        let vertical = frame_with_waist([0.0, 0.0, 0.0], [0.0, 3.0, 0.0]);
        assert_eq!(yaw(&vertical), None);
        let y = yaws(&[vertical, turned, vertical]);
        assert_eq!(y[0], 0.0);
        assert!((y[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(y[2], y[1]);
    }
}
