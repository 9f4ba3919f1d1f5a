//! The LSTM cell update as two burn operations with handwritten gradients,
//! for training.
//!
//! Written with burn's own operations, one step of the cell is a dozen
//! autodiff nodes (four gate slices, three sigmoids, two tanh, products and
//! a sum), each allocating its outputs and, in the backward pass, its
//! gradients, with `sigmoid` and `tanh` evaluated one value at a time. Here
//! it is two nodes, [`state`] and [`output`], whose forward and backward
//! passes are [`super::cell`]'s SIMD kernels. Both read the whole
//! `[batch, 4·hidden]` gate tensor; autodiff adds their two gradients for it.
//!
//! The operations are a burn backend extension: on the CPU backends they
//! copy the small tensors to the host and back; on the autodiff backend
//! (feature `train`) they also register their backward pass.

use burn::backend::tensor::FloatTensor;
use burn::backend::{Backend, Dispatch, TensorMetadata, backend_extension};
use burn::tensor::{Tensor, TensorData};

use super::cell;

/// The cell state `σ(f)·c_prev + σ(i)·tanh(g)` from the gate
/// pre-activations `gates` (`[batch, 4·hidden]`, gates in the order input,
/// forget, candidate, output) and the previous cell state `c_prev`
/// (`[batch, hidden]`).
pub fn state(gates: Tensor<2>, c_prev: Tensor<2>) -> Tensor<2> {
    Tensor::from_dispatch(<Dispatch as CellOps>::lstm_cell_state(
        gates.into_dispatch(),
        c_prev.into_dispatch(),
    ))
}

/// The hidden state `σ(o)·tanh(c)` from the gate pre-activations and the
/// cell state `c` of the same step.
pub fn output(gates: Tensor<2>, c: Tensor<2>) -> Tensor<2> {
    Tensor::from_dispatch(<Dispatch as CellOps>::lstm_cell_output(
        gates.into_dispatch(),
        c.into_dispatch(),
    ))
}

/// The backend operations behind [`state`] and [`output`]. The default
/// bodies compute on the host and suit any backend without autodiff.
#[backend_extension(Flex, NdArray: cfg(feature = "ndarray"), Autodiff: cfg(feature = "train"))]
pub trait CellOps: Backend {
    /// [`state`] on a backend's tensors.
    fn lstm_cell_state(gates: FloatTensor<Self>, c_prev: FloatTensor<Self>) -> FloatTensor<Self> {
        on_host::<Self, 2>([gates, c_prev], |[g, c_prev], hidden, c| {
            cell::state(g, c_prev, c, hidden)
        })
    }

    /// [`output`] on a backend's tensors.
    fn lstm_cell_output(gates: FloatTensor<Self>, c: FloatTensor<Self>) -> FloatTensor<Self> {
        on_host::<Self, 2>([gates, c], |[g, c], hidden, h| {
            cell::output(g, c, h, hidden)
        })
    }
}

impl CellOps for burn::backend::Flex {}

#[cfg(feature = "ndarray")]
#[allow(deprecated)] // the ndarray backend is the deliberate opt-in
impl CellOps for burn::backend::NdArray {}

/// Runs `kernel(inputs, hidden, out)` on the values of a gate tensor
/// `[batch, 4·hidden]` followed by state-shaped tensors `[batch, hidden]`,
/// and gives `out`, state-shaped, as a tensor on the gates' device.
fn on_host<B: Backend, const N: usize>(
    tensors: [FloatTensor<B>; N],
    kernel: impl FnOnce([&[f32]; N], usize, &mut [f32]),
) -> FloatTensor<B> {
    let device = tensors[0].device();
    let [batch, width] = tensors[0].shape().dims();
    let hidden = width / 4;
    let values = tensors.map(values::<B>);
    let mut out = vec![0.0; batch * hidden];
    kernel(values.each_ref().map(Vec::as_slice), hidden, &mut out);
    B::float_from_data(TensorData::new(out, [batch, hidden]), &device)
}

