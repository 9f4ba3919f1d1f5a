//! The networks of [`super::network`] on burn, for training (cargo feature
//! `train`): the same layers as burn modules that autodiff records, their
//! initialisation, the training forward pass, and the conversion to and
//! from the plain [`Network`] that inference runs and model files store.
//!
//! Every network runs frame by frame over a window: each time step is its own
//! `[batch, dims]` tensor, so that backpropagation through time never slices
//! a whole-window tensor (in burn's autodiff each such slice costs a
//! full-size tensor in the backward pass). The LSTM fuses its four gates into
//! one input and one recurrent matrix: two matrix products a step, and the
//! cell update is two burn operations with handwritten gradients
//! (`super::cell_op`). The control signal `T` (temporal indexes and style)
//! is concatenated to the input of every dense input layer and every LSTM
//! layer.

use burn::module::{Module, Param, ParamId};
use burn::nn::Linear;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use rand::rngs::StdRng;
use rand_distr::{Distribution, Uniform};

use super::cell_op;
use super::config::{ACOUSTIC_DIMS, CONTROL_DIMS, MOTION_DIMS, ModelConfig};
use super::network::{self, Dense, Network, Window};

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
    /// A batch of windows as one tensor per step.
    pub fn of(window: &Window, device: &Device) -> Steps {
        let b = window.batch;
        let step = |values: &[f32], dims: usize, t: usize| {
            tensor(
                values[t * b * dims..(t + 1) * b * dims].to_vec(),
                [b, dims],
                device,
            )
        };
        Steps {
            acoustic: (0..window.steps)
                .map(|t| step(&window.acoustic, ACOUSTIC_DIMS, t))
                .collect(),
            control: (0..window.steps)
                .map(|t| step(&window.control, CONTROL_DIMS, t))
                .collect(),
            onset: (0..window.steps)
                .map(|t| step(&window.onset, 1, t))
                .collect(),
        }
    }

    /// Number of windows in the batch.
    pub fn batch(&self) -> usize {
        self.control.first().map_or(0, |c| c.dims()[0])
    }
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

/// Parameter ids handed out in construction order, so that a network built
/// from a model file has the ids it had when its optimiser state was saved
/// (Adam's moments are stored by parameter id).
struct Ids(u64);

impl Ids {
    /// A parameter of `data` with the next id.
    fn param<const D: usize>(&mut self, data: TensorData, device: &Device) -> Param<Tensor<D>> {
        let (_, value, mapper) = Param::<Tensor<D>>::from_data(data, device).consume();
        self.0 += 1;
        Param::from_mapped_value(ParamId::from(self.0), value, mapper)
    }
}

/// A dense layer with weights and bias uniform in ±1/√fan-in.
fn dense(rng: &mut StdRng, ids: &mut Ids, d_in: usize, d_out: usize, device: &Device) -> Linear {
    let bound = 1.0 / (d_in as f32).sqrt();
    let weight = uniform(rng, d_in * d_out, bound);
    let bias = uniform(rng, d_out, bound);
    linear(ids, &weight, Some(&bias), d_in, d_out, device)
}

/// A burn linear layer of the given weight (`d_in × d_out` row-major) and
/// bias.
fn linear(
    ids: &mut Ids,
    weight: &[f32],
    bias: Option<&[f32]>,
    d_in: usize,
    d_out: usize,
    device: &Device,
) -> Linear {
    Linear {
        weight: ids.param(TensorData::new(weight.to_vec(), [d_in, d_out]), device),
        bias: bias.map(|b| ids.param(TensorData::new(b.to_vec(), [d_out]), device)),
    }
}

fn uniform(rng: &mut StdRng, n: usize, bound: f32) -> Vec<f32> {
    // Uniform::new only fails for an empty or infinite range; bound is finite and positive.
    let dist = Uniform::new(-bound, bound).unwrap_or_else(|_| unreachable!());
    (0..n).map(|_| dist.sample(rng)).collect()
}

/// A burn linear layer as a plain [`Dense`].
fn to_dense(l: &Linear) -> Dense {
    let [inputs, outputs] = l.weight.dims();
    Dense {
        weight: values(l.weight.val()),
        bias: l.bias.as_ref().map(|b| values(b.val())),
        inputs,
        outputs,
    }
}

/// A plain [`Dense`] as a burn linear layer.
fn from_dense(d: &Dense, ids: &mut Ids, device: &Device) -> Linear {
    linear(
        ids,
        &d.weight,
        d.bias.as_deref(),
        d.inputs,
        d.outputs,
        device,
    )
}

/// One LSTM layer with fused gates (input, forget, cell, output).
#[derive(Module, Debug)]
struct LstmLayer {
    /// Input (and control) to the four gates, with the gates' bias.
    input: Linear,
    /// Previous hidden state to the four gates.
    recurrent: Linear,
}

