//! The LSTM cell update and its gradients, in SIMD on plain floats.
//!
//! burn's CPU backends evaluate `sigmoid` and `tanh` one value at a time
//! through libm, and in autodiff each of the cell's dozen small operations
//! is a node of its own; for this model that was over 40% of the time a song
//! took to dance, and the largest share of a training step after the matrix
//! products. These kernels do the whole update, and its backward pass, with
//! `wide`'s vectorised `exp` and `tanh`, eight values at a time. Inference
//! calls [`update`] directly; training reaches them through
//! [`super::cell_op`], which gives burn's autodiff the handwritten gradients.
//!
//! All kernels work on a batch of rows. A row of `gates` holds the four gate
//! pre-activations, `hidden` values each, in the order input, forget,
//! candidate, output; a row of a state holds `hidden` values:
//!
//! c = σ(f)·c_prev + σ(i)·tanh(g),  h = σ(o)·tanh(c).

use wide::f32x8;

/// Lanes of a SIMD vector.
const LANES: usize = 8;

/// Gate blocks of a row of `gates`.
const INPUT: usize = 0;
const FORGET: usize = 1;
const CANDIDATE: usize = 2;
const OUTPUT: usize = 3;

/// One inference step of the LSTM cell for a batch: the gate
/// pre-activations are the sum of `input` and `recurrent`; `cell` holds the
/// cell state and is updated in place; `out` receives the new hidden state.
pub fn update(input: &[f32], recurrent: &[f32], cell: &mut [f32], out: &mut [f32], hidden: usize) {
    let rows = input
        .chunks_exact(4 * hidden)
        .zip(recurrent.chunks_exact(4 * hidden));
    for (row, (x, r)) in rows.enumerate() {
        for k in (0..hidden).step_by(LANES) {
            let n = LANES.min(hidden - k);
            let g = |gate: usize| load(x, gate * hidden + k, n) + load(r, gate * hidden + k, n);
            let at = row * hidden + k;
            let c = new_state(g, load(cell, at, n));
            store(c, cell, at, n);
            store(new_hidden(g, c), out, at, n);
        }
    }
}

/// The new cell state `c = σ(f)·c_prev + σ(i)·tanh(g)`, into `c`.
#[cfg(any(test, feature = "train"))]
pub fn state(gates: &[f32], c_prev: &[f32], c: &mut [f32], hidden: usize) {
    for_lanes(gates, hidden, |row, k, n, g| {
        let at = row * hidden + k;
        store(new_state(g, load(c_prev, at, n)), c, at, n);
    });
}

/// The hidden state `h = σ(o)·tanh(c)`, into `h`.
#[cfg(any(test, feature = "train"))]
pub fn output(gates: &[f32], c: &[f32], h: &mut [f32], hidden: usize) {
    for_lanes(gates, hidden, |row, k, n, g| {
        let at = row * hidden + k;
        store(new_hidden(g, load(c, at, n)), h, at, n);
    });
}

/// The cell state of eight units from their gates and previous state.
fn new_state(g: impl Fn(usize) -> f32x8, c_prev: f32x8) -> f32x8 {
    sigmoid(g(FORGET)) * c_prev + sigmoid(g(INPUT)) * g(CANDIDATE).tanh()
}

/// The hidden state of eight units from their gates and cell state.
fn new_hidden(g: impl Fn(usize) -> f32x8, c: f32x8) -> f32x8 {
    sigmoid(g(OUTPUT)) * c.tanh()
}

/// The gradients of [`state`] given `dc`, the gradient of the loss with
/// respect to `c`: into `d_gates` (zero for the output gate) and `d_c_prev`.
#[cfg(any(test, feature = "train"))]
pub fn state_grad(
    gates: &[f32],
    c_prev: &[f32],
    dc: &[f32],
    d_gates: &mut [f32],
    d_c_prev: &mut [f32],
    hidden: usize,
) {
    for_lanes(gates, hidden, |row, k, n, g| {
        let at = row * hidden + k;
        let (i, f, cand) = (sigmoid(g(INPUT)), sigmoid(g(FORGET)), g(CANDIDATE).tanh());
        let dc = load(dc, at, n);
        let gate_at = |gate: usize| 4 * row * hidden + gate * hidden + k;
        let one = f32x8::ONE;
        store(dc * cand * i * (one - i), d_gates, gate_at(INPUT), n);
        store(
            dc * load(c_prev, at, n) * f * (one - f),
            d_gates,
            gate_at(FORGET),
            n,
        );
        store(dc * i * (one - cand * cand), d_gates, gate_at(CANDIDATE), n);
        store(f32x8::ZERO, d_gates, gate_at(OUTPUT), n);
        store(dc * f, d_c_prev, at, n);
    });
}

