//! The unit library: every dance of the training split cut into bars at its
//! song's downbeats ([`crate::hearing::bars`]), each bar a [`Unit`] with
//! its motion, beats, feet and music. Each dance's centre height is
//! measured from its own floor ([`crate::measure::feet::floor`]), so that
//! units of different captures stand on the same floor.
//!
//! [`Library::build`] makes it from dataset sequences and the model whose
//! code `Z'` describes the units' music; the file format is
//! [`super::file`], and the library built from the shipped model is
//! embedded in the binary ([`Library::embedded`]).

use std::collections::BTreeMap;

use crate::features::{SongError, analyze_file};
use crate::hearing::bars::Bars;
use crate::hearing::count::tracked;
use crate::measure::feet::{floor, planted};
use crate::measure::timing::{Circular, events, phase};
use crate::model::ModelFile;
use crate::model::config::ACOUSTIC_DIMS;
use crate::model::dataset_song::DatasetSong;
use crate::model::infer::code;
use crate::model::song::SongInput;
use crate::motion::target::{POSE_DIMS, world_joints};
use crate::motion::{Sequence, Style};
use crate::skeleton::Joints;

use super::unit::Unit;

/// A dance the library's units come from.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Source {
    /// Sequence name, like `DANCE_W_12`.
    pub name: String,
    /// Its style.
    pub style: Style,
    /// Its song's tempo as the beat tracker found it (BPM).
    pub tempo: f64,
    /// The median beat of its bars (frames).
    pub beat_frames: f64,
    /// How its bar events ([`crate::measure::timing::events`]) lie in its
    /// bars (after [`Source::downbeat_shift`]): their mean phase and
    /// phase-locking value.
    pub lock: Circular,
    /// Beats by which its bars start after the downbeats found in its
    /// music: for the waltzes, the shift that puts the dancer's low point
    /// where the other waltzes have it (see [`Library::build`]).
    pub downbeat_shift: usize,
    /// Whether its units are in the library (see [`Library::build`]).
    pub kept: bool,
}

/// Why a library could not be built, read or used.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// A dataset song could not be decoded or analysed.
    #[error("song of {name}: {source}")]
    Song {
        /// The sequence.
        name: String,
        /// What went wrong.
        source: SongError,
    },
    /// A sequence's style is not one the model dances.
    #[error(
        "{name} is a {style} but the model does not dance {style}: train it on this data first"
    )]
    StyleNotInModel {
        /// The sequence.
        name: String,
        /// Its style.
        style: String,
    },
    /// The model has no autoencoder, so it gives no code for the music.
    #[error("the model ({0}) has no autoencoder to describe the music with")]
    NoCode(String),
    /// Nothing to cut into units.
    #[error("no units: {0}")]
    Empty(String),
    /// The library file cannot be read or written.
    #[error("unit library {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A library file that cannot be used, and why.
    #[error("unit library {path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// What is wrong with its contents.
        reason: Box<LibraryError>,
    },
    /// The bytes are not a unit library of this format.
    #[error("not a dance2gltf unit library: {0}")]
    Format(String),
    /// The library has no units of this style.
    #[error("the unit library has no {style} units (it has {has})")]
    NoStyle {
        /// The style asked for.
        style: String,
        /// The styles it has units of.
        has: String,
    },
    /// The library was built with another model than the one dancing.
    #[error(
        "the unit library was built with model {library:08x}, not the model dancing ({model:08x}): build one for this model with `dance2gltf build-library --model FILE` and dance with it (--library), or use --engine model"
    )]
    Model {
        /// The library's model fingerprint.
        library: u32,
        /// The dancing model's.
        model: u32,
    },
}

/// The smallest phase-locking value of a waltz's hip lows in its estimated
/// bars for its units to enter the library. A waltz rises and falls once a
/// bar; where its dance does not keep to the bars found in its music (the
/// beat tracker locked onto another tempo, say), cutting it there would make
/// units that start anywhere in the dancer's bar.
pub const WALTZ_LOCK_MIN: f64 = crate::measure::timing::KEEPS_TO_THE_BAR;

