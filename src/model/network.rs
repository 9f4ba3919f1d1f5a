//! The paper's networks, for inference, in plain Rust: the weights and the
//! forward pass.
//!
//! Every layer of the three variants (`super::config::Variant`) is a dense
//! layer or an LSTM whose input is concatenated with the control signal `T`
//! (temporal indexes and style). A dense layer's weight is stored `d_in ×
//! d_out` row-major, the input's rows first and the control's after, so
//! `concat(x, T) W = x W_x + T W_T` with `W_x`, `W_T` its two blocks of
//! rows: no concatenation is made. Each layer runs over a whole window at
//! once (one matrix product for all steps), except the LSTM's recurrent
//! product, which runs step by step; the cell update is [`super::cell`]'s.
//!
//! - Plain LSTM: dense(A, T) → LSTM × `layers` → dense → motion.
//! - LSTM-autoencoder: encoder dense(A, T) → LSTM → dense → `Z'`; masking
//!   keeps `Z'` on the first frame of each beat (`ae-mask`) or everywhere
//!   (`ae`); motion predictor dense(Z, T) → LSTM × `layers` → dense →
//!   motion. The decoder (`Z` back to `A'`) only trains; it is kept so that
//!   a model file carries all of a trained network.
//!
//! Training runs the same networks on burn (`super::trainable`, cargo
//! feature `train`), which converts to and from this form; a test checks
//! that both give the same motion.

use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

use super::cell;
use super::config::{ACOUSTIC_DIMS, CONTROL_DIMS, MOTION_DIMS};
use super::song::{BEAT_ONSET, SongInput};

/// A dense layer `y = x W + b`, `W` row-major `inputs × outputs`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dense {
    /// The weight, `inputs × outputs` row-major.
    pub weight: Vec<f32>,
    /// The bias (`outputs` values), if the layer has one.
    pub bias: Option<Vec<f32>>,
    /// Input dimensions.
    pub inputs: usize,
    /// Output dimensions.
    pub outputs: usize,
}

impl Dense {
    /// `out = x W_x + c W_c (+ b)` for `rows` rows: `x` holds `rows × dx`
    /// values multiplying the weight's first `dx` rows, `c` (optional)
    /// `rows × dc` values multiplying the `dc` rows after them.
    fn apply(
        &self,
        x: &[f32],
        dx: usize,
        c: Option<(&[f32], usize)>,
        rows: usize,
        out: &mut [f32],
    ) {
        let n = self.outputs;
        match &self.bias {
            Some(b) => out
                .chunks_exact_mut(n)
                .for_each(|row| row.copy_from_slice(b)),
            None => out.fill(0.0),
        }
        gemm(x, &self.weight[..dx * n], rows, dx, n, out);
        if let Some((c, dc)) = c {
            gemm(c, &self.weight[dx * n..(dx + dc) * n], rows, dc, n, out);
        }
    }
}

/// `out += a b` for `a` `m × k` and `b` `k × n`, all row-major.
fn gemm(a: &[f32], b: &[f32], m: usize, k: usize, n: usize, out: &mut [f32]) {
    assert!(a.len() >= m * k && b.len() >= k * n && out.len() >= m * n);
    if m == 0 || k == 0 || n == 0 {
        return;
    }
    // SAFETY: the asserts above keep every index sgemm reads or writes
    // inside the slices, given the row-major strides below.
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            k as isize,
            1,
            b.as_ptr(),
            n as isize,
            1,
            1.0,
            out.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}

/// One LSTM layer with fused gates (input, forget, cell, output).
#[derive(Clone, Debug, PartialEq)]
pub struct Lstm {
    /// Input and control to the four gates, with the gates' bias.
    pub input: Dense,
    /// The previous hidden state to the four gates (no bias).
    pub recurrent: Dense,
}

impl Lstm {
    /// Hidden units.
    pub fn hidden(&self) -> usize {
        self.recurrent.inputs
    }
}

/// Dense (with ReLU) over input and control, LSTM layers, and a linear
/// dense output: the shape of the encoder, the decoder and the motion
/// predictor alike.
#[derive(Clone, Debug, PartialEq)]
pub struct LstmBlock {
    /// Input and control to hidden features.
    pub dense_in: Dense,
    /// The recurrent layers, each also reading the control signal.
    pub lstm: Vec<Lstm>,
    /// Hidden features to the stage's output.
    pub dense_out: Dense,
}