/// The gradients of [`output`] given `dh`: into `d_gates` (zero but for the
/// output gate) and `dc`.
#[cfg(any(test, feature = "train"))]
pub fn output_grad(
    gates: &[f32],
    c: &[f32],
    dh: &[f32],
    d_gates: &mut [f32],
    dc: &mut [f32],
    hidden: usize,
) {
    for_lanes(gates, hidden, |row, k, n, g| {
        let at = row * hidden + k;
        let (o, t) = (sigmoid(g(OUTPUT)), load(c, at, n).tanh());
        let dh = load(dh, at, n);
        let gate_at = |gate: usize| 4 * row * hidden + gate * hidden + k;
        for gate in [INPUT, FORGET, CANDIDATE] {
            store(f32x8::ZERO, d_gates, gate_at(gate), n);
        }
        let one = f32x8::ONE;
        store(dh * t * o * (one - o), d_gates, gate_at(OUTPUT), n);
        store(dh * o * (one - t * t), dc, at, n);
    });
}

/// Calls `f(row, k, n, gate)` for every row of `gates` and every run of
/// `n ≤ 8` units from unit `k`, where `gate(g)` loads those units of gate
/// block `g` of the row.
#[cfg(any(test, feature = "train"))]
fn for_lanes(
    gates: &[f32],
    hidden: usize,
    mut f: impl FnMut(usize, usize, usize, &dyn Fn(usize) -> f32x8),
) {
    for (row, g) in gates.chunks_exact(4 * hidden).enumerate() {
        for k in (0..hidden).step_by(LANES) {
            let n = LANES.min(hidden - k);
            f(row, k, n, &|gate| load(g, gate * hidden + k, n));
        }
    }
}

/// `n` values from `at` (the other lanes zero).
fn load(values: &[f32], at: usize, n: usize) -> f32x8 {
    let mut lanes = [0.0f32; LANES];
    lanes[..n].copy_from_slice(&values[at..at + n]);
    f32x8::from(lanes)
}

/// The first `n` lanes of `v`, to `values[at..]`.
fn store(v: f32x8, values: &mut [f32], at: usize, n: usize) {
    values[at..at + n].copy_from_slice(&v.to_array()[..n]);
}

/// The logistic function 1 / (1 + e^−x); `exp` overflowing to infinity for
/// very negative `x` gives 0, as it should.
fn sigmoid(x: f32x8) -> f32x8 {
    f32x8::ONE / (f32x8::ONE + (-x).exp())
}

#[cfg(test)]
mod tests {
    use super::{output, output_grad, state, state_grad, update};

    fn sigmoid(x: f32) -> f32 {
        1.0 / (1.0 + (-x).exp())
    }

    /// Gate pre-activations from -121 to 121: past ±88.7, where e^x
    /// overflows f32, as well as the small values of a trained net.
    fn wide_gates(n: usize) -> Vec<f32> {
        (0..n)
            .map(|k| ((k * 37 % 101) as f32 - 50.0) * 2.4)
            .collect()
    }

    fn wave(n: usize, rate: f32, scale: f32) -> Vec<f32> {
        (0..n).map(|k| (k as f32 * rate).sin() * scale).collect()
    }

    const HIDDEN_SIZES: [usize; 5] = [1, 5, 8, 13, 64];