/// The target channel of the centre's height.
const HEIGHT: usize = POSE_DIMS + 2;

/// The unit library.
#[derive(Clone, Debug, PartialEq)]
pub struct Library {
    /// Fingerprint of the model whose code the units carry
    /// ([`crate::model::weights::Header::fingerprint`]).
    pub model: u32,
    /// Dimensions of the code per beat.
    pub code_dims: usize,
    /// The dances the units come from, indexed by [`Unit::source`].
    pub sources: Vec<Source>,
    /// The units, source by source in bar order.
    pub units: Vec<Unit>,
}

/// The library built into the binary: the training dances cut with the
/// shipped model's code, by `dance2gltf build-library` (see
/// docs/choreography.md).
static EMBEDDED: &[u8] = include_bytes!("../../assets/choreo/units.d2u");

impl Library {
    /// The library built into the binary (read once, then shared).
    pub fn embedded() -> Result<&'static Library, LibraryError> {
        static CACHE: std::sync::OnceLock<Library> = std::sync::OnceLock::new();
        if let Some(library) = CACHE.get() {
            return Ok(library);
        }
        let library = Library::from_bytes(EMBEDDED)?;
        Ok(CACHE.get_or_init(|| library))
    }

    /// Checks that the library's units carry the code of `model` (the one
    /// dancing), as the music term compares them with that model's code of
    /// the song.
    pub fn check_model(&self, model: &ModelFile) -> Result<(), LibraryError> {
        let fingerprint = model.header.fingerprint();
        if fingerprint != self.model || model.header.config.code != self.code_dims {
            return Err(LibraryError::Model {
                library: self.model,
                model: fingerprint,
            });
        }
        Ok(())
    }

    /// The error for a style without units here.
    pub fn no_style(&self, style: Style) -> LibraryError {
        let has: Vec<&str> = self.styles().iter().map(|s| s.name()).collect();
        LibraryError::NoStyle {
            style: style.name().into(),
            has: if has.is_empty() {
                "none".into()
            } else {
                has.join(", ")
            },
        }
    }

    /// The units of a style (indexes into [`Library::units`]).
    pub fn of_style(&self, style: Style) -> Vec<usize> {
        (0..self.units.len())
            .filter(|&i| self.units[i].style == style)
            .collect()
    }

    /// The styles with units, in [`Style`]'s order.
    pub fn styles(&self) -> Vec<Style> {
        let mut styles: Vec<Style> = self.units.iter().map(|u| u.style).collect();
        styles.sort();
        styles.dedup();
        styles
    }

    /// Beats in a bar of `style`'s units (the most common count, the
    /// style's default without units).
    pub fn beats_per_bar(&self, style: Style) -> usize {
        let mut counts = std::collections::BTreeMap::new();
        for u in self.units.iter().filter(|u| u.style == style) {
            *counts.entry(u.beats_per_bar()).or_insert(0usize) += 1;
        }
        counts
            .into_iter()
            .max_by_key(|&(beats, n)| (n, std::cmp::Reverse(beats)))
            .map_or(style.default_beats_per_bar(), |(beats, _)| beats)
    }

    /// The unit that follows unit `i` in its captured dance, if the library
    /// has it.
    pub fn successor(&self, i: usize) -> Option<usize> {
        let u = &self.units[i];
        let next = self.units.get(i + 1)?;
        (next.source == u.source && next.bar == u.bar + 1).then_some(i + 1)
    }

    /// Cuts `sequences` (the training split) into bar units, describing each
    /// bar's music with `model`'s code. A waltz enters only if its dance
    /// keeps to its estimated bars ([`WALTZ_LOCK_MIN`]), and its bars are
    /// moved by whole beats so that its hips sink at the point of the bar
    /// where the other waltzes' do; the 4/4 styles, whose dancers plant a
    /// foot on every beat, give no such check and all enter as cut.
    /// `progress` hears each sequence's name as it starts.
    pub fn build(
        sequences: &[Sequence],
        model: &ModelFile,
        progress: &mut dyn FnMut(&str),
    ) -> Result<Library, LibraryError> {
        if !model.header.config.variant.has_autoencoder() {
            return Err(LibraryError::NoCode(
                model.header.config.variant.name().into(),
            ));
        }
        let mut cuts = Vec::with_capacity(sequences.len());
        for seq in sequences {
            progress(&seq.name);
            cuts.push(Dance::prepare(seq, model)?);
        }
        // Where the waltzes' hips sink in the bar, over the dances that keep
        // to their bars; each waltz's downbeat is then moved by whole beats
        // to put its own dancer's low point there (the bars found in the
        // music can be a beat off, see `hearing::bars`).
        let waltz = Circular::of(
            cuts.iter()
                .filter(|c| c.style == Style::WALTZ && c.lock.r >= WALTZ_LOCK_MIN)
                .map(|c| c.lock.mean),
        );
        let mut sources = Vec::new();
        let mut units = Vec::new();
        for cut in &cuts {
            let kept = cut.style != Style::WALTZ || cut.lock.r >= WALTZ_LOCK_MIN;
            let shift = if cut.style == Style::WALTZ && waltz.n > 0 {
                nearest_shift(cut.lock.mean, waltz.mean, cut.grid.beats_per_bar)
            } else {
                0
            };
            if kept {
                units.extend(cut.units(sources.len(), shift, model.header.config.code));
            }
            let per_bar = cut.grid.beats_per_bar as f64;
            sources.push(Source {
                name: cut.name.clone(),
                style: cut.style,
                tempo: cut.tempo,
                beat_frames: cut.grid.beat_period(),
                lock: Circular {
                    mean: (cut.lock.mean - shift as f64 / per_bar).rem_euclid(1.0),
                    ..cut.lock
                },
                downbeat_shift: shift,
                kept,
            });
        }
        if units.is_empty() {
            return Err(LibraryError::Empty(format!(
                "{} sequences gave no whole bars",
                sequences.len()
            )));
        }
        Ok(Library {
            model: model.header.fingerprint(),
            code_dims: model.header.config.code,
            sources,
            units,
        })
    }

    /// How many units each style has.
    pub fn counts(&self) -> BTreeMap<Style, usize> {
        let mut counts = BTreeMap::new();
        for u in &self.units {
            *counts.entry(u.style).or_insert(0) += 1;
        }
        counts
    }
}