/// Runs a gradient kernel `kernel(inputs, grad, d_gates, d_state)` on the
/// values of a gate tensor, a state-shaped tensor and the state-shaped
/// gradient of the operation's output, and gives the gradients of the gate
/// tensor and the state-shaped input.
#[cfg(feature = "train")]
fn grads_on_host<B: Backend>(
    gates: FloatTensor<B>,
    state: FloatTensor<B>,
    grad: FloatTensor<B>,
    kernel: impl FnOnce(&[f32], &[f32], &[f32], &mut [f32], &mut [f32], usize),
) -> (FloatTensor<B>, FloatTensor<B>) {
    let device = gates.device();
    let [batch, width] = gates.shape().dims();
    let hidden = width / 4;
    let (gates, state, grad) = (values::<B>(gates), values::<B>(state), values::<B>(grad));
    let mut d_gates = vec![0.0; batch * width];
    let mut d_state = vec![0.0; batch * hidden];
    kernel(&gates, &state, &grad, &mut d_gates, &mut d_state, hidden);
    (
        B::float_from_data(TensorData::new(d_gates, [batch, width]), &device),
        B::float_from_data(TensorData::new(d_state, [batch, hidden]), &device),
    )
}

/// The values of a backend's float tensor, row-major.
fn values<B: Backend>(t: FloatTensor<B>) -> Vec<f32> {
    burn::tensor::read_sync(B::float_into_data(t))
        .ok()
        .and_then(|data| data.try_into_vec::<f32>().ok())
        .unwrap_or_else(|| unreachable!("the model's tensors are f32 on the CPU"))
}

#[cfg(feature = "train")]
mod autodiff {
    use burn::backend::Backend;
    use burn::backend::autodiff::checkpoint::base::Checkpointer;
    use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
    use burn::backend::autodiff::grads::Gradients;
    use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
    use burn::backend::autodiff::{Autodiff, NodeId};
    use burn::backend::tensor::FloatTensor;

    use super::{CellOps, cell, grads_on_host};

    impl<B: CellOps, C: CheckpointStrategy> CellOps for Autodiff<B, C> {
        fn lstm_cell_state(
            gates: FloatTensor<Self>,
            c_prev: FloatTensor<Self>,
        ) -> FloatTensor<Self> {
            tracked::<B, C>(
                CellBackward(cell::state_grad),
                gates,
                c_prev,
                B::lstm_cell_state,
            )
        }

        fn lstm_cell_output(gates: FloatTensor<Self>, c: FloatTensor<Self>) -> FloatTensor<Self> {
            tracked::<B, C>(
                CellBackward(cell::output_grad),
                gates,
                c,
                B::lstm_cell_output,
            )
        }
    }

    /// A gradient kernel of [`cell`]: inputs (gates, state), the output's
    /// gradient, and the two inputs' gradients to fill.
    type GradKernel = fn(&[f32], &[f32], &[f32], &mut [f32], &mut [f32], usize);

    /// The backward pass of either operation; its state is the operation's
    /// two inputs.
    #[derive(Debug)]
    struct CellBackward(GradKernel);

    impl<B: Backend> Backward<B, 2> for CellBackward {
        type State = (FloatTensor<B>, FloatTensor<B>);

        fn backward(self, ops: Ops<Self::State, 2>, grads: &mut Gradients, _: &mut Checkpointer) {
            let (gates, state) = ops.state;
            let grad = grads.consume::<B>(&ops.node);
            let (d_gates, d_state) = grads_on_host::<B>(gates, state, grad, self.0);
            let parents: [Option<NodeId>; 2] =
                ops.parents.each_ref().map(|p| p.as_ref().map(|n| n.id));
            for (parent, grad) in parents.into_iter().zip([d_gates, d_state]) {
                if let Some(id) = parent {
                    grads.register::<B>(id, grad);
                }
            }
        }
    }

    /// Runs `forward` on the inner backend and, when an input is tracked,
    /// records the operation with its inputs for `backward`.
    fn tracked<B: Backend, C: CheckpointStrategy>(
        backward: CellBackward,
        gates: FloatTensor<Autodiff<B, C>>,
        state: FloatTensor<Autodiff<B, C>>,
        forward: fn(FloatTensor<B>, FloatTensor<B>) -> FloatTensor<B>,
    ) -> FloatTensor<Autodiff<B, C>> {
        match backward
            .prepare::<C>([gates.node(), state.node()])
            .compute_bound()
            .stateful()
        {
            OpsKind::Tracked(prep) => {
                let (gates, state) = (gates.into_primitive(), state.into_primitive());
                let out = forward(gates.clone(), state.clone());
                prep.finish((gates, state), out)
            }
            OpsKind::UnTracked(prep) => {
                prep.finish(forward(gates.into_primitive(), state.into_primitive()))
            }
        }
    }
}

