//! Training (cargo feature `train`): Adam at the paper's learning rate on
//! random windows of the training songs, with checkpoints, resume and a
//! validation report.
//!
//! A run is a function of its seed: the initial weights come from
//! `StdRng(seed)`, and the windows and initial LSTM states of step `k` from
//! `StdRng(seed, k)`, so a run resumed from a checkpoint at step `k` carries
//! on exactly as the uninterrupted run would.

use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::features::SongError;
use crate::motion::split::Part;
use crate::motion::stats::training_stats;
use crate::motion::target::{DIMS, Target};
use crate::motion::{DatasetError, Sequence, Stats, Style, load_all};

use super::config::{ACOUSTIC_DIMS, ConfigError, ModelConfig, STYLE_DIMS};
use super::dataset_song::DatasetSong;
use super::eval::{Report, validate};
use super::loss::{DynamicsTerm, MovementScale, losses};
use super::network::Window;
use super::song::SongInput;
use super::trainable::{Steps, Trainable};
use super::weights::{Header, ModelError, ModelFile, WeightsFormat};

/// Why a training could not run.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The configuration makes no network.
    #[error("model configuration: {0}")]
    Config(#[from] ConfigError),
    /// The dataset could not be read.
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    /// A dataset song could not be decoded or analysed.
    #[error(transparent)]
    Song(#[from] SongError),
    /// No training sequence of the chosen styles.
    #[error("no training sequence of the chosen styles in {}", .0.display())]
    NoTrainingSongs(PathBuf),
    /// More styles than a model's style one-hot has positions.
    #[error(
        "{} styles ({}) are more than a model holds ({STYLE_DIMS}): train one model per group of styles with --style",
        .0.len(), .0.join(", ")
    )]
    TooManyStyles(Vec<String>),
    /// Every training song is shorter than a window.
    #[error("no training song has a dance of at least {0} frames")]
    TooShort(usize),
    /// A model file could not be read or written.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A checkpoint is of another run, or a part of it is unreadable.
    #[error("checkpoint {}: {message}", path.display())]
    Checkpoint {
        /// The checkpoint folder or file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// The paper's learning rate.
pub const LEARNING_RATE: f64 = 1e-4;
/// The paper's batch size.
pub const BATCH: usize = 20;

/// One point of the loss curve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Steps done.
    pub step: usize,
    /// Mean total loss (Eq. 9) over the steps since the previous point.
    pub loss: f32,
    /// Mean motion loss (Eq. 8) over the same steps.
    pub pred: f32,
    /// Mean reconstruction loss (Eq. 7), autoencoder variants only.
    pub extr: Option<f32>,
    /// Mean dynamics term (unweighted), when the run trains on it.
    #[serde(default)]
    pub dynamics: Option<f32>,
    /// Validation metric (Eq. 10 per frame, cm) at this step, when measured.
    pub validation_cm: Option<f64>,
}

/// The losses of one training step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLosses {
    /// Eq. 9.
    pub total: f32,
    /// Eq. 8.
    pub pred: f32,
    /// Eq. 7, autoencoder variants only.
    pub extr: Option<f32>,
    /// The dynamics term (unweighted), when the run trains on it.
    pub dynamics: Option<f32>,
}

/// A network being trained, with its optimiser and data.
pub struct Trainer {
    network: Trainable,
    optim: ModuleOptimizer,
    header: Header,
    songs: Vec<DatasetSong>,
    /// Normalised targets of each training song.
    targets: Vec<Vec<Target>>,
    /// The dynamics term, when the configuration weighs it.
    dynamics: Option<DynamicsTerm>,
    device: Device,
}

impl Trainer {
    /// A fresh trainer: weights from `seed`, motion normalised with `stats`.
    /// Songs shorter than a window are left out; at least one must remain.
    pub fn new(
        config: ModelConfig,
        stats: Stats,
        styles: &[Style],
        songs: Vec<DatasetSong>,
        seed: u64,
    ) -> Result<Trainer, TrainError> {
        config.check()?;
        let device = super::device().autodiff();
        let network = Trainable::new(&config, &mut StdRng::seed_from_u64(seed), &device);
        let header = Header {
            config,
            stats,
            styles: styles.iter().map(|s| s.name().to_string()).collect(),
            steps: 0,
            seed,
            weights: WeightsFormat::Safetensors,
        };
        Trainer::with_network(network, optimiser(), header, songs, device)
    }

