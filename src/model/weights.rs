//! The model file: a trained network with everything needed to use it.
//!
//! Layout: the 8 bytes `D2GMODEL`, the header length as a little-endian
//! `u32`, the header as JSON ([`Header`]: configuration, normalisation
//! statistics, styles, training steps and seed, and how the weights are
//! stored), zero padding to a multiple of 64 bytes, then the weights.
//!
//! The weights are a SafeTensors block ([`WeightsFormat::Safetensors`]):
//! one little-endian f32 tensor per parameter, named by where it sits, such
//! as `predictor.lstm.2.recurrent.weight` (`[inputs, outputs]`) or
//! `encoder.dense_in.bias` (`[outputs]`). Inference reads them into the
//! plain [`Network`]; training converts them to and from burn modules.
//! Files written before the weights moved out of burn hold a burn record
//! ([`WeightsFormat::Burnpack`]); a build with the `train` feature reads
//! those too and saves them in the new form.

use std::path::Path;

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};

use crate::motion::target::DIMS;
use crate::motion::{Stats, Style};

use super::config::{ACOUSTIC_DIMS, CONTROL_DIMS, MOTION_DIMS, ModelConfig, STYLE_DIMS};
use super::network::{Dense, Lstm, LstmBlock, Network};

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
    /// A model file that cannot be used, and why.
    #[error("model file {path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// What is wrong with its contents.
        reason: Box<ModelError>,
    },
    /// The bytes are not a model file of this format.
    #[error("not a dance2gltf model file: {0}")]
    Format(String),
    /// The header JSON is malformed.
    #[error("model header: {0}")]
    Header(#[from] serde_json::Error),
    /// The configuration in the header makes no network.
    #[error("model configuration: {0}")]
    Config(#[from] super::config::ConfigError),
    /// The weights do not fit the configured network.
    #[error("model weights: {0}")]
    Weights(String),
    /// The model does not dance this style.
    #[error("the model does not dance {0}")]
    NoModel(String),
}

/// How a model file stores its weights.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeightsFormat {
    /// A burn record: files written before the weights moved out of burn
    /// (their headers have no `weights` field). Readable only with the
    /// `train` feature.
    #[default]
    Burnpack,
    /// A SafeTensors block of named f32 tensors.
    Safetensors,
}

/// The JSON header of a model file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Layer sizes, variant and window.
    pub config: ModelConfig,
    /// Mean and standard deviation of the 67 motion values the network
    /// predicts normalised.
    pub stats: Stats,
    /// The styles (names as in [`Style::name`]) the model was trained on,
    /// each danced with the one-hot position of its place in this list (at
    /// most [`STYLE_DIMS`] of them).
    pub styles: Vec<String>,
    /// Training steps done.
    pub steps: usize,
    /// Seed of the training run.
    pub seed: u64,
    /// How the file stores the weights.
    #[serde(default)]
    pub weights: WeightsFormat,
}

/// What identifies a trained model: everything in the header but how the
/// weights are stored.
#[derive(Serialize)]
struct Identity<'a> {
    config: &'a ModelConfig,
    stats: &'a Stats,
    styles: &'a [String],
    steps: usize,
    seed: u64,
}

impl Header {
    /// A fingerprint of the model: the CRC-32 of the JSON of its
    /// configuration, statistics, styles, training steps and seed (a
    /// training run depends only on those; how the file stores the weights
    /// does not count). A unit library records the fingerprint of the model
    /// whose code it carries.
    pub fn fingerprint(&self) -> u32 {
        let identity = Identity {
            config: &self.config,
            stats: &self.stats,
            styles: &self.styles,
            steps: self.steps,
            seed: self.seed,
        };
        crc32fast::hash(&serde_json::to_vec(&identity).unwrap_or_default())
    }

    /// Whether the model was trained on `style`.
    pub fn dances(&self, style: Style) -> bool {
        self.slot(style).is_some()
    }

    /// The one-hot position the model dances `style` with: its place in
    /// [`Header::styles`].
    pub fn slot(&self, style: Style) -> Option<usize> {
        self.styles.iter().position(|s| s == style.name())
    }

    /// The styles the model dances, in its list's order.
    pub fn style_list(&self) -> Vec<Style> {
        self.styles
            .iter()
            .filter_map(|s| Style::new(s).ok())
            .collect()
    }
}

/// A trained model: its header and its network.
#[derive(Clone, Debug)]
pub struct ModelFile {
    /// Configuration, statistics and provenance.
    pub header: Header,
    /// The network with its trained weights.
    pub network: Network,
}