impl LstmBlock {
    /// Runs the stage over a window (`xs`: steps × batch rows of `dims`
    /// values, time-major) from the given initial states (per LSTM layer,
    /// hidden and cell, `batch × hidden` each); gives steps × batch rows of
    /// the stage's outputs.
    fn forward(
        &self,
        xs: &[f32],
        dims: usize,
        window: &Window,
        states: Vec<(Vec<f32>, Vec<f32>)>,
    ) -> Vec<f32> {
        let rows = window.steps * window.batch;
        let control = Some((window.control.as_slice(), CONTROL_DIMS));
        let hidden = self.dense_in.outputs;
        let mut hs = vec![0.0; rows * hidden];
        self.dense_in.apply(xs, dims, control, rows, &mut hs);
        hs.iter_mut().for_each(|v| *v = v.max(0.0));
        for (layer, (mut h, mut c)) in self.lstm.iter().zip(states) {
            let units = layer.hidden();
            let gates = 4 * units;
            let mut input = vec![0.0; rows * gates];
            layer.input.apply(&hs, hidden, control, rows, &mut input);
            let mut out = vec![0.0; rows * units];
            let mut recurrent = vec![0.0; window.batch * gates];
            for t in 0..window.steps {
                layer
                    .recurrent
                    .apply(&h, units, None, window.batch, &mut recurrent);
                let at = t * window.batch;
                cell::update(
                    &input[at * gates..(at + window.batch) * gates],
                    &recurrent,
                    &mut c,
                    &mut h,
                    units,
                );
                out[at * units..(at + window.batch) * units].copy_from_slice(&h);
            }
            hs = out;
        }
        let d_out = self.dense_out.outputs;
        let mut y = vec![0.0; rows * d_out];
        self.dense_out
            .apply(&hs, self.dense_in_hidden(), None, rows, &mut y);
        y
    }

    /// Width of the features the output layer reads: the last LSTM's
    /// hidden units (or the dense input layer's without LSTMs).
    fn dense_in_hidden(&self) -> usize {
        self.lstm.last().map_or(self.dense_in.outputs, Lstm::hidden)
    }

    /// Zero initial states, or normal ones of standard deviation `noise`
    /// drawn from `rng` (see [`initial_states`]).
    fn initial_states(
        &self,
        batch: usize,
        noise: Option<(f32, &mut StdRng)>,
    ) -> Vec<(Vec<f32>, Vec<f32>)> {
        let hidden: Vec<usize> = self.lstm.iter().map(Lstm::hidden).collect();
        initial_states(&hidden, batch, noise)
    }
}

/// The initial states of LSTM layers of `hidden` units each, for `batch`
/// windows: zero, or normal of standard deviation `noise` drawn from `rng`,
/// each layer's hidden state (`batch × hidden`) and then its cell state.
/// Training draws the same values in the same order, so that a seed gives
/// one dance whichever side runs it.
pub(super) fn initial_states(
    hidden: &[usize],
    batch: usize,
    mut noise: Option<(f32, &mut StdRng)>,
) -> Vec<(Vec<f32>, Vec<f32>)> {
    hidden
        .iter()
        .map(|&units| {
            let n = batch * units;
            let mut draw = || match noise.as_mut() {
                Some((std, rng)) if *std > 0.0 => {
                    // A finite positive standard deviation always makes a distribution.
                    let dist = Normal::new(0.0, *std).unwrap_or_else(|_| unreachable!());
                    (0..n).map(|_| dist.sample(&mut **rng)).collect()
                }
                _ => vec![0.0; n],
            };
            let h = draw();
            let c = draw();
            (h, c)
        })
        .collect()
}

/// A batch of windows of network input, time-major: step `t`'s rows are
/// `t * batch .. (t + 1) * batch`.
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    /// Steps in a window.
    pub steps: usize,
    /// Windows in the batch.
    pub batch: usize,
    /// Acoustic features, steps × batch × [`ACOUSTIC_DIMS`].
    pub acoustic: Vec<f32>,
    /// Control signal, steps × batch × [`CONTROL_DIMS`].
    pub control: Vec<f32>,
    /// 1 on the first frame of a beat, else 0, steps × batch.
    pub onset: Vec<f32>,
}

impl Window {
    /// The windows `song.frames[start .. start + len]` of several songs,
    /// stacked into a batch (one row per `(song, start)`).
    pub fn gather(windows: &[(&SongInput, usize)], len: usize) -> Window {
        let batch = windows.len();
        let mut w = Window {
            steps: len,
            batch,
            acoustic: Vec::with_capacity(len * batch * ACOUSTIC_DIMS),
            control: Vec::with_capacity(len * batch * CONTROL_DIMS),
            onset: Vec::with_capacity(len * batch),
        };
        for t in 0..len {
            for (song, start) in windows {
                w.acoustic.extend_from_slice(song.acoustic_row(start + t));
                let c = song.control_row(start + t);
                w.control.extend_from_slice(c);
                w.onset.push(c[BEAT_ONSET]);
            }
        }
        w
    }
}

