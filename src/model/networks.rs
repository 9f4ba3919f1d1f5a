//! The layers of the paper's models and the three variants built from them.
//!
//! Every network runs frame by frame over a window: each time step is its own
//! `[batch, dims]` tensor, so that backpropagation through time never slices
//! a whole-window tensor (in burn's autodiff each such slice costs a
//! full-size tensor in the backward pass). The LSTM fuses its four gates into
//! one input and one recurrent matrix: two matrix products a step. In
//! training the cell update is two burn operations with handwritten
//! gradients (`super::cell_op`), which autodiff records; at inference it is
//! [`super::cell`]'s SIMD update on plain floats.
//!
//! - Plain LSTM: dense(A, T) → LSTM × `layers` → dense → motion.
//! - LSTM-autoencoder: encoder dense(A, T) → LSTM → dense → `Z'`; masking
//!   keeps `Z'` on the first frame of each beat (variant `ae-mask`) or
//!   everywhere (`ae`); decoder dense(Z, T) → LSTM → dense → `A'`; motion
//!   predictor dense(Z, T) → LSTM × `layers` → dense → motion.
//!
//! The control signal `T` (temporal indexes and style) is concatenated to the
//! input of every dense input layer and every LSTM layer.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal, Uniform};

use super::config::{ACOUSTIC_DIMS, CONTROL_DIMS, MOTION_DIMS, ModelConfig};
use super::song::{BEAT_ONSET, SongInput};
use super::{cell, cell_op};

/// A window of network input, one tensor per time step.
#[derive(Clone, Debug)]
pub struct Steps {
    /// Acoustic features, `[batch, ACOUSTIC_DIMS]` per step.
    pub acoustic: Vec<Tensor<2>>,
    /// Control signal, `[batch, CONTROL_DIMS]` per step.
    pub control: Vec<Tensor<2>>,
    /// 1 on the first frame of a beat, else 0, `[batch, 1]` per step.
    pub onset: Vec<Tensor<2>>,
}

impl Steps {
    /// The windows `song.frames[start .. start + len]` of several songs,
    /// stacked into a batch (one row per `(song, start)`).
    pub fn gather(windows: &[(&SongInput, usize)], len: usize, device: &Device) -> Steps {
        let batch = windows.len();
        let mut steps = Steps {
            acoustic: Vec::with_capacity(len),
            control: Vec::with_capacity(len),
            onset: Vec::with_capacity(len),
        };
        for t in 0..len {
            let mut acoustic = Vec::with_capacity(batch * ACOUSTIC_DIMS);
            let mut control = Vec::with_capacity(batch * CONTROL_DIMS);
            let mut onset = Vec::with_capacity(batch);
            for (song, start) in windows {
                acoustic.extend_from_slice(song.acoustic_row(start + t));
                let c = song.control_row(start + t);
                control.extend_from_slice(c);
                onset.push(c[BEAT_ONSET]);
            }
            steps
                .acoustic
                .push(tensor(acoustic, [batch, ACOUSTIC_DIMS], device));
            steps
                .control
                .push(tensor(control, [batch, CONTROL_DIMS], device));
            steps.onset.push(tensor(onset, [batch, 1], device));
        }
        steps
    }

    /// Number of windows in the batch.
    pub fn batch(&self) -> usize {
        self.control.first().map_or(0, |c| c.dims()[0])
    }
}

/// How a network runs: for training, as burn operations (the LSTM cell's
/// from [`cell_op`]), which autodiff records; for inference, with the LSTM
/// cell update in SIMD on plain floats outside burn (the decoder, which only
/// training needs, is skipped).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pass {
    Training,
    Inference,
}

/// The values of a tensor, row-major.
fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .try_into_vec::<f32>()
        .unwrap_or_else(|_| unreachable!("the networks compute in f32"))
}

/// A `[rows, cols]` tensor of row-major values.
pub fn tensor(values: Vec<f32>, shape: [usize; 2], device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values, shape), device)
}

/// A dense layer with weights and bias uniform in ±1/√fan-in.
fn dense(rng: &mut StdRng, d_in: usize, d_out: usize, device: &Device) -> Linear {
    let bound = 1.0 / (d_in as f32).sqrt();
    Linear {
        weight: Param::from_data(
            TensorData::new(uniform(rng, d_in * d_out, bound), [d_in, d_out]),
            device,
        ),
        bias: Some(Param::from_data(
            TensorData::new(uniform(rng, d_out, bound), [d_out]),
            device,
        )),
    }
}

