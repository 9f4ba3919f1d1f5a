//! The training loss: the paper's Eq. 7 to 9, and our dynamics term (cargo
//! feature `train`). The measures of a danced sequence are in
//! [`super::metric`].

use burn::tensor::Tensor;

use super::trainable::Output;

/// The threshold `E_th` of Eq. 9 below which the reconstruction loss stops
/// pulling (on normalised features).
pub const E_TH: f32 = 0.45;

/// The Euclidean distance of Eq. 7 and 8 on normalised features, as the
/// root mean square over all values, so that predicting the mean gives about
/// 1 (the paper's losses "range from 0 to 1").
pub fn euclidean(predicted: Tensor<3>, real: Tensor<3>) -> Tensor<1> {
    (predicted - real).square().mean().sqrt()
}

/// Keeps the square roots of the dynamics term differentiable at zero.
const ROOT_EPS: f32 = 1e-6;

/// How each channel of each window moves, all `[batch, 1, dims]`, of a
/// `[batch, window, dims]` motion.
#[derive(Clone, Debug)]
pub struct Movement {
    /// The standard deviation over time: how far the channel goes.
    pub spread: Tensor<3>,
    /// The mean absolute frame-to-frame change: how fast it goes.
    pub change: Tensor<3>,
    /// The root mean square of the second difference: how abruptly it
    /// changes speed.
    pub accel: Tensor<3>,
}

/// The [`Movement`] of a motion.
pub fn movement(motion: Tensor<3>) -> Movement {
    let [batch, window, dims] = motion.dims();
    let centred = motion.clone() - motion.clone().mean_dim(1);
    let spread = centred.square().mean_dim(1).add_scalar(ROOT_EPS).sqrt();
    let diff = |m: Tensor<3>, len: usize| {
        m.clone().slice([0..batch, 1..len, 0..dims]) - m.slice([0..batch, 0..len - 1, 0..dims])
    };
    let velocity = diff(motion, window);
    let accel = diff(velocity.clone(), window - 1);
    Movement {
        spread,
        change: velocity.abs().mean_dim(1),
        accel: accel.square().mean_dim(1).add_scalar(ROOT_EPS).sqrt(),
    }
}

/// The training set's typical movement per channel (`[1, 1, dims]` each),
/// which scales the parts of the [`dynamics`] term.
#[derive(Clone, Debug)]
pub struct MovementScale {
    /// Mean absolute frame-to-frame change.
    pub change: Tensor<3>,
    /// Root mean square of the second difference.
    pub accel: Tensor<3>,
}

/// The dynamics term: how far the predicted windows' [`Movement`] is from
/// the real windows', as the root mean square over windows and channels of
/// the spread difference, plus those of the change and the acceleration
/// differences divided by the training set's (`scale`), so that each part
/// is about 1 for a motion held still.
///
/// Eq. 8 alone is smallest for the mean of the dances a song could have,
/// which for an unseen song is close to a still pose; this term costs a
/// prediction that moves less, or more, than the dance it is compared to,
/// whatever its timing. The change is the mean absolute one, not its root
/// mean square, and the acceleration is matched too, so that a few jumps
/// cannot stand in for steady motion.
pub fn dynamics(predicted: Tensor<3>, real: Tensor<3>, scale: &MovementScale) -> Tensor<1> {
    let (p, r) = (movement(predicted), movement(real));
    let rms = |t: Tensor<3>| t.square().mean().add_scalar(ROOT_EPS).sqrt();
    rms(p.spread - r.spread)
        + rms((p.change - r.change) / scale.change.clone())
        + rms((p.accel - r.accel) / scale.accel.clone())
}

/// The parts of the loss of one batch.
#[derive(Clone, Debug)]
pub struct Losses {
    /// `max(E_th, loss_extr) + loss_pred` (Eq. 9; `loss_pred` alone for the
    /// plain LSTM), plus the weighted dynamics term when there is one.
    pub total: Tensor<1>,
    /// The motion prediction loss (Eq. 8).
    pub pred: Tensor<1>,
    /// The reconstruction loss of the acoustic features (Eq. 7), for the
    /// autoencoder variants.
    pub extr: Option<Tensor<1>>,
    /// The dynamics term ([`dynamics`]), unweighted, when it is trained on.
    pub dynamics: Option<Tensor<1>>,
}

