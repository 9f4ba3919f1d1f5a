//! What a model is: its variant, its layer sizes and the window it was trained
//! on. Stored as JSON in every model file.

use serde::{Deserialize, Serialize};

use crate::features::temporal;
use crate::motion::target::DIMS;

/// Acoustic input dimensions per frame (the paper's Table 1).
pub const ACOUSTIC_DIMS: usize = 16;
/// Positions in the style one-hot: a model dances up to this many styles,
/// each in the position of its place in the model's style list.
pub const STYLE_DIMS: usize = 4;
/// The control signal fed to every recurrent layer: the three temporal
/// indexes followed by the style one-hot.
pub const CONTROL_DIMS: usize = temporal::NAMES.len() + STYLE_DIMS;
/// Motion output dimensions per frame: 63 pose features and 4 root channels.
pub const MOTION_DIMS: usize = DIMS;

/// The default weight of the dynamics term in training (docs/training.md says
/// why the paper's loss needs it).
pub const DYNAMICS_WEIGHT: f32 = 1.0;

/// The three models of the paper's section 6.2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// Dense, three stacked LSTM layers, dense: acoustic features straight to
    /// motion.
    Lstm,
    /// The LSTM-autoencoder without masking: the motion predictor reads the
    /// code `Z'` of every frame.
    Ae,
    /// The LSTM-autoencoder with masking (the paper's model): the code is
    /// kept only on the first frame of each beat.
    AeMask,
}

impl Variant {
    /// All variants, in the paper's order.
    pub const ALL: [Variant; 3] = [Variant::Lstm, Variant::Ae, Variant::AeMask];

    /// The command-line name: `lstm`, `ae` or `ae-mask`.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Lstm => "lstm",
            Variant::Ae => "ae",
            Variant::AeMask => "ae-mask",
        }
    }

    /// The variant of a command-line name.
    pub fn from_name(name: &str) -> Option<Variant> {
        Variant::ALL.into_iter().find(|v| v.name() == name)
    }

    /// Whether the variant has the acoustic feature extractor (encoder and
    /// decoder).
    pub fn has_autoencoder(self) -> bool {
        self != Variant::Lstm
    }
}

/// Why a model configuration makes no network.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A layer size is zero.
    #[error("layer sizes must be positive")]
    LayerSize,
    /// The window is under two frames.
    #[error("window of {0} frames is too short")]
    Window(usize),
    /// The dynamics weight is negative or not finite.
    #[error("dynamics weight {0} is not a weight")]
    Dynamics(f32),
    /// The initial state's deviation is negative or not finite.
    #[error("init_noise {0} is not a standard deviation")]
    InitNoise(f32),
}

/// The sizes of a model. The defaults are the shipped model's, except
/// `balance_styles`, which its training turned on (`--balance-styles`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelConfig {
    /// Which of the three models.
    pub variant: Variant,
    /// Units of the motion predictor's dense and LSTM layers.
    pub hidden: usize,
    /// Units of the encoder's and decoder's dense and LSTM layers.
    pub code_hidden: usize,
    /// Dimensions of the code `Z` (fewer than [`ACOUSTIC_DIMS`]).
    pub code: usize,
    /// Number of stacked LSTM layers in the motion predictor (3 in the paper).
    pub layers: usize,
    /// Frames per training window; inference dances a song in windows of
    /// this length overlapping by a quarter.
    pub window: usize,
    /// Standard deviation of the random initial LSTM state of the motion
    /// predictor, where a dance's seed enters.
    pub init_noise: f32,
    /// Weight of the dynamics term (`loss::dynamics`) added to the paper's
    /// loss in training; 0 trains on the paper's loss alone, as model files
    /// without the field were.
    #[serde(default)]
    pub dynamics: f32,
    /// Whether training draws its windows style by style, each style in
    /// proportion to the square root of its frames, rather than uniformly
    /// over all frames (where waltz, with most of the data, has 61% of
    /// them); false in model files without the field.
    #[serde(default)]
    pub balance_styles: bool,
}

impl ModelConfig {
    /// The default sizes for a variant.
    pub fn new(variant: Variant) -> ModelConfig {
        ModelConfig {
            variant,
            hidden: 64,
            code_hidden: 64,
            code: 8,
            layers: 3,
            window: 100,
            init_noise: 0.5,
            dynamics: DYNAMICS_WEIGHT,
            balance_styles: false,
        }
    }

    /// Checks that the sizes make a network.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.hidden == 0 || self.code_hidden == 0 || self.code == 0 || self.layers == 0 {
            return Err(ConfigError::LayerSize);
        }
        if self.window < 2 {
            return Err(ConfigError::Window(self.window));
        }
        if !(self.dynamics.is_finite() && self.dynamics >= 0.0) {
            return Err(ConfigError::Dynamics(self.dynamics));
        }
        if !(self.init_noise.is_finite() && self.init_noise >= 0.0) {
            return Err(ConfigError::InitNoise(self.init_noise));
        }
        Ok(())
    }
}
