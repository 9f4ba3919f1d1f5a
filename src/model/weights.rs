//! The model file: a trained network with everything needed to use it.
//!
//! Layout: the 8 bytes `D2GMODEL`, the header length as a little-endian
//! `u32`, the header as JSON ([`Header`]: configuration, normalisation
//! statistics, styles, training steps and seed), zero padding to a multiple
//! of 64 bytes, then the weights as a burnpack record. The weights are copied
//! into an aligned buffer before burn reads them, so bytes from
//! `include_bytes!` (aligned to 1 only) load safely.

use std::path::Path;

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device};
use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

use crate::motion::target::DIMS;
use crate::motion::{Stats, Style};

use super::config::ModelConfig;
use super::networks::Network;

/// First bytes of every model file.
pub const MAGIC: &[u8; 8] = b"D2GMODEL";
/// Alignment of the weights within the file.
const ALIGN: usize = 64;

/// What is wrong with a model file.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file cannot be read or written.
    #[error("model file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The bytes are not a model file of this format.
    #[error("not a dance2gltf model file: {0}")]
    Format(String),
    /// The header JSON is malformed.
    #[error("model header: {0}")]
    Header(#[from] serde_json::Error),
    /// The weights do not fit the configured network.
    #[error("model weights: {0}")]
    Weights(String),
    /// No embedded model dances this style.
    #[error("no pretrained model for style {0}")]
    NoModel(String),
}

/// The JSON header of a model file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Layer sizes, variant and window.
    pub config: ModelConfig,
    /// Mean and standard deviation of the 67 motion values the network
    /// predicts normalised.
    pub stats: Stats,
    /// The styles (names as in [`Style::name`]) the model was trained on.
    pub styles: Vec<String>,
    /// Training steps done.
    pub steps: usize,
    /// Seed of the training run.
    pub seed: u64,
}

impl Header {
    /// A fingerprint of the model: the CRC-32 of the header's JSON, which
    /// holds the configuration, the statistics, the training steps and seed
    /// (a training run depends only on those). A unit library records the
    /// fingerprint of the model whose code it carries.
    pub fn fingerprint(&self) -> u32 {
        crc32fast::hash(&serde_json::to_vec(self).unwrap_or_default())
    }

    /// Whether the model was trained on `style`.
    pub fn dances(&self, style: Style) -> bool {
        self.styles.iter().any(|s| s == style.name())
    }
}

/// A trained model: its header and its network.
#[derive(Debug)]
pub struct ModelFile {
    /// Configuration, statistics and provenance.
    pub header: Header,
    /// The network with its trained weights.
    pub network: Network,
}

impl ModelFile {
    /// The model as file bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, ModelError> {
        let json = serde_json::to_vec(&self.header)?;
        let mut out = Vec::with_capacity(json.len() + ALIGN * 2);
        out.extend_from_slice(MAGIC);
        let len =
            u32::try_from(json.len()).map_err(|_| ModelError::Format("header too long".into()))?;
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&json);
        out.resize(out.len().div_ceil(ALIGN) * ALIGN, 0);
        let weights = self
            .network
            .clone()
            .into_record()
            .into_bytes()
            .map_err(|e| ModelError::Weights(e.to_string()))?;
        out.extend_from_slice(&weights);
        Ok(out)
    }

    /// Reads a model from file bytes onto `device`.
    pub fn from_bytes(bytes: &[u8], device: &Device) -> Result<ModelFile, ModelError> {
        let rest = bytes
            .strip_prefix(MAGIC.as_slice())
            .ok_or_else(|| ModelError::Format("it does not start with D2GMODEL".into()))?;
        let (len, rest) = rest
            .split_first_chunk::<4>()
            .ok_or_else(|| ModelError::Format("it ends before the header".into()))?;
        let len = u32::from_le_bytes(*len) as usize;
        let json = rest
            .get(..len)
            .ok_or_else(|| ModelError::Format("it ends inside the header".into()))?;
        let header: Header = serde_json::from_slice(json)?;
        header.config.check().map_err(ModelError::Format)?;
        if header.stats.dims() != DIMS {
            return Err(ModelError::Format(format!(
                "its statistics have {} dimensions, not {DIMS}",
                header.stats.dims()
            )));
        }
        let start = (MAGIC.len() + 4 + len).div_ceil(ALIGN) * ALIGN;
        let weights = bytes
            .get(start..)
            .filter(|w| !w.is_empty())
            .ok_or_else(|| ModelError::Format("it has no weights".into()))?;
        // An aligned copy: burn may read the tensors in place.
        let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(weights.to_vec()))
            .map_err(|e| ModelError::Weights(e.to_string()))?;
        let skeleton = Network::new(&header.config, &mut StdRng::seed_from_u64(0), device);
        let network = skeleton
            .try_load_record(record)
            .map_err(|e| ModelError::Weights(e.to_string()))?;
        Ok(ModelFile { header, network })
    }

    /// Writes the model to a file.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        let bytes = self.to_bytes()?;
        std::fs::write(path, bytes).map_err(|source| ModelError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Reads a model file onto `device`.
    pub fn load(path: &Path, device: &Device) -> Result<ModelFile, ModelError> {
        let bytes = std::fs::read(path).map_err(|source| ModelError::Io {
            path: path.display().to_string(),
            source,
        })?;
        ModelFile::from_bytes(&bytes, device)
    }
}

/// The pretrained model built into the binary: the LSTM-autoencoder with
/// masking, trained by `dance2gltf train --style all` on all four styles and
/// conditioned on the style (see docs/training.md).
static PRETRAINED: &[u8] = include_bytes!("../../assets/models/ae-mask-all.d2g");

/// The pretrained model built into the binary, read onto `device`.
pub fn pretrained(device: &Device) -> Result<ModelFile, ModelError> {
    ModelFile::from_bytes(PRETRAINED, device)
}

/// The pretrained model that dances `style`, read onto `device`.
pub fn embedded(style: Style, device: &Device) -> Result<ModelFile, ModelError> {
    let model = pretrained(device)?;
    if !model.header.dances(style) {
        return Err(ModelError::NoModel(style.name().into()));
    }
    Ok(model)
}