/// The names and shapes of a network's tensors, in file order.
fn layout(network: &Network) -> Vec<(String, &Dense)> {
    let mut out = Vec::new();
    let stages = [
        ("encoder", network.encoder.as_ref()),
        ("decoder", network.decoder.as_ref()),
        ("predictor", Some(&network.predictor)),
    ];
    for (name, stage) in stages {
        let Some(stage) = stage else { continue };
        out.push((format!("{name}.dense_in"), &stage.dense_in));
        for (i, l) in stage.lstm.iter().enumerate() {
            out.push((format!("{name}.lstm.{i}.input"), &l.input));
            out.push((format!("{name}.lstm.{i}.recurrent"), &l.recurrent));
        }
        out.push((format!("{name}.dense_out"), &stage.dense_out));
    }
    out
}

/// The network's weights as a SafeTensors block.
fn to_safetensors(network: &Network) -> Result<Vec<u8>, ModelError> {
    let bytes = |v: &[f32]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
    let mut blobs: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
    for (name, dense) in layout(network) {
        blobs.push((
            format!("{name}.weight"),
            vec![dense.inputs, dense.outputs],
            bytes(&dense.weight),
        ));
        if let Some(b) = &dense.bias {
            blobs.push((format!("{name}.bias"), vec![dense.outputs], bytes(b)));
        }
    }
    let views: Vec<(String, TensorView<'_>)> = blobs
        .iter()
        .map(|(name, shape, data)| {
            TensorView::new(Dtype::F32, shape.clone(), data)
                .map(|v| (name.clone(), v))
                .map_err(|e| ModelError::Weights(format!("{name}: {e}")))
        })
        .collect::<Result<_, _>>()?;
    safetensors::serialize(views, None).map_err(|e| ModelError::Weights(e.to_string()))
}

/// Reads one tensor of `tensors`, checking its shape.
fn read(tensors: &SafeTensors<'_>, name: &str, shape: &[usize]) -> Result<Vec<f32>, ModelError> {
    let view = tensors
        .tensor(name)
        .map_err(|_| ModelError::Weights(format!("no tensor {name}")))?;
    if view.dtype() != Dtype::F32 || view.shape() != shape {
        return Err(ModelError::Weights(format!(
            "{name} is {:?} {:?}, not F32 {shape:?}",
            view.dtype(),
            view.shape()
        )));
    }
    Ok(view
        .data()
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect())
}

/// A dense layer `name` of `inputs × outputs`, with a bias or without.
fn read_dense(
    tensors: &SafeTensors<'_>,
    name: &str,
    inputs: usize,
    outputs: usize,
    bias: bool,
) -> Result<Dense, ModelError> {
    Ok(Dense {
        weight: read(tensors, &format!("{name}.weight"), &[inputs, outputs])?,
        bias: if bias {
            Some(read(tensors, &format!("{name}.bias"), &[outputs])?)
        } else {
            None
        },
        inputs,
        outputs,
    })
}

/// A stage `name` reading `d_in` values (and the control), with `layers`
/// LSTMs of `hidden` units, giving `d_out` values.
fn read_stage(
    tensors: &SafeTensors<'_>,
    name: &str,
    (d_in, hidden, layers, d_out): (usize, usize, usize, usize),
) -> Result<LstmBlock, ModelError> {
    Ok(LstmBlock {
        dense_in: read_dense(
            tensors,
            &format!("{name}.dense_in"),
            d_in + CONTROL_DIMS,
            hidden,
            true,
        )?,
        lstm: (0..layers)
            .map(|i| {
                Ok(Lstm {
                    input: read_dense(
                        tensors,
                        &format!("{name}.lstm.{i}.input"),
                        hidden + CONTROL_DIMS,
                        4 * hidden,
                        true,
                    )?,
                    recurrent: read_dense(
                        tensors,
                        &format!("{name}.lstm.{i}.recurrent"),
                        hidden,
                        4 * hidden,
                        false,
                    )?,
                })
            })
            .collect::<Result<_, ModelError>>()?,
        dense_out: read_dense(tensors, &format!("{name}.dense_out"), hidden, d_out, true)?,
    })
}

/// The network a configuration describes, its weights from a SafeTensors
/// block.
fn from_safetensors(bytes: &[u8], config: &ModelConfig) -> Result<Network, ModelError> {
    let tensors =
        SafeTensors::deserialize(bytes).map_err(|e| ModelError::Weights(e.to_string()))?;
    let c = config;
    let (encoder, decoder, predictor_in) = if c.variant.has_autoencoder() {
        (
            Some(read_stage(
                &tensors,
                "encoder",
                (ACOUSTIC_DIMS, c.code_hidden, 1, c.code),
            )?),
            Some(read_stage(
                &tensors,
                "decoder",
                (c.code, c.code_hidden, 1, ACOUSTIC_DIMS),
            )?),
            c.code,
        )
    } else {
        (None, None, ACOUSTIC_DIMS)
    };
    let predictor = read_stage(
        &tensors,
        "predictor",
        (predictor_in, c.hidden, c.layers, MOTION_DIMS),
    )?;
    Ok(Network {
        encoder,
        decoder,
        predictor,
        masked: c.variant == super::Variant::AeMask,
        init_noise: c.init_noise,
    })
}

/// The network of an older file, its weights a burn record.
#[cfg(feature = "train")]
fn from_burnpack(bytes: &[u8], config: &ModelConfig) -> Result<Network, ModelError> {
    use burn::module::Module;
    use burn::store::ModuleRecord;
    use burn::tensor::Bytes;
    use rand::SeedableRng;
    // An aligned copy: burn may read the tensors in place.
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| ModelError::Weights(e.to_string()))?;
    let device = super::device();
    let skeleton = super::trainable::Trainable::new(
        config,
        &mut rand::rngs::StdRng::seed_from_u64(0),
        &device,
    );
    let network = skeleton
        .try_load_record(record)
        .map_err(|e| ModelError::Weights(e.to_string()))?;
    Ok(network.to_network())
}