    fn with_network(
        network: Trainable,
        optim: ModuleOptimizer,
        header: Header,
        songs: Vec<DatasetSong>,
        device: Device,
    ) -> Result<Trainer, TrainError> {
        let window = header.config.window;
        let songs: Vec<DatasetSong> = songs
            .into_iter()
            .filter(|s| s.targets.len() >= window)
            .collect();
        if songs.is_empty() {
            return Err(TrainError::TooShort(window));
        }
        let targets: Vec<Vec<Target>> = songs
            .iter()
            .map(|s| {
                s.targets
                    .iter()
                    .map(|t| {
                        let mut t = *t;
                        header.stats.normalise(&mut t);
                        t
                    })
                    .collect()
            })
            .collect();
        let dynamics = (header.config.dynamics > 0.0).then(|| {
            let (change, accel) = movement_scale(&targets);
            let tensor = |v: [f32; DIMS]| {
                Tensor::<3>::from_data(TensorData::new(v.to_vec(), [1, 1, DIMS]), &device)
            };
            DynamicsTerm {
                weight: header.config.dynamics,
                scale: MovementScale {
                    change: tensor(change),
                    accel: tensor(accel),
                },
            }
        });
        Ok(Trainer {
            network,
            optim,
            header,
            songs,
            targets,
            dynamics,
            device,
        })
    }

    /// Steps done so far.
    pub fn steps(&self) -> usize {
        self.header.steps
    }

    /// The header the model file will carry.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// One Adam step on a batch of random windows; gives the batch's losses
    /// before the update.
    pub fn step(&mut self) -> StepLosses {
        let window = self.header.config.window;
        let mut rng = step_rng(self.header.seed, self.header.steps);
        let picks = self.pick_windows(&mut rng);
        let inputs: Vec<(&SongInput, usize)> = picks
            .iter()
            .map(|&(song, k)| (&self.songs[song].input, self.songs[song].start + k))
            .collect();
        let steps = Steps::of(&Window::gather(&inputs, window), &self.device);
        let mut motion = Vec::with_capacity(BATCH * window * DIMS);
        let mut acoustic = Vec::with_capacity(BATCH * window * ACOUSTIC_DIMS);
        for &(song, k) in &picks {
            for t in 0..window {
                motion.extend_from_slice(&self.targets[song][k + t]);
                acoustic.extend_from_slice(
                    self.songs[song]
                        .input
                        .acoustic_row(self.songs[song].start + k + t),
                );
            }
        }
        let batch = picks.len();
        let motion =
            Tensor::<3>::from_data(TensorData::new(motion, [batch, window, DIMS]), &self.device);
        let acoustic = Tensor::<3>::from_data(
            TensorData::new(acoustic, [batch, window, ACOUSTIC_DIMS]),
            &self.device,
        );
        let output = self.network.forward(&steps, Some(&mut rng));
        let l = losses(output, motion, acoustic, self.dynamics.as_ref());
        let scalar = |t: &Tensor<1>| t.clone().into_scalar::<f32>();
        let result = StepLosses {
            total: scalar(&l.total),
            pred: scalar(&l.pred),
            extr: l.extr.as_ref().map(scalar),
            dynamics: l.dynamics.as_ref().map(scalar),
        };
        let grads = GradientsParams::from_grads(l.total.backward(), &self.network);
        self.network = self.optim.step(LEARNING_RATE, self.network.clone(), grads);
        self.header.steps += 1;
        result
    }

    /// `BATCH` windows `(song, first motion frame)`: uniform over all
    /// window positions of all songs, or, when the configuration balances
    /// the styles, first a style with a chance in proportion to the square
    /// root of its window positions, then a position of that style.
    fn pick_windows(&self, rng: &mut StdRng) -> Vec<(usize, usize)> {
        let window = self.header.config.window;
        let counts: Vec<usize> = self.targets.iter().map(|t| t.len() - window + 1).collect();
        let mut styles: Vec<Style> = self.songs.iter().map(|s| s.style).collect();
        styles.sort_by_key(|s| s.name());
        styles.dedup();
        let of_style = |style: Style| -> usize {
            (0..counts.len())
                .filter(|&i| self.songs[i].style == style)
                .map(|i| counts[i])
                .sum()
        };
        let mass: Vec<f64> = styles
            .iter()
            .map(|&style| (of_style(style) as f64).sqrt())
            .collect();
        let total_mass: f64 = mass.iter().sum();
        (0..BATCH)
            .map(|_| {
                let style = self.header.config.balance_styles.then(|| {
                    let mut x = rng.random::<f64>() * total_mass;
                    let mut pick = 0;
                    while pick + 1 < styles.len() && x >= mass[pick] {
                        x -= mass[pick];
                        pick += 1;
                    }
                    styles[pick]
                });
                let drawn = |song: usize| style.is_none_or(|s| self.songs[song].style == s);
                let total: usize = (0..counts.len())
                    .filter(|&i| drawn(i))
                    .map(|i| counts[i])
                    .sum();
                let mut at = rng.random_range(0..total);
                let mut song = 0;
                while !drawn(song) || at >= counts[song] {
                    if drawn(song) {
                        at -= counts[song];
                    }
                    song += 1;
                }
                (song, at)
            })
            .collect()
    }

