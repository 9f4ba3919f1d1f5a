//! The body as a rigid skeleton: how much its bone lengths vary, and how
//! smooth its joints move (jerk).
//!
//! The generated joints are positions, free to stretch; a retargeted
//! armature ([`crate::retarget`]) has fixed bone lengths, so once retargeted
//! the variation is zero and what it measured shows as pose error instead.

use crate::features::FPS;
use crate::skeleton::joint::BONES;

use super::beats::distance;
use crate::skeleton::Joints;

/// How much the stick figure's bones ([`BONES`]) change length over a motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct BoneVariation {
    /// Mean over bones of the standard deviation of the bone's length (cm).
    pub std_cm: f64,
    /// Mean over bones of that standard deviation divided by the bone's mean
    /// length (coefficient of variation, %).
    pub cv_percent: f64,
}

/// The bone-length variation of a motion (zero without frames).
pub fn bone_variation(poses: &[Joints]) -> BoneVariation {
    if poses.is_empty() {
        return BoneVariation::default();
    }
    let n = poses.len() as f64;
    let (mut std_sum, mut cv_sum) = (0.0, 0.0);
    for (a, b) in BONES {
        let lengths: Vec<f64> = poses
            .iter()
            .map(|p| distance(&a.position(p), &b.position(p)))
            .collect();
        let mean = lengths.iter().sum::<f64>() / n;
        let std = (lengths.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n).sqrt();
        std_sum += std;
        if mean > 0.0 {
            cv_sum += 100.0 * std / mean;
        }
    }
    BoneVariation {
        std_cm: std_sum / BONES.len() as f64,
        cv_percent: cv_sum / BONES.len() as f64,
    }
}

/// Mean jerk (m/s³): the magnitude of the third finite difference of each
/// joint's position, averaged over joints and frames (0 under four frames).
pub fn jerk(poses: &[Joints]) -> f64 {
    if poses.len() < 4 {
        return 0.0;
    }
    let joints = poses[0].len();
    let mut total = 0.0;
    for w in poses.windows(4) {
        for (((a, b), c), d) in w[0].iter().zip(&w[1]).zip(&w[2]).zip(&w[3]) {
            let third: f64 = (0..3)
                .map(|k| {
                    let x = |p: &[f32; 3]| f64::from(p[k]) / 100.0;
                    (x(d) - 3.0 * x(c) + 3.0 * x(b) - x(a)).powi(2)
                })
                .sum();
            total += third.sqrt() * FPS * FPS * FPS;
        }
    }
    total / ((poses.len() - 3) * joints) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::joint::{JOINTS, KNEE_LEFT, WAIST_LEFT};

    #[test]
    fn a_rigid_motion_keeps_its_bones_and_a_stretch_shows() {
        let base: Joints = std::array::from_fn(|j| [j as f32 * 3.0, 100.0 - j as f32, 0.0]);
        let rigid: Vec<Joints> = (0..20)
            .map(|t| base.map(|p| [p[0] + t as f32, p[1], p[2] - 0.5 * t as f32]))
            .collect();
        let v = bone_variation(&rigid);
        assert!(v.std_cm < 1e-4 && v.cv_percent < 1e-3, "{v:?}");
        // The left thigh alternates between its length and 4 cm longer: a
        // std of 2 cm on one bone of 21.
        let mut stretched = rigid.clone();
        for (t, p) in stretched.iter_mut().enumerate() {
            if t % 2 == 1 {
                let (hip, knee) = (p[WAIST_LEFT], p[KNEE_LEFT]);
                let dir: Vec<f32> = (0..3).map(|k| knee[k] - hip[k]).collect();
                let len = dir.iter().map(|d| d * d).sum::<f32>().sqrt();
                for k in 0..3 {
                    p[KNEE_LEFT][k] += 4.0 * dir[k] / len;
                }
            }
        }
        let v = bone_variation(&stretched);
        // The knee also ends the shin, which changes length too; at least
        // the thigh's 2 cm over 21 bones.
        assert!(v.std_cm >= 2.0 / 21.0 - 1e-4, "{v:?}");
    }

    #[test]
    fn jerk_is_zero_for_constant_acceleration_and_known_for_a_cubic() {
        let parabola: Vec<Joints> = (0..10)
            .map(|t| [[0.0, 0.5 * (t * t) as f32, 0.0]; JOINTS])
            .collect();
        assert!(jerk(&parabola).abs() < 1e-9);
        // x = t³ cm (t in frames): third difference 6 cm, so 0.06 m · 25³.
        let cubic: Vec<Joints> = (0..10)
            .map(|t| [[(t * t * t) as f32, 0.0, 0.0]; JOINTS])
            .collect();
        assert!((jerk(&cubic) - 0.06 * 15625.0).abs() < 1e-6);
    }
}
