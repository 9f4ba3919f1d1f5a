//! The dance model of *Dance with Melody* (section 5.2 and the three variants
//! of section 6.2) on burn's CPU backend: music features in, motion features
//! out.
//!
//! - [`config`]: the variants, the layer sizes and the window length;
//! - [`song`]: a song's per-frame network input (acoustic features, temporal
//!   indexes, style);
//! - [`networks`]: the layers and the three variants sharing them;
//! - `cell`: the LSTM cell update and its gradients, in SIMD;
//! - `cell_op`: those as burn operations with handwritten gradients, for
//!   training;
//! - [`loss`]: the training loss of Eq. 9 and the validation metric of Eq. 10;
//! - [`weights`]: the model file (configuration, statistics, weights) and the
//!   pretrained models embedded in the binary;
//! - [`infer`]: [`Dancer`], a whole song danced in overlapping windows;
//! - [`eval`]: validation of a model on the dataset's validation songs;
//! - `train` (cargo feature `train`): the training loop.

mod cell;
mod cell_op;
pub mod config;
pub mod eval;
pub mod infer;
pub mod loss;
pub mod networks;
pub mod song;
#[cfg(feature = "train")]
pub mod train;
pub mod weights;

pub use config::{ModelConfig, Variant};
pub use infer::Dancer;
pub use weights::{ModelError, ModelFile};

/// The CPU device inference runs on: flex, or ndarray when the crate is built
/// with the `ndarray` feature (and without flex being asked for).
pub fn device() -> burn::tensor::Device {
    #[cfg(feature = "ndarray")]
    #[allow(deprecated)] // the ndarray backend is the deliberate opt-in
    return burn::tensor::Device::ndarray();
    #[cfg(not(feature = "ndarray"))]
    burn::tensor::Device::flex()
}