impl LstmLayer {
    fn new(
        rng: &mut StdRng,
        ids: &mut Ids,
        d_in: usize,
        hidden: usize,
        device: &Device,
    ) -> LstmLayer {
        let bound = 1.0 / (hidden as f32).sqrt();
        let mut bias = uniform(rng, 4 * hidden, bound);
        // Forget gate bias 1: remember by default early in training.
        bias[hidden..2 * hidden].iter_mut().for_each(|b| *b = 1.0);
        let input = uniform(rng, d_in * 4 * hidden, bound);
        let recurrent = uniform(rng, hidden * 4 * hidden, bound);
        LstmLayer {
            input: linear(ids, &input, Some(&bias), d_in, 4 * hidden, device),
            recurrent: linear(ids, &recurrent, None, hidden, 4 * hidden, device),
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
    ) -> Vec<Tensor<2>> {
        let (mut h, mut c) = state;
        let mut out = Vec::with_capacity(xs.len());
        for (x, ctrl) in xs.into_iter().zip(control) {
            let input = self.input.forward(Tensor::cat(vec![x, ctrl.clone()], 1));
            let gates = input + self.recurrent.forward(h);
            c = cell_op::state(gates.clone(), c);
            h = cell_op::output(gates, c.clone());
            out.push(h.clone());
        }
        out
    }

    fn hidden(&self) -> usize {
        self.recurrent.weight.dims()[0]
    }
}

/// Dense (with ReLU), LSTM layers and a linear dense output, as
/// [`network::LstmBlock`].
#[derive(Module, Debug)]
struct LstmBlock {
    dense_in: Linear,
    lstm: Vec<LstmLayer>,
    dense_out: Linear,
}

impl LstmBlock {
    fn new(
        rng: &mut StdRng,
        ids: &mut Ids,
        (d_in, hidden, layers, d_out): (usize, usize, usize, usize),
        device: &Device,
    ) -> LstmBlock {
        LstmBlock {
            dense_in: dense(rng, ids, d_in + CONTROL_DIMS, hidden, device),
            lstm: (0..layers)
                .map(|_| LstmLayer::new(rng, ids, hidden + CONTROL_DIMS, hidden, device))
                .collect(),
            dense_out: dense(rng, ids, hidden, d_out, device),
        }
    }

    /// Runs the stage from the given initial states (one per LSTM layer).
    fn forward(
        &self,
        xs: Vec<Tensor<2>>,
        control: &[Tensor<2>],
        states: Vec<(Tensor<2>, Tensor<2>)>,
    ) -> Vec<Tensor<2>> {
        let mut hs: Vec<Tensor<2>> = xs
            .into_iter()
            .zip(control)
            .map(|(x, c)| relu(self.dense_in.forward(Tensor::cat(vec![x, c.clone()], 1))))
            .collect();
        for (layer, state) in self.lstm.iter().zip(states) {
            hs = layer.forward(hs, control, state);
        }
        hs.into_iter().map(|h| self.dense_out.forward(h)).collect()
    }

    /// Zero initial states, or normal ones of standard deviation `noise`
    /// drawn from `rng`, as inference draws them
    /// ([`network::initial_states`]).
    fn initial_states(
        &self,
        batch: usize,
        noise: Option<(f32, &mut StdRng)>,
        device: &Device,
    ) -> Vec<(Tensor<2>, Tensor<2>)> {
        let hidden: Vec<usize> = self.lstm.iter().map(|layer| layer.hidden()).collect();
        network::initial_states(&hidden, batch, noise)
            .into_iter()
            .zip(&hidden)
            .map(|((h, c), &units)| {
                (
                    tensor(h, [batch, units], device),
                    tensor(c, [batch, units], device),
                )
            })
            .collect()
    }

    fn to_block(&self) -> network::LstmBlock {
        network::LstmBlock {
            dense_in: to_dense(&self.dense_in),
            lstm: self
                .lstm
                .iter()
                .map(|l| network::Lstm {
                    input: to_dense(&l.input),
                    recurrent: to_dense(&l.recurrent),
                })
                .collect(),
            dense_out: to_dense(&self.dense_out),
        }
    }