    /// The trained model as it stands.
    pub fn model(&self) -> ModelFile {
        ModelFile {
            header: self.header.clone(),
            network: self.network.to_network(),
        }
    }

    /// Validation report of the network as it stands (seed 0).
    pub fn validate(&self, songs: &[DatasetSong]) -> Report {
        validate(&self.network.to_network(), &self.header, songs, 0)
    }

    /// Writes a checkpoint (model, optimiser state, loss curve) to `dir`.
    pub fn save_checkpoint(&self, dir: &Path, curve: &[CurvePoint]) -> Result<(), TrainError> {
        std::fs::create_dir_all(dir).map_err(|source| TrainError::Write {
            path: dir.to_path_buf(),
            source,
        })?;
        self.model().save(&dir.join("model.d2g"))?;
        self.optim
            .save(dir.join("optim.bpk"))
            .map_err(|e| TrainError::Checkpoint {
                path: dir.join("optim.bpk"),
                message: format!("saving the optimiser state: {e}"),
            })?;
        let curve_path = dir.join("curve.json");
        let json = serde_json::to_string(curve).map_err(|e| TrainError::Checkpoint {
            path: curve_path.clone(),
            message: e.to_string(),
        })?;
        std::fs::write(&curve_path, json).map_err(|source| TrainError::Write {
            path: curve_path,
            source,
        })
    }

    /// A trainer resumed from a checkpoint of [`Trainer::save_checkpoint`],
    /// with its loss curve.
    pub fn resume(
        dir: &Path,
        songs: Vec<DatasetSong>,
    ) -> Result<(Trainer, Vec<CurvePoint>), TrainError> {
        let device = super::device().autodiff();
        let model = ModelFile::load(&dir.join("model.d2g"))?;
        let optim =
            optimiser()
                .load(dir.join("optim.bpk"))
                .map_err(|e| TrainError::Checkpoint {
                    path: dir.to_path_buf(),
                    message: format!("optimiser state: {e}"),
                })?;
        let curve_path = dir.join("curve.json");
        let checkpoint = |message: String| TrainError::Checkpoint {
            path: curve_path.clone(),
            message,
        };
        let text = std::fs::read_to_string(&curve_path).map_err(|e| checkpoint(e.to_string()))?;
        let curve: Vec<CurvePoint> =
            serde_json::from_str(&text).map_err(|e| checkpoint(format!("loss curve: {e}")))?;
        let network = Trainable::from_network(&model.network, &device);
        let trainer = Trainer::with_network(network, optim, model.header, songs, device)?;
        Ok((trainer, curve))
    }
}

/// The mean absolute frame-to-frame change and the root mean square of the
/// second difference of each channel over all songs (each at least 1e-3, so
/// that a channel that never moves cannot blow up the dynamics term).
fn movement_scale(songs: &[Vec<Target>]) -> ([f32; DIMS], [f32; DIMS]) {
    let mut change = [0.0f64; DIMS];
    let mut accel = [0.0f64; DIMS];
    let (mut changes, mut accels) = (0usize, 0usize);
    for song in songs {
        for pair in song.windows(2) {
            for (d, sum) in change.iter_mut().enumerate() {
                *sum += f64::from(pair[1][d] - pair[0][d]).abs();
            }
            changes += 1;
        }
        for three in song.windows(3) {
            for (d, sum) in accel.iter_mut().enumerate() {
                *sum += f64::from(three[2][d] - 2.0 * three[1][d] + three[0][d]).powi(2);
            }
            accels += 1;
        }
    }
    let floor = |v: f64| (v as f32).max(1e-3);
    (
        change.map(|s| floor(s / changes.max(1) as f64)),
        accel.map(|s| floor((s / accels.max(1) as f64).sqrt())),
    )
}

