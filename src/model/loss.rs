//! The training loss (the paper's Eq. 7 to 9) and the measures of a danced
//! sequence: the validation metric of Eq. 10 and the joint speed.

use burn::tensor::Tensor;

use crate::features::FPS;
use crate::motion::joints::{JOINTS, WAIST_LEFT, WAIST_RIGHT};
use crate::motion::target::{POSE_DIMS, Target};

use super::networks::Output;

/// The threshold `E_th` of Eq. 9 below which the reconstruction loss stops
/// pulling (on normalised features).
pub const E_TH: f32 = 0.45;

/// The Euclidean distance of Eq. 7 and 8 on normalised features, as the
/// root mean square over all values, so that predicting the mean gives about
/// 1 (the paper's losses "range from 0 to 1").
pub fn euclidean(predicted: Tensor<3>, real: Tensor<3>) -> Tensor<1> {
    (predicted - real).square().mean().sqrt()
}

/// The parts of the loss of one batch.
#[derive(Clone, Debug)]
pub struct Losses {
    /// `max(E_th, loss_extr) + loss_pred` (Eq. 9); `loss_pred` alone for the
    /// plain LSTM.
    pub total: Tensor<1>,
    /// The motion prediction loss (Eq. 8).
    pub pred: Tensor<1>,
    /// The reconstruction loss of the acoustic features (Eq. 7), for the
    /// autoencoder variants.
    pub extr: Option<Tensor<1>>,
}

/// The loss of a network's output against the real motion and the acoustic
/// input, both `[batch, window, dims]`.
pub fn losses(output: Output, motion: Tensor<3>, acoustic: Tensor<3>) -> Losses {
    let pred = euclidean(output.motion, motion);
    match output.acoustic {
        Some(rebuilt) => {
            let extr = euclidean(rebuilt, acoustic);
            Losses {
                total: extr.clone().clamp_min(E_TH) + pred.clone(),
                pred,
                extr: Some(extr),
            }
        }
        None => Losses {
            total: pred.clone(),
            pred,
            extr: None,
        },
    }
}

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