/// The beats (0 to `per_bar − 1`) by which to move a dance's downbeat so
/// that its bar events' mean phase `mean` comes nearest to `target`.
fn nearest_shift(mean: f64, target: f64, per_bar: usize) -> usize {
    let distance = |shift: usize| {
        let d = (mean - shift as f64 / per_bar as f64 - target).rem_euclid(1.0);
        d.min(1.0 - d)
    };
    (0..per_bar)
        .min_by(|&a, &b| distance(a).total_cmp(&distance(b)))
        .unwrap_or(0)
}

/// A training dance ready to cut: its song's bars and model input, the
/// autoencoder's code, and the dance's target frames and feet.
struct Dance {
    name: String,
    style: Style,
    tempo: f64,
    grid: Bars,
    input: SongInput,
    codes: Vec<f32>,
    /// The dance's target frames, the centre's height over its floor.
    targets: Vec<crate::motion::target::Target>,
    feet: Vec<super::unit::Feet>,
    /// Music frame of the dance's first frame.
    offset: f64,
    /// How its bar events lie in the bars found in its music.
    lock: Circular,
}

impl Dance {
    fn prepare(seq: &Sequence, model: &ModelFile) -> Result<Dance, LibraryError> {
        let (_, analysis) = analyze_file(&seq.audio).map_err(|e| LibraryError::Song {
            name: seq.name.clone(),
            source: e,
        })?;
        let grid = tracked(&analysis).bars(&analysis, seq.beats_per_bar);
        let slot = model
            .header
            .slot(seq.style)
            .ok_or_else(|| LibraryError::StyleNotInModel {
                name: seq.name.clone(),
                style: seq.style.name().into(),
            })?;
        let DatasetSong {
            input,
            room,
            mut targets,
            ..
        } = DatasetSong::of(seq, &analysis, slot);
        let codes = code(&model.network, &model.header, &input).unwrap_or_default();
        let poses = world_joints(&targets, room);
        let feet = planted(&poses);
        // Every dance on the same floor: the captures differ by up to 15 cm
        // in where their floor is (and in how high their centre sits above
        // it).
        let floor = floor(&poses) as f32;
        for t in &mut targets {
            t[HEIGHT] -= floor;
        }
        let offset = seq.start_position as f64;
        let lock = dance_lock(&grid, &poses, seq.style, offset);
        Ok(Dance {
            name: seq.name.clone(),
            style: seq.style,
            tempo: analysis.tempo,
            grid,
            input,
            codes,
            targets,
            feet,
            offset,
            lock,
        })
    }

