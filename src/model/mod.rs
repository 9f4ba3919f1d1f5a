//! The dance model of *Dance with Melody* (section 5.2 and the three variants
//! of section 6.2): music features in, motion features out.
//!
//! - [`config`]: the variants, the layer sizes and the window length;
//! - [`song`]: a song's per-frame network input (acoustic features, temporal
//!   indexes, style);
//! - [`network`]: the networks' weights and forward pass, in plain Rust;
//! - `cell`: the LSTM cell update and its gradients, in SIMD;
//! - [`weights`]: the model file (configuration, statistics, weights) and the
//!   pretrained model embedded in the binary;
//! - [`infer`]: [`Dancer`], a whole song danced in overlapping windows;
//! - [`metric`]: the validation metric of Eq. 10 and the joint speed;
//! - [`eval`]: validation of a model on the dataset's validation songs;
//! - with the cargo feature `train`: [`trainable`] (the networks on burn,
//!   which autodiff records), `cell_op` (the cell update as burn operations
//!   with handwritten gradients), [`loss`] (the training loss of Eq. 9) and
//!   [`train`] (the training loop).

mod cell;
#[cfg(feature = "train")]
mod cell_op;
pub mod config;
pub mod dataset_song;
pub mod eval;
pub mod infer;
#[cfg(feature = "train")]
pub mod loss;
pub mod metric;
pub mod network;
pub mod song;
#[cfg(feature = "train")]
pub mod train;
#[cfg(feature = "train")]
pub mod trainable;
pub mod weights;

pub use config::{ConfigError, ModelConfig, Variant};
pub use infer::Dancer;
pub use network::Network;
pub use weights::{ModelError, ModelFile};

/// The CPU device training runs on: flex, or ndarray when the crate is
/// built with the `ndarray` feature.
#[cfg(feature = "train")]
pub fn device() -> burn::tensor::Device {
    #[cfg(feature = "ndarray")]
    #[allow(deprecated)] // the ndarray backend is the deliberate opt-in
    return burn::tensor::Device::ndarray();
    #[cfg(not(feature = "ndarray"))]
    burn::tensor::Device::flex()
}
