//! The LSTM cell update at inference, in SIMD on plain floats.
//!
//! burn's CPU backends evaluate `sigmoid` and `tanh` one value at a time
//! through libm; for this model that was over 40% of the time a song took
//! to dance. Inference records no gradients, so it can leave burn after the
//! gate products and do the cell update with `wide`'s vectorised `exp` and
//! `tanh`, eight values at a time. Training keeps burn's operations, whose
//! gradients autodiff needs; `networks` tests that both give the same motion.

use wide::f32x8;

/// Lanes of a SIMD vector.
const LANES: usize = 8;

/// One step of the LSTM cell for a batch. Each row's four gate
/// pre-activations are the sum of its rows of `input` and `recurrent`,
/// `hidden` values a gate in the order input, forget, candidate, output;
/// `cell` holds the cell state and is updated in place; `out` receives the
/// new hidden state:
///
/// c ← σ(f)·c + σ(i)·tanh(g),  h ← σ(o)·tanh(c).
pub fn update(input: &[f32], recurrent: &[f32], cell: &mut [f32], out: &mut [f32], hidden: usize) {
    let rows = input
        .chunks_exact(4 * hidden)
        .zip(recurrent.chunks_exact(4 * hidden))
        .zip(cell.chunks_exact_mut(hidden))
        .zip(out.chunks_exact_mut(hidden));
    for (((x, r), c), h) in rows {
        for k in (0..hidden).step_by(LANES) {
            let n = LANES.min(hidden - k);
            // Lanes k.. of gate `gate`.
            let gate = |gate: usize| {
                let (mut a, mut b) = ([0.0f32; LANES], [0.0f32; LANES]);
                let at = gate * hidden + k;
                a[..n].copy_from_slice(&x[at..at + n]);
                b[..n].copy_from_slice(&r[at..at + n]);
                f32x8::from(a) + f32x8::from(b)
            };
            let mut old = [0.0f32; LANES];
            old[..n].copy_from_slice(&c[k..k + n]);
            let c_new = sigmoid(gate(1)) * f32x8::from(old) + sigmoid(gate(0)) * gate(2).tanh();
            let h_new = sigmoid(gate(3)) * c_new.tanh();
            c[k..k + n].copy_from_slice(&c_new.to_array()[..n]);
            h[k..k + n].copy_from_slice(&h_new.to_array()[..n]);
        }
    }
}

/// The logistic function 1 / (1 + e^−x); `exp` overflowing to infinity for
/// very negative `x` gives 0, as it should.
fn sigmoid(x: f32x8) -> f32x8 {
    f32x8::ONE / (f32x8::ONE + (-x).exp())
}

#[cfg(test)]
mod tests {
    use super::update;

    fn sigmoid(x: f32) -> f32 {
        1.0 / (1.0 + (-x).exp())
    }

    #[test]
    fn the_update_matches_the_scalar_formula_for_any_hidden_size() {
        for hidden in [1, 5, 8, 13, 64] {
            let batch = 3;
            // Pre-activations from -121 to 121: past ±88.7, where e^x
            // overflows f32, as well as the small values of a trained net.
            let input: Vec<f32> = (0..batch * 4 * hidden)
                .map(|k| ((k * 37 % 101) as f32 - 50.0) * 2.4)
                .collect();
            let recurrent: Vec<f32> = (0..batch * 4 * hidden)
                .map(|k| (k as f32 * 0.3).cos())
                .collect();
            let start: Vec<f32> = (0..batch * hidden)
                .map(|k| (k as f32 * 0.7).sin() * 2.0)
                .collect();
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
}