fn uniform(rng: &mut StdRng, n: usize, bound: f32) -> Vec<f32> {
    // Uniform::new only fails for an empty or infinite range; bound is finite and positive.
    let dist = Uniform::new(-bound, bound).unwrap_or_else(|_| unreachable!());
    (0..n).map(|_| dist.sample(rng)).collect()
}

/// One LSTM layer with fused gates (input, forget, cell, output).
#[derive(Module, Debug)]
pub struct LstmLayer {
    /// Input (and control) to the four gates, with the gates' bias.
    input: Linear,
    /// Previous hidden state to the four gates.
    recurrent: Linear,
}

impl LstmLayer {
    fn new(rng: &mut StdRng, d_in: usize, hidden: usize, device: &Device) -> LstmLayer {
        let bound = 1.0 / (hidden as f32).sqrt();
        let mut bias = uniform(rng, 4 * hidden, bound);
        // Forget gate bias 1: remember by default early in training.
        bias[hidden..2 * hidden].iter_mut().for_each(|b| *b = 1.0);
        LstmLayer {
            input: Linear {
                weight: Param::from_data(
                    TensorData::new(uniform(rng, d_in * 4 * hidden, bound), [d_in, 4 * hidden]),
                    device,
                ),
                bias: Some(Param::from_data(
                    TensorData::new(bias, [4 * hidden]),
                    device,
                )),
            },
            recurrent: Linear {
                weight: Param::from_data(
                    TensorData::new(
                        uniform(rng, hidden * 4 * hidden, bound),
                        [hidden, 4 * hidden],
                    ),
                    device,
                ),
                bias: None,
            },
        }
    }

    /// Runs the layer over the steps, each input concatenated with its
    /// control signal, from the state `(hidden, cell)`; gives the hidden
    /// state of every step.
    fn forward(
        &self,
        xs: Vec<Tensor<2>>,
        control: &[Tensor<2>],
        state: (Tensor<2>, Tensor<2>),
        pass: Pass,
    ) -> Vec<Tensor<2>> {
        let (mut h, mut c) = state;
        let [batch, hidden] = h.dims();
        let device = h.device();
        // At inference the cell state stays in plain floats between steps.
        let mut cell = match pass {
            Pass::Training => Vec::new(),
            Pass::Inference => values(c.clone()),
        };
        let mut out = Vec::with_capacity(xs.len());
        for (x, ctrl) in xs.into_iter().zip(control) {
            let input = self.input.forward(Tensor::cat(vec![x, ctrl.clone()], 1));
            let recurrent = self.recurrent.forward(h);
            h = match pass {
                Pass::Training => {
                    let gates = input + recurrent;
                    c = cell_op::state(gates.clone(), c);
                    cell_op::output(gates, c.clone())
                }
                Pass::Inference => {
                    let mut next = vec![0.0; batch * hidden];
                    cell::update(
                        &values(input),
                        &values(recurrent),
                        &mut cell,
                        &mut next,
                        hidden,
                    );
                    tensor(next, [batch, hidden], &device)
                }
            };
            out.push(h.clone());
        }
        out
    }

    fn hidden(&self) -> usize {
        self.recurrent.weight.dims()[0]
    }
}

/// Dense (with ReLU) over input and control, one or more LSTM layers, and a
/// linear dense output: the shape of the encoder, the decoder and the motion
/// predictor alike.
#[derive(Module, Debug)]
pub struct Stage {
    /// Input and control to hidden features.
    dense_in: Linear,
    /// The recurrent layers, each also reading the control signal.
    lstm: Vec<LstmLayer>,
    /// Hidden features to the stage's output.
    dense_out: Linear,
}

impl Stage {
    fn new(
        rng: &mut StdRng,
        d_in: usize,
        hidden: usize,
        layers: usize,
        d_out: usize,
        device: &Device,
    ) -> Stage {
        Stage {
            dense_in: dense(rng, d_in + CONTROL_DIMS, hidden, device),
            lstm: (0..layers)
                .map(|_| LstmLayer::new(rng, hidden + CONTROL_DIMS, hidden, device))
                .collect(),
            dense_out: dense(rng, hidden, d_out, device),
        }
    }