#[cfg(all(test, feature = "train"))]
mod tests {
    use burn::tensor::activation::sigmoid;
    use burn::tensor::{Device, Tensor, TensorData};

    use super::{output, state};

    /// One step with burn's own operations: the reference.
    fn composed(gates: Tensor<2>, c_prev: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let [i, f, g, o]: [Tensor<2>; 4] = gates
            .chunk(4, 1)
            .try_into()
            .unwrap_or_else(|_| unreachable!("four gates"));
        let c = sigmoid(f) * c_prev + sigmoid(i) * g.tanh();
        let h = sigmoid(o) * c.clone().tanh();
        (c, h)
    }

    fn fused(gates: Tensor<2>, c_prev: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let c = state(gates.clone(), c_prev);
        let h = output(gates, c.clone());
        (c, h)
    }

    fn wave(shape: [usize; 2], rate: f32, scale: f32, device: &Device) -> Tensor<2> {
        let n = shape[0] * shape[1];
        let values: Vec<f32> = (0..n).map(|k| (k as f32 * rate).sin() * scale).collect();
        Tensor::from_data(TensorData::new(values, shape), device)
    }

    fn values_of(t: Tensor<2>) -> Vec<f32> {
        t.into_data()
            .try_into_vec::<f32>()
            .unwrap_or_else(|_| unreachable!("f32 tensors"))
    }

    fn close(a: Tensor<2>, b: Tensor<2>, what: &str) {
        let (a, b) = (values_of(a), values_of(b));
        assert_eq!(a.len(), b.len());
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!((x - y).abs() < 1e-5, "{what}[{k}]: {x} vs {y}");
        }
    }

    /// Two steps of a cell (so that the gradient also flows from one step's
    /// cell state into the previous one's), a loss weighting every output,
    /// and the gradients of the gates of both steps and of the first state.
    fn gradients(
        step: fn(Tensor<2>, Tensor<2>) -> (Tensor<2>, Tensor<2>),
        batch: usize,
        hidden: usize,
        device: &Device,
    ) -> Vec<Tensor<2>> {
        let g1 = wave([batch, 4 * hidden], 0.9, 3.0, device).require_grad();
        let g2 = wave([batch, 4 * hidden], 0.31, 2.0, device).require_grad();
        let c0 = wave([batch, hidden], 0.4, 1.5, device).require_grad();
        let (c1, h1) = step(g1.clone(), c0.clone());
        let (c2, h2) = step(g2.clone(), c1.clone());
        let weight = |rate| wave([batch, hidden], rate, 1.0, device);
        let loss = (c1 * weight(1.3)).sum()
            + (h1 * weight(2.1)).sum()
            + (c2 * weight(0.7)).sum()
            + (h2 * weight(1.7)).sum();
        let grads = loss.backward();
        [g1, g2, c0]
            .iter()
            .map(|t| t.grad(&grads).unwrap_or_else(|| panic!("no gradient")))
            .collect()
    }

    #[test]
    fn the_operations_give_the_values_and_gradients_of_burns_own() {
        let device = crate::model::device().autodiff();
        for hidden in [3, 8, 13] {
            let batch = 4;
            let gates = wave([batch, 4 * hidden], 0.9, 3.0, &device);
            let c_prev = wave([batch, hidden], 0.4, 1.5, &device);
            let (c, h) = fused(gates.clone(), c_prev.clone());
            let (c_ref, h_ref) = composed(gates, c_prev);
            close(c, c_ref, "c");
            close(h, h_ref, "h");
            let got = gradients(fused, batch, hidden, &device);
            let want = gradients(composed, batch, hidden, &device);
            for ((g, w), what) in got
                .into_iter()
                .zip(want)
                .zip(["d gates 1", "d gates 2", "d c0"])
            {
                close(g, w, what);
            }
        }
    }
}