/// Adam as in the paper (learning rate 1e-4 applied per step), with
/// PyTorch's epsilon.
fn optimiser() -> ModuleOptimizer {
    AdamConfig::new().with_epsilon(1e-8).init()
}

/// The random generator of step `step` of the run seeded `seed`.
fn step_rng(seed: u64, step: usize) -> StdRng {
    let mut mix = StdRng::seed_from_u64(seed ^ 0x5EED_0000_0000_0000);
    let base: u64 = mix.random();
    StdRng::seed_from_u64(base.wrapping_add((step as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)))
}

/// What `dance2gltf train` was asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// Dataset folder.
    pub data: PathBuf,
    /// Styles to train on; empty for every style the data has (more than
    /// one makes a style-conditioned model).
    pub styles: Vec<Style>,
    /// Sizes and variant.
    pub config: ModelConfig,
    /// Steps to reach (counting those of a resumed checkpoint).
    pub steps: usize,
    /// Seed of the run.
    pub seed: u64,
    /// Where the model file goes.
    pub out: PathBuf,
    /// Checkpoint folder.
    pub checkpoint: PathBuf,
    /// Steps between checkpoints.
    pub checkpoint_every: usize,
    /// Steps between validation measurements.
    pub validate_every: usize,
    /// Carry on from the checkpoint if there is one.
    pub resume: bool,
    /// Where to write the loss curve as CSV, if anywhere.
    pub curve: Option<PathBuf>,
}

/// Where a run stands, after each step.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Steps done.
    pub step: usize,
    /// Steps the run goes to.
    pub steps: usize,
    /// The step this invocation started from (a resumed run's checkpoint).
    pub first_step: usize,
    /// The step's losses.
    pub losses: StepLosses,
    /// The latest validation metric (Eq. 10 per frame, cm), if measured.
    pub validation_cm: Option<f64>,
    /// Whether a checkpoint was just written.
    pub checkpoint: bool,
    /// Seconds of training steps so far in this invocation.
    pub seconds: f64,
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct Summary {
    /// The styles trained, the model's style list.
    pub styles: Vec<Style>,
    /// Steps done in total.
    pub steps: usize,
    /// Wall time of this invocation (s), data preparation included.
    pub seconds: f64,
    /// Steps done by this invocation.
    pub steps_run: usize,
    /// Wall time of the training steps of this invocation (s).
    pub train_seconds: f64,
    /// The loss curve.
    pub curve: Vec<CurvePoint>,
    /// Final validation report (empty without validation songs).
    pub report: Report,
}

/// The songs a training reads: its styles, then its training and
/// validation songs, with the training statistics.
pub struct TrainingData {
    /// The styles, in [`Style`]'s order: the model's style list.
    pub styles: Vec<Style>,
    /// The training split's songs.
    pub train: Vec<DatasetSong>,
    /// The validation split's songs.
    pub valid: Vec<DatasetSong>,
    /// The motion statistics of the training split.
    pub stats: Stats,
}

/// The dataset's sequences of the given styles (empty: every style it has),
/// prepared and split into training and validation songs, with the training
/// statistics.
pub fn prepare_data(data: &Path, styles: &[Style]) -> Result<TrainingData, TrainError> {
    let sequences: Vec<Sequence> = load_all(data)?
        .into_iter()
        .filter(|s| styles.is_empty() || styles.contains(&s.style))
        .collect();
    if !sequences.iter().any(|s| Part::of(&s.name) == Part::Train) {
        return Err(TrainError::NoTrainingSongs(data.to_path_buf()));
    }
    let mut styles: Vec<Style> = sequences.iter().map(|s| s.style).collect();
    styles.sort();
    styles.dedup();
    if styles.len() > STYLE_DIMS {
        return Err(TrainError::TooManyStyles(
            styles.iter().map(|s| s.name().to_string()).collect(),
        ));
    }
    let stats = training_stats(&sequences);
    let mut train = Vec::new();
    let mut valid = Vec::new();
    for seq in &sequences {
        let slot = styles.iter().position(|&s| s == seq.style).unwrap_or(0);
        let song = DatasetSong::prepare(seq, slot)?;
        match Part::of(&seq.name) {
            Part::Train => train.push(song),
            Part::Validation => valid.push(song),
        }
    }
    Ok(TrainingData {
        styles,
        train,
        valid,
        stats,
    })
}

