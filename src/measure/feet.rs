//! The feet: the floor, EDGE's physical foot contact score (PFC), our
//! foot-skating ratio and Lodge's.
//!
//! **PFC** ([`pfc`]): per frame, the product of the two feet's horizontal
//! speeds (each foot the slower of its ankle and toe, m per frame) and the
//! pelvis acceleration (m/s², its vertical part clamped at 0, so falling
//! freely is not penalised) divided by the clip's largest; the mean over
//! frames. A dancer whose pelvis accelerates must have a foot still on the
//! ground to push from. EDGE reports the mean over clips × 10⁴ (30 fps, m);
//! here 25 fps, cm converted to m. Lower is better.
//!
//! **Skating** ([`skating`]): a foot is *planted* in a frame when its lower
//! point (heel or toe) is within [`PLANTED_CM`] of the floor, and *skates*
//! when, planted, that point moves horizontally faster than
//! [`SKATE_CM_S`]. The ratio is skating foot-frames over planted
//! foot-frames. The floor is the motion's [`floor`].
//!
//! **Lodge's skating** ([`lodge_skating`]), by the definition of Lodge's
//! `metric/foot_skating.py` (Li et al., CVPR 2024): the floor is the toes'
//! height in the first frame (their mean when within 2 cm of each other,
//! else the lower); a foot is in contact while its ankle is at most
//! [`LODGE_ANKLE_CM`] and its toe at most [`LODGE_TOE_CM`] above that floor,
//! and slides in a contact frame when its ankle or toe moves to the next
//! frame by more than [`LODGE_SLIDE_CM`] in the mean of the x and z
//! components (as Lodge measures it, the absolute value of their mean, not
//! the horizontal distance). Each foot's ratio is its sliding frames over
//! its contact frames; the score is the mean of the two feet's.

use crate::features::FPS;
use crate::skeleton::joint::{
    ANKLE_LEFT, ANKLE_RIGHT, TOE_LEFT, TOE_RIGHT, WAIST_LEFT, WAIST_RIGHT,
};
use crate::skeleton::{Joints, Side};
use crate::stats::quantile;

/// Height (cm) over the floor below which a foot counts as planted.
pub const PLANTED_CM: f64 = 5.0;

/// Horizontal speed (cm/s) above which a planted foot skates: 1 cm a frame.
pub const SKATE_CM_S: f64 = 25.0;

/// Share of frames whose lowest foot point may lie below the floor
/// ([`floor`] is this low quantile, robust to a few bad frames).
pub const FLOOR_QUANTILE: f64 = 0.02;

/// Lodge's contact: the ankle at most this high over the floor (cm).
pub const LODGE_ANKLE_CM: f64 = 8.0;

/// Lodge's contact: the toe at most this high over the floor (cm).
pub const LODGE_TOE_CM: f64 = 5.0;

/// Lodge's slide: a move from one frame to the next above this (cm).
pub const LODGE_SLIDE_CM: f64 = 1.0;

/// Lodge's floor: the toes' first-frame heights are averaged when within
/// this of each other (cm), else the lower is taken.
const LODGE_LEVEL_CM: f64 = 2.0;

/// The heel and toe of the left and right foot.
const FEET: [[usize; 2]; 2] = [Side::Left.heel_and_toe(), Side::Right.heel_and_toe()];

/// The height of a frame's lowest heel or toe (cm).
pub fn lowest_foot(pose: &Joints) -> f64 {
    FEET.iter()
        .flatten()
        .map(|&j| f64::from(pose[j][1]))
        .fold(f64::INFINITY, f64::min)
}

/// The floor height (cm): the [`FLOOR_QUANTILE`] quantile over frames of the
/// lowest heel or toe ([`lowest_foot`]); 0 without frames.
pub fn floor(poses: &[Joints]) -> f64 {
    floor_of(&mut poses.iter().map(lowest_foot).collect::<Vec<_>>())
}

/// The floor under frames whose lowest foot points are at these heights:
/// their [`FLOOR_QUANTILE`] quantile (sorts them); 0 without frames. In the
/// heights' unit.
pub fn floor_of(lowest: &mut [f64]) -> f64 {
    quantile(lowest, FLOOR_QUANTILE).unwrap_or(0.0)
}

/// How much the feet skate.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Skating {
    /// Share of foot-frames (two feet a frame) with the foot planted.
    pub planted_share: f64,
    /// Share of planted foot-frames where the foot slides faster than
    /// [`SKATE_CM_S`] (0 without planted frames).
    pub skating_ratio: f64,
}

/// The lower point (heel or toe) of each foot, left then right, in a frame.
fn lower_points(pose: &Joints) -> [usize; 2] {
    FEET.map(|[heel, toe]| {
        if pose[toe][1] < pose[heel][1] {
            toe
        } else {
            heel
        }
    })
}