/// One of the three models: the motion predictor, and for the autoencoder
/// variants the acoustic feature extractor (encoder and decoder).
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    /// Acoustic features to the code `Z'` (autoencoder variants).
    pub encoder: Option<LstmBlock>,
    /// Code back to acoustic features (autoencoder variants; training only).
    pub decoder: Option<LstmBlock>,
    /// Code (or, for the plain LSTM, acoustic features) to motion.
    pub predictor: LstmBlock,
    /// Whether the code is masked to the first frame of each beat.
    pub masked: bool,
    /// Standard deviation of the predictor's random initial state.
    pub init_noise: f32,
}

impl Network {
    /// The predicted motion of a batch of windows, batch-major: window `b`'s
    /// step `t` is row `b * steps + t` of [`MOTION_DIMS`] values. `rng` draws
    /// the predictor's random initial state (zero without it).
    pub fn motion(&self, window: &Window, rng: Option<&mut StdRng>) -> Vec<f32> {
        let (code, dims) = match self.code_time_major(window) {
            Some((z, dims)) => (z, dims),
            None => (window.acoustic.clone(), ACOUSTIC_DIMS),
        };
        let states = self
            .predictor
            .initial_states(window.batch, rng.map(|r| (self.init_noise, r)));
        let motion = self.predictor.forward(&code, dims, window, states);
        batch_major(&motion, window, MOTION_DIMS)
    }

    /// The encoder's code `Z'` of a batch of windows before masking,
    /// batch-major as [`Network::motion`]; `None` for the plain LSTM.
    pub fn code(&self, window: &Window) -> Option<Vec<f32>> {
        let encoder = self.encoder.as_ref()?;
        let states = encoder.initial_states(window.batch, None);
        let z = encoder.forward(&window.acoustic, ACOUSTIC_DIMS, window, states);
        Some(batch_major(&z, window, encoder.dense_out.outputs))
    }

    /// The code the predictor reads (masked for `ae-mask`), time-major,
    /// and its width; `None` for the plain LSTM.
    fn code_time_major(&self, window: &Window) -> Option<(Vec<f32>, usize)> {
        let encoder = self.encoder.as_ref()?;
        let states = encoder.initial_states(window.batch, None);
        let mut z = encoder.forward(&window.acoustic, ACOUSTIC_DIMS, window, states);
        let dims = encoder.dense_out.outputs;
        if self.masked {
            for (row, &keep) in z.chunks_exact_mut(dims).zip(&window.onset) {
                row.iter_mut().for_each(|v| *v *= keep);
            }
        }
        Some((z, dims))
    }
}

/// Time-major rows (step × batch) reordered batch-major (batch × step).
fn batch_major(values: &[f32], window: &Window, dims: usize) -> Vec<f32> {
    let mut out = vec![0.0; values.len()];
    for t in 0..window.steps {
        for b in 0..window.batch {
            let from = (t * window.batch + b) * dims;
            let to = (b * window.steps + t) * dims;
            out[to..to + dims].copy_from_slice(&values[from..from + dims]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dense_layer_multiplies_its_input_and_control_blocks() {
        // W = [[1, 2], [3, 4], [5, 6]]: two input rows, one control row.
        let d = Dense {
            weight: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            bias: Some(vec![0.5, -0.5]),
            inputs: 3,
            outputs: 2,
        };
        let mut out = vec![0.0; 4];
        // Rows (x, c): ([1, 0], 0) and ([1, 1], 2).
        d.apply(
            &[1.0, 0.0, 1.0, 1.0],
            2,
            Some((&[0.0, 2.0], 1)),
            2,
            &mut out,
        );
        assert_eq!(out, [1.5, 1.5, 14.5, 17.5]);
    }

    #[test]
    fn time_major_rows_come_back_batch_major() {
        let w = Window {
            steps: 3,
            batch: 2,
            acoustic: Vec::new(),
            control: Vec::new(),
            onset: Vec::new(),
        };
        // Row (t, b) holds 10 t + b.
        let tm: Vec<f32> = (0..3)
            .flat_map(|t| (0..2).map(move |b| (10 * t + b) as f32))
            .collect();
        assert_eq!(batch_major(&tm, &w, 1), [0.0, 10.0, 20.0, 1.0, 11.0, 21.0]);
    }
}