/// Runs a training as `dance2gltf train` does: prepares the data, trains
/// (or resumes) to `options.steps`, checkpoints, writes the model and
/// validates it. `progress` hears every step.
pub fn run(options: &Options, progress: &mut dyn FnMut(&Progress)) -> Result<Summary, TrainError> {
    let started = Instant::now();
    let TrainingData {
        styles,
        train: train_songs,
        valid: valid_songs,
        stats,
    } = prepare_data(&options.data, &options.styles)?;
    let resumable = options.resume && options.checkpoint.join("model.d2g").exists();
    let (mut trainer, mut curve) = if resumable {
        let (trainer, curve) = Trainer::resume(&options.checkpoint, train_songs)?;
        let names: Vec<String> = styles.iter().map(|s| s.name().to_string()).collect();
        if trainer.header().config != options.config
            || trainer.header().seed != options.seed
            || trainer.header().styles != names
        {
            return Err(TrainError::Checkpoint {
                path: options.checkpoint.clone(),
                message: "of another configuration, seed or style list; remove it or train without --resume"
                    .into(),
            });
        }
        (trainer, curve)
    } else {
        let trainer = Trainer::new(
            options.config.clone(),
            stats,
            &styles,
            train_songs,
            options.seed,
        )?;
        (trainer, Vec::new())
    };
    let first_step = trainer.steps();
    let train_started = Instant::now();
    let mut sums = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0usize);
    let mut last_validation = curve.iter().rev().find_map(|p| p.validation_cm);
    while trainer.steps() < options.steps {
        let l = trainer.step();
        sums.0 += f64::from(l.total);
        sums.1 += f64::from(l.pred);
        sums.2 += f64::from(l.extr.unwrap_or(0.0));
        sums.3 += f64::from(l.dynamics.unwrap_or(0.0));
        sums.4 += 1;
        let step = trainer.steps();
        let validating = !valid_songs.is_empty()
            && (step % options.validate_every.max(1) == 0 || step == options.steps);
        if validating {
            last_validation = Some(trainer.validate(&valid_songs).metric_cm());
        }
        if step % 10 == 0 || validating || step == options.steps {
            let n = sums.4.max(1) as f64;
            curve.push(CurvePoint {
                step,
                loss: (sums.0 / n) as f32,
                pred: (sums.1 / n) as f32,
                extr: l.extr.map(|_| (sums.2 / n) as f32),
                dynamics: l.dynamics.map(|_| (sums.3 / n) as f32),
                validation_cm: if validating { last_validation } else { None },
            });
            sums = (0.0, 0.0, 0.0, 0.0, 0);
        }
        let checkpoint = step % options.checkpoint_every.max(1) == 0 || step == options.steps;
        if checkpoint {
            trainer.save_checkpoint(&options.checkpoint, &curve)?;
        }
        progress(&Progress {
            step,
            steps: options.steps,
            first_step,
            losses: l,
            validation_cm: last_validation,
            checkpoint,
            seconds: train_started.elapsed().as_secs_f64(),
        });
    }
    let train_seconds = train_started.elapsed().as_secs_f64();
    trainer.model().save(&options.out)?;
    if let Some(path) = &options.curve {
        write_curve(path, &curve)?;
    }
    let report = trainer.validate(&valid_songs);
    Ok(Summary {
        styles,
        steps: trainer.steps(),
        seconds: started.elapsed().as_secs_f64(),
        steps_run: trainer.steps() - first_step,
        train_seconds,
        curve,
        report,
    })
}

/// Writes the loss curve as CSV: step, loss, pred, extr, dynamics,
/// validation_cm.
pub fn write_curve(path: &Path, curve: &[CurvePoint]) -> Result<(), TrainError> {
    let mut text = String::from("step,loss,pred,extr,dynamics,validation_cm\n");
    for p in curve {
        let opt = |v: Option<String>| v.unwrap_or_default();
        text.push_str(&format!(
            "{},{},{},{},{},{}\n",
            p.step,
            p.loss,
            p.pred,
            opt(p.extr.map(|v| v.to_string())),
            opt(p.dynamics.map(|v| v.to_string())),
            opt(p.validation_cm.map(|v| format!("{v:.3}")))
        ));
    }
    crate::output::write_atomically(path, text.as_bytes()).map_err(|e| TrainError::Write {
        path: path.to_path_buf(),
        source: e.source,
    })
}