/// Per frame, whether the left and the right foot are planted: the foot's
/// [`lower_points`] within [`PLANTED_CM`] of the motion's [`floor`].
pub fn planted(poses: &[Joints]) -> Vec<[bool; 2]> {
    let floor = floor(poses);
    poses
        .iter()
        .map(|p| lower_points(p).map(|j| f64::from(p[j][1]) - floor <= PLANTED_CM))
        .collect()
}

/// The skating of a motion's feet (frames from the second on, as speeds
/// need the frame before).
pub fn skating(poses: &[Joints]) -> Skating {
    sliding(poses, &planted(poses))
}

/// The skating of a motion's feet given which are planted in each frame
/// (as [`planted`] gives them, or from another floor).
pub fn sliding(poses: &[Joints], planted: &[[bool; 2]]) -> Skating {
    let (mut planted_frames, mut skating, mut total) = (0usize, 0usize, 0usize);
    for (t, w) in poses.windows(2).enumerate() {
        for (foot, lower) in lower_points(&w[1]).into_iter().enumerate() {
            total += 1;
            if !planted.get(t + 1).is_some_and(|p| p[foot]) {
                continue;
            }
            planted_frames += 1;
            let (a, b) = (w[0][lower], w[1][lower]);
            let speed = f64::from((b[0] - a[0]).hypot(b[2] - a[2])) * FPS;
            if speed > SKATE_CM_S {
                skating += 1;
            }
        }
    }
    Skating {
        planted_share: if total == 0 {
            0.0
        } else {
            planted_frames as f64 / total as f64
        },
        skating_ratio: if planted_frames == 0 {
            0.0
        } else {
            skating as f64 / planted_frames as f64
        },
    }
}

/// Lodge's foot-skating ratio of a motion (see the module's
/// documentation): the mean over the feet that stand at all of their
/// sliding frames over their contact frames; 0 when neither stands.
pub fn lodge_skating(poses: &[Joints]) -> f64 {
    let Some(first) = poses.first() else {
        return 0.0;
    };
    let toes = [first[TOE_LEFT][1], first[TOE_RIGHT][1]].map(f64::from);
    let floor = if (toes[0] - toes[1]).abs() < LODGE_LEVEL_CM {
        0.5 * (toes[0] + toes[1])
    } else {
        toes[0].min(toes[1])
    };
    let ratios: Vec<f64> = [[ANKLE_LEFT, TOE_LEFT], [ANKLE_RIGHT, TOE_RIGHT]]
        .iter()
        .filter_map(|&[ankle, toe]| {
            let (mut contact, mut sliding) = (0usize, 0usize);
            for (t, p) in poses.iter().enumerate() {
                let high = |j: usize| f64::from(p[j][1]) - floor;
                if high(ankle) > LODGE_ANKLE_CM || high(toe) > LODGE_TOE_CM {
                    continue;
                }
                contact += 1;
                // Lodge's last frame has no move (its velocity is zero).
                let Some(next) = poses.get(t + 1) else {
                    continue;
                };
                let slides = [ankle, toe].iter().any(|&j| {
                    let dx = f64::from(next[j][0]) - f64::from(p[j][0]);
                    let dz = f64::from(next[j][2]) - f64::from(p[j][2]);
                    (0.5 * (dx + dz)).abs() > LODGE_SLIDE_CM
                });
                sliding += usize::from(slides);
            }
            (contact > 0).then(|| sliding as f64 / contact as f64)
        })
        .collect();
    if ratios.is_empty() {
        0.0
    } else {
        ratios.iter().sum::<f64>() / ratios.len() as f64
    }
}