#[cfg(not(feature = "train"))]
fn from_burnpack(_: &[u8], _: &ModelConfig) -> Result<Network, ModelError> {
    Err(ModelError::Format(
        "its weights are a burn record, which only a build with the `train` feature reads \
         (`cargo build --release --features train`); saving it from there converts it"
            .into(),
    ))
}

impl ModelFile {
    /// The model as file bytes (its weights as SafeTensors).
    pub fn to_bytes(&self) -> Result<Vec<u8>, ModelError> {
        let header = Header {
            weights: WeightsFormat::Safetensors,
            ..self.header.clone()
        };
        let json = serde_json::to_vec(&header)?;
        let mut out = Vec::with_capacity(json.len() + ALIGN * 2);
        out.extend_from_slice(MAGIC);
        let len =
            u32::try_from(json.len()).map_err(|_| ModelError::Format("header too long".into()))?;
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&json);
        out.resize(out.len().div_ceil(ALIGN) * ALIGN, 0);
        out.extend_from_slice(&to_safetensors(&self.network)?);
        Ok(out)
    }

    /// Reads a model from file bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<ModelFile, ModelError> {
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
        let mut header: Header = serde_json::from_slice(json)?;
        header.config.check()?;
        if header.styles.is_empty() || header.styles.len() > STYLE_DIMS {
            return Err(ModelError::Format(format!(
                "it names {} styles, not 1 to {STYLE_DIMS}",
                header.styles.len()
            )));
        }
        if let Some(bad) = header.styles.iter().find(|s| Style::new(s).is_err()) {
            return Err(ModelError::Format(format!("{bad:?} is not a style name")));
        }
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
        let network = match header.weights {
            WeightsFormat::Safetensors => from_safetensors(weights, &header.config)?,
            WeightsFormat::Burnpack => from_burnpack(weights, &header.config)?,
        };
        header.weights = WeightsFormat::Safetensors;
        Ok(ModelFile { header, network })
    }

    /// Writes the model to a file.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        let bytes = self.to_bytes()?;
        crate::output::write_atomically(path, &bytes).map_err(|e| ModelError::Io {
            path: path.display().to_string(),
            source: e.source,
        })
    }

    /// Reads a model file; its errors name the file.
    pub fn load(path: &Path) -> Result<ModelFile, ModelError> {
        let bytes = std::fs::read(path).map_err(|source| ModelError::Io {
            path: path.display().to_string(),
            source,
        })?;
        ModelFile::from_bytes(&bytes).map_err(|reason| ModelError::File {
            path: path.display().to_string(),
            reason: Box::new(reason),
        })
    }
}

/// The pretrained model built into the binary: the LSTM-autoencoder with
/// masking, trained by `dance2gltf train --style all` on all four styles and
/// conditioned on the style (see docs/training.md).
static PRETRAINED: &[u8] = include_bytes!("../../assets/models/ae-mask-all.d2g");