    /// The dance's whole bars as units of source `source`, each bar
    /// starting `shift` beats after a downbeat of its song's grid.
    fn units(&self, source: usize, shift: usize, dims: usize) -> Vec<Unit> {
        let per_bar = self.grid.beats_per_bar;
        let frames = self.input.frames;
        let music_frame = |t: f64| (t.round().max(0.0) as usize).min(frames.saturating_sub(1));
        let beats = &self.grid.beats[shift.min(self.grid.beats.len())..];
        let mut units = Vec::new();
        for (i, bar) in beats.windows(per_bar + 1).step_by(per_bar).enumerate() {
            // The bar's frames of the dance: its downbeat to the next one.
            let first = bar[0].round() - self.offset;
            let last = bar[per_bar].round() - self.offset;
            if first < 0.0 || last >= self.targets.len() as f64 || last <= first {
                continue;
            }
            let (first, last) = (first as usize, last as usize);
            let mut music = Vec::with_capacity(per_bar * ACOUSTIC_DIMS);
            let mut beat_codes = Vec::with_capacity(per_bar * dims);
            for w in bar.windows(2) {
                let a = music_frame(w[0]);
                let b = music_frame(w[1]).max(a + 1).min(frames);
                let mut mean = [0.0f64; ACOUSTIC_DIMS];
                for t in a..b {
                    for (m, &v) in mean.iter_mut().zip(self.input.acoustic_row(t)) {
                        *m += f64::from(v);
                    }
                }
                let n = (b - a).max(1) as f64;
                music.extend(mean.iter().map(|m| (m / n) as f32));
                match self.codes.get(a * dims..(a + 1) * dims) {
                    Some(z) => beat_codes.extend_from_slice(z),
                    None => beat_codes.extend(std::iter::repeat_n(0.0, dims)),
                }
            }
            units.push(Unit {
                style: self.style,
                source,
                bar: i,
                frames: self.targets[first..=last].to_vec(),
                beats: bar
                    .iter()
                    .map(|&b| (b - self.offset - first as f64) as f32)
                    .collect(),
                feet: self.feet[first..=last].to_vec(),
                music,
                code: beat_codes,
            });
        }
        units
    }
}

/// How the dance's bar events lie in the bars of its song (music frames,
/// the dance starting at music frame `offset`).
fn dance_lock(grid: &Bars, poses: &[Joints], style: Style, offset: f64) -> Circular {
    let beats: Vec<f64> = grid.beats.iter().map(|b| b - offset).collect();
    Circular::of(
        events(poses, style)
            .into_iter()
            .filter_map(|t| phase(t as f64, &beats, grid.beats_per_bar)),
    )
}