/// EDGE's physical foot contact score of one clip (not yet × 10⁴); 0 for a
/// clip under three frames or whose pelvis never accelerates.
pub fn pfc(poses: &[Joints]) -> f64 {
    if poses.len() < 3 {
        return 0.0;
    }
    // Differences in cm first (exact for exact positions), then metres.
    let cm = |p: [f32; 3]| p.map(f64::from);
    let root = |p: &Joints| {
        let (l, r) = (cm(p[WAIST_LEFT]), cm(p[WAIST_RIGHT]));
        [
            0.5 * (l[0] + r[0]),
            0.5 * (l[1] + r[1]),
            0.5 * (l[2] + r[2]),
        ]
    };
    let horizontal = |a: [f32; 3], b: [f32; 3]| {
        let (a, b) = (cm(a), cm(b));
        (b[0] - a[0]).hypot(b[2] - a[2]) / 100.0
    };
    let mut accel = Vec::with_capacity(poses.len() - 2);
    let mut feet = Vec::with_capacity(poses.len() - 2);
    for w in poses.windows(3) {
        let (r0, r1, r2) = (root(&w[0]), root(&w[1]), root(&w[2]));
        let mut a: [f64; 3] =
            std::array::from_fn(|k| (r2[k] - 2.0 * r1[k] + r0[k]) / 100.0 * FPS * FPS);
        a[1] = a[1].max(0.0);
        accel.push((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt());
        let foot = |ankle: usize, toe: usize| {
            horizontal(w[1][ankle], w[2][ankle]).min(horizontal(w[1][toe], w[2][toe]))
        };
        feet.push(foot(ANKLE_LEFT, TOE_LEFT) * foot(ANKLE_RIGHT, TOE_RIGHT));
    }
    let max = accel.iter().copied().fold(0.0, f64::max);
    if max <= 0.0 {
        return 0.0;
    }
    accel
        .iter()
        .zip(&feet)
        .map(|(a, f)| a / max * f)
        .sum::<f64>()
        / accel.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::joint::{HEEL_RIGHT, JOINTS};

    /// A figure whose joints all sit at height `y` (cm) and move `dx` cm a
    /// frame along x, with the pelvis joints lifted by `lift(t)` cm.
    fn moving(frames: usize, y: f32, dx: f32, lift: impl Fn(usize) -> f32) -> Vec<Joints> {
        (0..frames)
            .map(|t| {
                let mut p = [[dx * t as f32, y, 0.0]; JOINTS];
                p[WAIST_LEFT][1] = 90.0 + lift(t);
                p[WAIST_RIGHT][1] = 90.0 + lift(t);
                p
            })
            .collect()
    }

    #[test]
    fn a_foot_sliding_while_planted_skates_all_the_time() {
        // On the floor, 2 cm a frame = 50 cm/s.
        let s = skating(&moving(50, 0.0, 2.0, |_| 0.0));
        assert_eq!(s.planted_share, 1.0);
        assert_eq!(s.skating_ratio, 1.0);
        // Slower than the threshold: planted, not skating.
        let s = skating(&moving(50, 0.0, 0.5, |_| 0.0));
        assert_eq!((s.planted_share, s.skating_ratio), (1.0, 0.0));
    }

    #[test]
    fn lodges_ratio_counts_contact_frames_that_slide_over_a_centimetre() {
        // Standing still on the floor: every frame a contact, none slides.
        assert_eq!(lodge_skating(&moving(30, 0.0, 0.0, |_| 0.0)), 0.0);
        // Gliding 2 cm a frame along x: the mean of dx and dz is 1 cm, not
        // above Lodge's 1 cm; 3 cm a frame (mean 1.5 cm) slides in every
        // frame but the last, which has no move.
        assert_eq!(lodge_skating(&moving(30, 0.0, 2.0, |_| 0.0)), 0.0);
        let r = lodge_skating(&moving(30, 0.0, 3.0, |_| 0.0));
        assert!((r - 29.0 / 30.0).abs() < 1e-9, "{r}");
        // An ankle over 8 cm above the floor is no contact, whatever the toe.
        let mut poses = moving(30, 0.0, 3.0, |_| 0.0);
        for p in &mut poses {
            p[ANKLE_LEFT][1] = 10.0;
            p[ANKLE_RIGHT][1] = 10.0;
        }
        assert_eq!(lodge_skating(&poses), 0.0);
        assert_eq!(lodge_skating(&[]), 0.0);
    }

    #[test]
    fn a_lifted_sliding_foot_does_not_skate() {
        let mut poses = moving(40, 0.0, 0.0, |_| 0.0);
        for (t, p) in poses.iter_mut().enumerate() {
            // The right foot glides 10 cm over the floor, 2 cm a frame; the
            // left stays put on the floor.
            for j in [HEEL_RIGHT, TOE_RIGHT] {
                p[j] = [2.0 * t as f32, 10.0, 0.0];
            }
        }
        let s = skating(&poses);
        assert!((s.planted_share - 0.5).abs() < 1e-12);
        assert_eq!(s.skating_ratio, 0.0);
        assert_eq!(floor(&poses), 0.0);
    }

    #[test]
    fn pfc_is_zero_with_a_still_foot_and_the_speed_product_without() {
        // Steady motion: no pelvis acceleration at all.
        assert_eq!(pfc(&moving(20, 0.0, 1.0, |_| 0.0)), 0.0);
        // The pelvis bounces up and down (alternating accelerations, the
        // downward ones clamped to 0) while both feet slide 1 cm a frame:
        // frames with upward acceleration score (0.01 m)² · 1, the others 0.
        let bounce = |t: usize| if t.is_multiple_of(2) { 0.0 } else { 1.0 };
        let score = pfc(&moving(22, 0.0, 1.0, bounce));
        assert!((score - 0.5e-4).abs() < 1e-12, "{score}");
        // The same bounce with feet that do not move: a perfect score of 0.
        assert_eq!(pfc(&moving(22, 0.0, 0.0, bounce)), 0.0);
    }
}