    /// Runs the stage from the given initial states (one per LSTM layer).
    fn forward(
        &self,
        xs: Vec<Tensor<2>>,
        control: &[Tensor<2>],
        states: Vec<(Tensor<2>, Tensor<2>)>,
        pass: Pass,
    ) -> Vec<Tensor<2>> {
        let mut hs: Vec<Tensor<2>> = xs
            .into_iter()
            .zip(control)
            .map(|(x, c)| relu(self.dense_in.forward(Tensor::cat(vec![x, c.clone()], 1))))
            .collect();
        for (layer, state) in self.lstm.iter().zip(states) {
            hs = layer.forward(hs, control, state, pass);
        }
        hs.into_iter().map(|h| self.dense_out.forward(h)).collect()
    }

    /// Zero initial states, or normal ones of standard deviation `noise`
    /// drawn from `rng`.
    fn initial_states(
        &self,
        batch: usize,
        noise: Option<(f32, &mut StdRng)>,
        device: &Device,
    ) -> Vec<(Tensor<2>, Tensor<2>)> {
        let mut noise = noise;
        self.lstm
            .iter()
            .map(|layer| {
                let n = batch * layer.hidden();
                let mut draw = || match noise.as_mut() {
                    Some((std, rng)) if *std > 0.0 => {
                        // A finite positive standard deviation always makes a distribution.
                        let dist = Normal::new(0.0, *std).unwrap_or_else(|_| unreachable!());
                        (0..n).map(|_| dist.sample(&mut **rng)).collect()
                    }
                    _ => vec![0.0; n],
                };
                let h = tensor(draw(), [batch, layer.hidden()], device);
                let c = tensor(draw(), [batch, layer.hidden()], device);
                (h, c)
            })
            .collect()
    }
}

/// What a network gives for a window.
#[derive(Clone, Debug)]
pub struct Output {
    /// Predicted motion features, `[batch, window, MOTION_DIMS]`.
    pub motion: Tensor<3>,
    /// Reconstructed acoustic features, `[batch, window, ACOUSTIC_DIMS]`
    /// (autoencoder variants only).
    pub acoustic: Option<Tensor<3>>,
}

/// One of the three models: the motion predictor, and for the autoencoder
/// variants the acoustic feature extractor (encoder and decoder).
#[derive(Module, Debug)]
pub struct Network {
    /// Acoustic features to the code `Z'` (autoencoder variants).
    encoder: Option<Stage>,
    /// Code back to acoustic features (autoencoder variants).
    decoder: Option<Stage>,
    /// Code (or, for the plain LSTM, acoustic features) to motion.
    predictor: Stage,
    /// Whether the code is masked to the first frame of each beat.
    masked: bool,
    /// Standard deviation of the predictor's random initial state.
    init_noise: f32,
}

impl Network {
    /// A freshly initialised network of the given configuration, its weights
    /// drawn from `rng`.
    pub fn new(config: &ModelConfig, rng: &mut StdRng, device: &Device) -> Network {
        let (encoder, decoder, predictor_in) = if config.variant.has_autoencoder() {
            let encoder = Stage::new(
                rng,
                ACOUSTIC_DIMS,
                config.code_hidden,
                1,
                config.code,
                device,
            );
            let decoder = Stage::new(
                rng,
                config.code,
                config.code_hidden,
                1,
                ACOUSTIC_DIMS,
                device,
            );
            (Some(encoder), Some(decoder), config.code)
        } else {
            (None, None, ACOUSTIC_DIMS)
        };
        let predictor = Stage::new(
            rng,
            predictor_in,
            config.hidden,
            config.layers,
            MOTION_DIMS,
            device,
        );
        Network {
            encoder,
            decoder,
            predictor,
            masked: config.variant == super::Variant::AeMask,
            init_noise: config.init_noise,
        }
    }

    /// Runs the network over a window. `rng` draws the predictor's random
    /// initial state (zero without it).
    pub fn forward(&self, steps: &Steps, rng: Option<&mut StdRng>) -> Output {
        self.run(steps, rng, Pass::Training)
    }

    /// The predicted motion alone, `[batch, window, MOTION_DIMS]`: what
    /// [`Network::forward`] gives, computed for inference (no decoder, no
    /// gradients recorded).
    pub fn motion(&self, steps: &Steps, rng: Option<&mut StdRng>) -> Tensor<3> {
        self.run(steps, rng, Pass::Inference).motion
    }