    fn from_block(s: &network::LstmBlock, ids: &mut Ids, device: &Device) -> LstmBlock {
        LstmBlock {
            dense_in: from_dense(&s.dense_in, ids, device),
            lstm: s
                .lstm
                .iter()
                .map(|l| LstmLayer {
                    input: from_dense(&l.input, ids, device),
                    recurrent: from_dense(&l.recurrent, ids, device),
                })
                .collect(),
            dense_out: from_dense(&s.dense_out, ids, device),
        }
    }
}

/// What a network gives for a window in training.
#[derive(Clone, Debug)]
pub struct Output {
    /// Predicted motion features, `[batch, window, MOTION_DIMS]`.
    pub motion: Tensor<3>,
    /// Reconstructed acoustic features, `[batch, window, ACOUSTIC_DIMS]`
    /// (autoencoder variants only).
    pub acoustic: Option<Tensor<3>>,
}

/// One of the three models as burn modules: the motion predictor, and for
/// the autoencoder variants the encoder and decoder.
#[derive(Module, Debug)]
pub struct Trainable {
    encoder: Option<LstmBlock>,
    decoder: Option<LstmBlock>,
    predictor: LstmBlock,
    /// Whether the code is masked to the first frame of each beat.
    masked: bool,
    /// Standard deviation of the predictor's random initial state.
    init_noise: f32,
}

impl Trainable {
    /// A freshly initialised network of the given configuration, its weights
    /// drawn from `rng`.
    pub fn new(config: &ModelConfig, rng: &mut StdRng, device: &Device) -> Trainable {
        let ids = &mut Ids(0);
        let c = config;
        let (encoder, decoder, predictor_in) = if c.variant.has_autoencoder() {
            let encoder =
                LstmBlock::new(rng, ids, (ACOUSTIC_DIMS, c.code_hidden, 1, c.code), device);
            let decoder =
                LstmBlock::new(rng, ids, (c.code, c.code_hidden, 1, ACOUSTIC_DIMS), device);
            (Some(encoder), Some(decoder), c.code)
        } else {
            (None, None, ACOUSTIC_DIMS)
        };
        let predictor = LstmBlock::new(
            rng,
            ids,
            (predictor_in, c.hidden, c.layers, MOTION_DIMS),
            device,
        );
        Trainable {
            encoder,
            decoder,
            predictor,
            masked: config.variant == super::Variant::AeMask,
            init_noise: config.init_noise,
        }
    }

    /// The plain network with these weights.
    pub fn to_network(&self) -> Network {
        Network {
            encoder: self.encoder.as_ref().map(LstmBlock::to_block),
            decoder: self.decoder.as_ref().map(LstmBlock::to_block),
            predictor: self.predictor.to_block(),
            masked: self.masked,
            init_noise: self.init_noise,
        }
    }

    /// A plain network's weights as burn modules on `device`.
    pub fn from_network(n: &Network, device: &Device) -> Trainable {
        let ids = &mut Ids(0);
        Trainable {
            encoder: n
                .encoder
                .as_ref()
                .map(|s| LstmBlock::from_block(s, ids, device)),
            decoder: n
                .decoder
                .as_ref()
                .map(|s| LstmBlock::from_block(s, ids, device)),
            predictor: LstmBlock::from_block(&n.predictor, ids, device),
            masked: n.masked,
            init_noise: n.init_noise,
        }
    }

    /// Runs the network over a window, recording for autodiff. `rng` draws
    /// the predictor's random initial state (zero without it).
    pub fn forward(&self, steps: &Steps, rng: Option<&mut StdRng>) -> Output {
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
                let z = encoder.forward(steps.acoustic.clone(), &steps.control, states);
                let z: Vec<Tensor<2>> = if self.masked {
                    z.into_iter()
                        .zip(&steps.onset)
                        .map(|(z, m)| z * m.clone())
                        .collect()
                } else {
                    z
                };
                let states = decoder.initial_states(batch, None, &device);
                let rebuilt = Tensor::stack(decoder.forward(z.clone(), &steps.control, states), 1);
                (z, Some(rebuilt))
            }
            _ => (steps.acoustic.clone(), None),
        };
        let states = self.predictor.initial_states(batch, noise, &device);
        let motion = self.predictor.forward(code, &steps.control, states);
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

    use super::{Steps, Trainable, values};
    use crate::model::config::{ACOUSTIC_DIMS, CONTROL_DIMS, MOTION_DIMS, ModelConfig, Variant};
    use crate::model::network::Window;

    /// A window of made-up input: `batch` rows, `len` steps, a beat onset
    /// every fourth step.
    fn window(batch: usize, len: usize) -> Window {
        let wave = |n: usize, t: usize, phase: f32| -> Vec<f32> {
            (0..n)
                .map(|k| ((k + t) as f32 * 0.37 + phase).sin())
                .collect()
        };
        Window {
            steps: len,
            batch,
            acoustic: (0..len)
                .flat_map(|t| wave(batch * ACOUSTIC_DIMS, t, 0.0))
                .collect(),
            control: (0..len)
                .flat_map(|t| wave(batch * CONTROL_DIMS, t, 1.0))
                .collect(),
            onset: (0..len)
                .flat_map(|t| vec![f32::from(t % 4 == 0); batch])
                .collect(),
        }
    }

    #[test]
    fn the_plain_network_dances_what_training_computes() {
        for variant in Variant::ALL {
            let mut config = ModelConfig::new(variant);
            (config.hidden, config.code_hidden, config.layers) = (12, 10, 2);
            let device = crate::model::device();
            let trainable = Trainable::new(&config, &mut StdRng::seed_from_u64(3), &device);
            let w = window(3, 9);
            let trained = values(
                trainable
                    .forward(&Steps::of(&w, &device), Some(&mut StdRng::seed_from_u64(5)))
                    .motion,
            );
            let network = trainable.to_network();
            let inferred = network.motion(&w, Some(&mut StdRng::seed_from_u64(5)));
            assert_eq!(trained.len(), 3 * 9 * MOTION_DIMS);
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
            // And back: the same weights on burn again.
            let again = Trainable::from_network(&network, &device).to_network();
            assert_eq!(again, network);
        }
    }
}
