//! The measures of a danced sequence: the validation metric of the paper's
//! Eq. 10 and the joint speed.

use crate::features::FPS;
use crate::motion::target::{POSE_DIMS, Target};
use crate::skeleton::joint::{JOINTS, WAIST_LEFT, WAIST_RIGHT};

/// Eq. 10 divided by the number of frames: the mean over frames of the
/// Euclidean distance between the 63 pose features (cm) of two dances, over
/// their common length.
pub fn metric_per_frame(danced: &[Target], real: &[Target]) -> f64 {
    let n = danced.len().min(real.len());
    if n == 0 {
        return 0.0;
    }
    let total: f64 = danced
        .iter()
        .zip(real)
        .map(|(a, b)| {
            a[..POSE_DIMS]
                .iter()
                .zip(&b[..POSE_DIMS])
                .map(|(x, y)| f64::from(x - y).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum();
    total / n as f64
}

/// Mean speed (cm/s) of the 21 joints relative to the pelvis (the midpoint
/// of the two waist joints), in the dancer's facing-normalised frame.
pub fn joint_speed(frames: &[Target]) -> f64 {
    if frames.len() < 2 {
        return 0.0;
    }
    let relative = |f: &Target, j: usize, k: usize| {
        let pelvis = 0.5 * (f[WAIST_LEFT * 3 + k] + f[WAIST_RIGHT * 3 + k]);
        f64::from(f[j * 3 + k] - pelvis)
    };
    let mut total = 0.0;
    for w in frames.windows(2) {
        for j in 0..JOINTS {
            let d2: f64 = (0..3)
                .map(|k| (relative(&w[1], j, k) - relative(&w[0], j, k)).powi(2))
                .sum();
            total += d2.sqrt();
        }
    }
    total * FPS / ((frames.len() - 1) * JOINTS) as f64
}