    #[test]
    fn the_update_matches_the_scalar_formula_for_any_hidden_size() {
        for hidden in HIDDEN_SIZES {
            let batch = 3;
            let input = wide_gates(batch * 4 * hidden);
            let recurrent: Vec<f32> = (0..batch * 4 * hidden)
                .map(|k| (k as f32 * 0.3).cos())
                .collect();
            let start = wave(batch * hidden, 0.7, 2.0);
            let mut cell = start.clone();
            let mut out = vec![f32::NAN; batch * hidden];
            update(&input, &recurrent, &mut cell, &mut out, hidden);
            for b in 0..batch {
                for k in 0..hidden {
                    let at = |gate: usize| b * 4 * hidden + gate * hidden + k;
                    let g = |gate: usize| input[at(gate)] + recurrent[at(gate)];
                    let c = sigmoid(g(1)) * start[b * hidden + k] + sigmoid(g(0)) * g(2).tanh();
                    let h = sigmoid(g(3)) * c.tanh();
                    let at = b * hidden + k;
                    assert!((cell[at] - c).abs() < 1e-5, "c {} vs {c}", cell[at]);
                    assert!((out[at] - h).abs() < 1e-5, "h {} vs {h}", out[at]);
                }
            }
        }
    }

    /// The loss `Σ wc·c + Σ wh·h` of one step, in f64 with the scalar
    /// formula, for a finite-difference check.
    fn loss(gates: &[f32], c_prev: &[f32], wc: &[f32], wh: &[f32], hidden: usize) -> f64 {
        let s = |x: f64| 1.0 / (1.0 + (-x).exp());
        let mut total = 0.0;
        for (b, g) in gates.chunks_exact(4 * hidden).enumerate() {
            for k in 0..hidden {
                let gate = |n: usize| f64::from(g[n * hidden + k]);
                let at = b * hidden + k;
                let c = s(gate(1)) * f64::from(c_prev[at]) + s(gate(0)) * gate(2).tanh();
                let h = s(gate(3)) * c.tanh();
                total += f64::from(wc[at]) * c + f64::from(wh[at]) * h;
            }
        }
        total
    }

    #[test]
    fn the_gradients_match_finite_differences_for_any_hidden_size() {
        for hidden in HIDDEN_SIZES {
            let batch = 2;
            // Moderate pre-activations, where finite differences are exact
            // enough to compare.
            let gates = wave(batch * 4 * hidden, 0.9, 2.5);
            let c_prev = wave(batch * hidden, 0.4, 1.5);
            let wc = wave(batch * hidden, 1.3, 1.0);
            let wh = wave(batch * hidden, 2.1, 1.0);
            // Backward through output, then state: d loss / d c gets wc
            // directly and the output's share through h.
            let mut c = vec![0.0; batch * hidden];
            state(&gates, &c_prev, &mut c, hidden);
            let mut h = vec![0.0; batch * hidden];
            output(&gates, &c, &mut h, hidden);
            let mut d_gates_out = vec![f32::NAN; batch * 4 * hidden];
            let mut dc = vec![f32::NAN; batch * hidden];
            output_grad(&gates, &c, &wh, &mut d_gates_out, &mut dc, hidden);
            let dc: Vec<f32> = dc.iter().zip(&wc).map(|(a, b)| a + b).collect();
            let mut d_gates = vec![f32::NAN; batch * 4 * hidden];
            let mut d_c_prev = vec![f32::NAN; batch * hidden];
            state_grad(&gates, &c_prev, &dc, &mut d_gates, &mut d_c_prev, hidden);
            let eps = 1e-3;
            let numeric = |values: &[f32], k: usize, f: &dyn Fn(&[f32]) -> f64| {
                let (mut up, mut down) = (values.to_vec(), values.to_vec());
                up[k] += eps;
                down[k] -= eps;
                (f(&up) - f(&down)) / (2.0 * f64::from(eps))
            };
            for k in 0..gates.len() {
                let want = numeric(&gates, k, &|g| loss(g, &c_prev, &wc, &wh, hidden));
                let got = f64::from(d_gates[k] + d_gates_out[k]);
                assert!((got - want).abs() < 1e-3, "d gate {k}: {got} vs {want}");
            }
            for (k, &got) in d_c_prev.iter().enumerate() {
                let want = numeric(&c_prev, k, &|c| loss(&gates, c, &wc, &wh, hidden));
                let got = f64::from(got);
                assert!((got - want).abs() < 1e-3, "d c_prev {k}: {got} vs {want}");
            }
        }
    }
}
