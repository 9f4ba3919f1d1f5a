//! Test figures: a standing dancer as the dataset's 23 points, moved about,
//! fitted and solved.

use glam::Vec3;

use super::armature::DANCER_HEIGHT;
use super::{Armature, Motion, solve};
use crate::skeleton::Clip;
use crate::skeleton::joint::*;

/// The points (cm, +Y up, facing +Z) of a dancer standing with the hips'
/// midpoint above `at` on the floor, the left foot `lift` cm off the floor
/// and both knees bent a little (so that the legs can reach further).
pub fn standing(at: Vec3, lift: f32) -> [Vec3; POINTS] {
    let mut p = [Vec3::ZERO; POINTS];
    let base = Vec3::new(at.x, 0.0, at.z);
    let put = |v: [f32; 3]| base + Vec3::from_array(v);
    p[WAIST_LEFT] = put([12.0, 88.0, 0.0]);
    p[WAIST_RIGHT] = put([-12.0, 88.0, 0.0]);
    p[WAIST] = put([0.0, 112.0, -2.0]);
    p[SHOULDER_LEFT] = put([17.0, 138.0, 0.0]);
    p[SHOULDER_RIGHT] = put([-17.0, 138.0, 0.0]);
    p[HEAD_LEFT] = put([5.5, 158.0, 0.0]);
    p[HEAD_RIGHT] = put([-5.5, 158.0, 0.0]);
    for (sign, [sh, el, wr, ha, dir]) in [
        (
            1.0,
            [
                SHOULDER_LEFT,
                ELBOW_LEFT,
                WRIST_LEFT,
                HAND_LEFT,
                HAND_DIRECTION_B,
            ],
        ),
        (
            -1.0,
            [
                SHOULDER_RIGHT,
                ELBOW_RIGHT,
                WRIST_RIGHT,
                HAND_RIGHT,
                HAND_DIRECTION_A,
            ],
        ),
    ] {
        p[el] = p[sh] + Vec3::new(sign * 26.0, -12.0, 6.0);
        p[wr] = p[el] + Vec3::new(sign * 18.0, -16.0, 8.0);
        p[ha] = p[wr] + Vec3::new(sign * 6.0, -6.0, 2.0);
        p[dir] = p[ha] + Vec3::new(0.0, 0.0, 4.0);
    }
    for (sign, lifted, [hip, knee, ankle, heel, toe]) in [
        (
            1.0,
            lift,
            [WAIST_LEFT, KNEE_LEFT, ANKLE_LEFT, HEEL_LEFT, TOE_LEFT],
        ),
        (
            -1.0,
            0.0,
            [WAIST_RIGHT, KNEE_RIGHT, ANKLE_RIGHT, HEEL_RIGHT, TOE_RIGHT],
        ),
    ] {
        let up = Vec3::Y * lifted;
        p[ankle] = put([sign * 12.0, 9.0, 0.0]) + up;
        p[heel] = put([sign * 12.0, 2.0, -6.0]) + up;
        p[toe] = put([sign * 12.0, 1.0, 15.0]) + up;
        // The knee in front of the hip-ankle line, 42 and 41 cm from them.
        let (h, a) = (p[hip], p[ankle]);
        let d = a.distance(h);
        let along = (42.0f32 * 42.0 - 41.0 * 41.0 + d * d) / (2.0 * d);
        let off = (42.0f32 * 42.0 - along * along).max(0.0).sqrt();
        p[knee] = h + (a - h).normalize() * along + Vec3::Z * off;
    }
    p
}

/// A motion of `frames` frames at 25 fps whose frame `k` is `figure(k)`,
/// fitted and solved.
pub fn solved(frames: usize, figure: impl Fn(usize) -> [Vec3; POINTS]) -> (Armature, Clip) {
    let motion = Motion {
        frames: (0..frames).map(figure).collect(),
        fps: 25.0,
    };
    let armature = Armature::fit(&motion, DANCER_HEIGHT).expect("a fitted armature");
    let clip = solve(&armature, &motion).expect("a solved clip");
    (armature, clip)
}

/// A dancer standing as [`standing`] and sliding forward 4 mm a frame
/// (0.1 m/s, slow enough for contacts), over 75 frames, solved.
pub fn sliding() -> (Armature, Clip) {
    solved(75, |k| standing(Vec3::Z * 0.4 * k as f32, 0.0))
}