    /// The encoder's code `Z'` of every frame, before masking, `[batch,
    /// window, code]`, computed for inference; `None` for the plain LSTM,
    /// which has no encoder.
    pub fn code(&self, steps: &Steps) -> Option<Tensor<3>> {
        let encoder = self.encoder.as_ref()?;
        let device = steps
            .control
            .first()
            .map(|c| c.device())
            .unwrap_or_else(super::device);
        let states = encoder.initial_states(steps.batch(), None, &device);
        let z = encoder.forward(
            steps.acoustic.clone(),
            &steps.control,
            states,
            Pass::Inference,
        );
        Some(Tensor::stack(z, 1))
    }

    fn run(&self, steps: &Steps, rng: Option<&mut StdRng>, pass: Pass) -> Output {
        let batch = steps.batch();
        let device = steps
            .control
            .first()
            .map(|c| c.device())
            .unwrap_or_else(super::device);
        let noise = rng.map(|r| (self.init_noise, r));
        let (code, acoustic) = match (&self.encoder, &self.decoder) {
            (Some(encoder), Some(decoder)) => {
                let states = encoder.initial_states(batch, None, &device);
                let z = encoder.forward(steps.acoustic.clone(), &steps.control, states, pass);
                let z: Vec<Tensor<2>> = if self.masked {
                    z.into_iter()
                        .zip(&steps.onset)
                        .map(|(z, m)| z * m.clone())
                        .collect()
                } else {
                    z
                };
                let rebuilt = (pass == Pass::Training).then(|| {
                    let states = decoder.initial_states(batch, None, &device);
                    Tensor::stack(decoder.forward(z.clone(), &steps.control, states, pass), 1)
                });
                (z, rebuilt)
            }
            _ => (steps.acoustic.clone(), None),
        };
        let states = self.predictor.initial_states(batch, noise, &device);
        let motion = self.predictor.forward(code, &steps.control, states, pass);
        Output {
            motion: Tensor::stack(motion, 1),
            acoustic,
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    use super::{Network, Steps, tensor, values};
    use crate::model::config::{ACOUSTIC_DIMS, CONTROL_DIMS, ModelConfig, Variant};

    /// A window of made-up input: `batch` rows, `len` steps, a beat onset
    /// every fourth step.
    fn steps(batch: usize, len: usize) -> Steps {
        let device = crate::model::device();
        let wave = |n: usize, t: usize, phase: f32| -> Vec<f32> {
            (0..n)
                .map(|k| ((k + t) as f32 * 0.37 + phase).sin())
                .collect()
        };
        Steps {
            acoustic: (0..len)
                .map(|t| {
                    tensor(
                        wave(batch * ACOUSTIC_DIMS, t, 0.0),
                        [batch, ACOUSTIC_DIMS],
                        &device,
                    )
                })
                .collect(),
            control: (0..len)
                .map(|t| {
                    tensor(
                        wave(batch * CONTROL_DIMS, t, 1.0),
                        [batch, CONTROL_DIMS],
                        &device,
                    )
                })
                .collect(),
            onset: (0..len)
                .map(|t| tensor(vec![f32::from(t % 4 == 0); batch], [batch, 1], &device))
                .collect(),
        }
    }

    #[test]
    fn inference_gives_the_motion_training_computes() {
        for variant in Variant::ALL {
            let mut config = ModelConfig::new(variant);
            (config.hidden, config.code_hidden, config.layers) = (12, 10, 2);
            let network = Network::new(
                &config,
                &mut StdRng::seed_from_u64(3),
                &crate::model::device(),
            );
            let steps = steps(3, 9);
            let trained = values(
                network
                    .forward(&steps, Some(&mut StdRng::seed_from_u64(5)))
                    .motion,
            );
            let inferred = values(network.motion(&steps, Some(&mut StdRng::seed_from_u64(5))));
            assert_eq!(trained.len(), 3 * 9 * crate::model::config::MOTION_DIMS);
            let worst = trained
                .iter()
                .zip(&inferred)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(
                worst < 1e-5,
                "{}: the passes differ by {worst}",
                variant.name()
            );
            assert!(
                trained.iter().any(|v| v.abs() > 1e-3),
                "a motion to compare"
            );
        }
    }
}