/// The dynamics term of a training run: its weight and the training set's
/// movement scale.
#[derive(Clone, Debug)]
pub struct DynamicsTerm {
    /// Weight of the term in the total loss.
    pub weight: f32,
    /// See [`dynamics`].
    pub scale: MovementScale,
}

/// The loss of a network's output against the real motion and the acoustic
/// input, both `[batch, window, dims]`, with the dynamics term if given.
pub fn losses(
    output: Output,
    motion: Tensor<3>,
    acoustic: Tensor<3>,
    term: Option<&DynamicsTerm>,
) -> Losses {
    let dynamics = term.map(|t| dynamics(output.motion.clone(), motion.clone(), &t.scale));
    let pred = euclidean(output.motion, motion);
    let extr = output.acoustic.map(|rebuilt| euclidean(rebuilt, acoustic));
    let mut total = match &extr {
        Some(extr) => extr.clone().clamp_min(E_TH) + pred.clone(),
        None => pred.clone(),
    };
    if let (Some(t), Some(d)) = (term, &dynamics) {
        total = total + d.clone().mul_scalar(t.weight);
    }
    Losses {
        total,
        pred,
        extr,
        dynamics,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::TensorData;

    fn motion(values: Vec<f32>, window: usize) -> Tensor<3> {
        let dims = values.len() / window;
        Tensor::from_data(
            TensorData::new(values, [1, window, dims]),
            &crate::model::device(),
        )
    }

    fn scalar(t: Tensor<3>) -> f32 {
        t.reshape([1]).into_scalar::<f32>()
    }

    fn unit_scale() -> MovementScale {
        MovementScale {
            change: motion(vec![1.0], 1),
            accel: motion(vec![1.0], 1),
        }
    }

    #[test]
    fn movement_is_the_spread_change_and_acceleration_of_each_channel() {
        // One channel going 0, 2, 0, 2: spread 1, change 2, second
        // differences -4 and 4.
        let m = movement(motion(vec![0.0, 2.0, 0.0, 2.0], 4));
        assert!((scalar(m.spread) - 1.0).abs() < 1e-3);
        assert!((scalar(m.change) - 2.0).abs() < 1e-3);
        assert!((scalar(m.accel) - 4.0).abs() < 1e-3);
    }

    #[test]
    fn dynamics_is_zero_for_the_real_motion_and_costs_still_or_jumpy_ones() {
        let real: Vec<f32> = (0..40).map(|t| (t as f32 * 0.3).sin()).collect();
        let cost = |m: Vec<f32>| {
            dynamics(motion(m, 40), motion(real.clone(), 40), &unit_scale()).into_scalar::<f32>()
        };
        assert!(cost(real.clone()) < 0.01);
        // A shifted copy moves the same way: almost no cost, though Eq. 8
        // differs.
        let mut shifted = real.clone();
        shifted.rotate_left(3);
        assert!(cost(shifted) < 0.1);
        let m = movement(motion(real.clone(), 40));
        let still = cost(vec![0.3; 40]);
        let expected = scalar(m.spread.clone()) + scalar(m.change.clone()) + scalar(m.accel);
        assert!((still - expected).abs() < 0.01, "{still} vs {expected}");
        // Jumping between two poses with the real spread and the real mean
        // change, held still in between, is costed by its acceleration.
        let (spread, change) = (scalar(m.spread), scalar(m.change));
        let jumps = (39.0 * change / (2.0 * spread)).round() as usize;
        let jumpy: Vec<f32> = (0..40)
            .map(|t| {
                if (t * jumps / 40).is_multiple_of(2) {
                    spread
                } else {
                    -spread
                }
            })
            .collect();
        assert!(cost(jumpy) > 0.5);
    }
}