/// The pretrained model built into the binary.
pub fn pretrained() -> Result<ModelFile, ModelError> {
    ModelFile::from_bytes(PRETRAINED)
}

/// The pretrained model that dances `style`.
pub fn embedded(style: Style) -> Result<ModelFile, ModelError> {
    let model = pretrained()?;
    if !model.header.dances(style) {
        return Err(ModelError::NoModel(style.name().into()));
    }
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use rand_distr::{Distribution, Uniform};

    use crate::model::Variant;

    /// A network of the configuration's shapes with random weights.
    fn random(config: &ModelConfig) -> Network {
        let mut rng = StdRng::seed_from_u64(7);
        let dist = Uniform::new(-1.0f32, 1.0).unwrap();
        let mut dense = |inputs: usize, outputs: usize, bias: bool| Dense {
            weight: (0..inputs * outputs)
                .map(|_| dist.sample(&mut rng))
                .collect(),
            bias: bias.then(|| (0..outputs).map(|_| dist.sample(&mut rng)).collect()),
            inputs,
            outputs,
        };
        let mut stage = |d_in: usize, hidden: usize, layers: usize, d_out: usize| LstmBlock {
            dense_in: dense(d_in + CONTROL_DIMS, hidden, true),
            lstm: (0..layers)
                .map(|_| Lstm {
                    input: dense(hidden + CONTROL_DIMS, 4 * hidden, true),
                    recurrent: dense(hidden, 4 * hidden, false),
                })
                .collect(),
            dense_out: dense(hidden, d_out, true),
        };
        let c = config;
        Network {
            encoder: Some(stage(ACOUSTIC_DIMS, c.code_hidden, 1, c.code)),
            decoder: Some(stage(c.code, c.code_hidden, 1, ACOUSTIC_DIMS)),
            predictor: stage(c.code, c.hidden, c.layers, MOTION_DIMS),
            masked: true,
            init_noise: c.init_noise,
        }
    }

    fn model() -> ModelFile {
        let config = ModelConfig {
            hidden: 6,
            code_hidden: 5,
            code: 3,
            layers: 2,
            ..ModelConfig::new(Variant::AeMask)
        };
        let stats = Stats {
            mean: vec![0.5; DIMS],
            std: vec![2.0; DIMS],
        };
        ModelFile {
            network: random(&config),
            header: Header {
                config,
                stats,
                styles: vec!["waltz".into()],
                steps: 3,
                seed: 9,
                weights: WeightsFormat::Safetensors,
            },
        }
    }

    #[test]
    fn a_model_comes_back_from_its_bytes() {
        let m = model();
        let back = ModelFile::from_bytes(&m.to_bytes().unwrap()).unwrap();
        assert_eq!(back.header, m.header);
        assert_eq!(back.network, m.network);
    }

    #[test]
    fn weights_of_another_shape_are_refused_by_name() {
        let m = model();
        let mut other = m.clone();
        other.header.config.hidden = 7;
        let mut bytes = other.to_bytes().unwrap();
        // The header says 7 hidden units; give it the 6-unit weights.
        let weights = to_safetensors(&m.network).unwrap();
        let start = bytes.len() - to_safetensors(&other.network).unwrap().len();
        bytes.truncate(start);
        bytes.extend_from_slice(&weights);
        let err = ModelFile::from_bytes(&bytes).unwrap_err().to_string();
        assert!(err.contains("predictor.dense_in.weight"), "{err}");
    }

    #[test]
    fn the_fingerprint_ignores_how_the_weights_are_stored() {
        let mut h = model().header;
        let f = h.fingerprint();
        h.weights = WeightsFormat::Burnpack;
        assert_eq!(h.fingerprint(), f);
        h.steps += 1;
        assert_ne!(h.fingerprint(), f);
    }

    #[test]
    fn a_damaged_file_s_error_names_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("model.d2g");
        let bytes = model().to_bytes().unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 100]).unwrap();
        let err = ModelFile::load(&path).unwrap_err().to_string();
        assert!(err.contains(&path.display().to_string()), "{err}");
        assert!(err.contains("weights"), "{err}");
        std::fs::write(&path, b"RIFF....WAVE").unwrap();
        let err = ModelFile::load(&path).unwrap_err().to_string();
        assert!(
            err.contains("model.d2g") && err.contains("D2GMODEL"),
            "{err}"
        );
    }
}
