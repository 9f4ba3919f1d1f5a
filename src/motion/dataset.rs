//! Loading the music-dance dataset: one folder per sequence, each with the
//! song (`audio.mp3`, or `audio.<ext>` for any format we decode),
//! `config.json` and `skeletons.json`.
//!
//! The paper's folders are named `DANCE_<S>_<N>`, the letter giving the
//! style. A folder `dance2gltf import-capture` made has any name and says its
//! style (and its beats per bar) in `config.json` (`docs/capture.md`).

use std::fs;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::style::Style;
use crate::skeleton::joint::POINTS;

/// Environment variable naming the dataset folder when no flag is given.
pub const DATA_ENV: &str = "DANCE2GLTF_DATA";
/// Dataset folder used when neither a flag nor [`DATA_ENV`] is given,
/// relative to the current directory.
pub const DEFAULT_DATA_DIR: &str = "../shared/dataset";
/// Beats a bar of a sequence's music may have (`config.json`'s
/// `beats_per_bar`).
pub const BEATS_PER_BAR: std::ops::RangeInclusive<usize> = 2..=12;
/// Frame rate of both the motion and the music frames.
pub const FPS: f64 = 25.0;

/// What can go wrong when reading the dataset.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The dataset folder does not exist.
    #[error(
        "dataset folder {0} not found (give it with --data DIR or the {DATA_ENV} environment variable)"
    )]
    DirMissing(PathBuf),
    /// A sequence's style is neither in its `config.json` nor in its name
    /// (`DANCE_<W|T|C|R>_<number>`).
    #[error(
        "{0:?} has no style: name it DANCE_<W|T|C|R>_<number> or give \"style\" in its config.json"
    )]
    BadName(String),
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file is not valid JSON or a field has the wrong type or shape.
    #[error("{path}: {}{message}", field_prefix(field))]
    Json {
        /// The file.
        path: PathBuf,
        /// Path of the field inside the file, like `skeletons[12][3]`
        /// (empty when the whole file is at fault, as for a missing field,
        /// which the message names).
        field: String,
        /// What the parser said.
        message: String,
    },
    /// A field parsed but its value makes no sense.
    #[error("{path}: field `{field}`: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field.
        field: String,
        /// What is wrong with it.
        message: String,
    },
}

fn field_prefix(field: &str) -> String {
    if field.is_empty() {
        String::new()
    } else {
        format!("field `{field}`: ")
    }
}

/// One dance of the dataset: the song, where the dance starts in it, and the
/// captured motion at 25 fps. Motion frame `i` belongs to music frame
/// `start_position + i` ([`Sequence::span`] is the other reading).
#[derive(Clone, Debug)]
pub struct Sequence {
    /// Folder name, like `DANCE_W_12`.
    pub name: String,
    /// Style: from `config.json`, else from the letter in the name.
    pub style: Style,
    /// Beats in a bar of its music: from `config.json`, else the style's
    /// [`Style::default_beats_per_bar`].
    pub beats_per_bar: usize,
    /// Music frame (25 fps) of the first motion frame.
    pub start_position: usize,
    /// Music frame where the dance's segment of the song ends.
    pub end_position: usize,
    /// The dancer's centre of mass in the room, per frame, in cm (+Y up).
    pub center: Vec<[f32; 3]>,
    /// The 23 points per frame relative to [`Sequence::center`], in cm.
    pub skeletons: Vec<[[f32; 3]; POINTS]>,
    /// The song.
    pub audio: PathBuf,
}

impl Sequence {
    /// Number of motion frames.
    pub fn frames(&self) -> usize {
        self.skeletons.len()
    }

    /// The motion's frames spread over `start_position` to `end_position`
    /// of the song ([`super::span`]).
    pub fn span(&self) -> super::span::Span {
        super::span::Span::new(self.start_position, self.end_position, self.frames())
    }

    /// The 23 points per frame in room coordinates: centre plus skeleton, cm.
    pub fn world_joints(&self) -> Vec<[[f32; 3]; POINTS]> {
        self.center
            .iter()
            .zip(&self.skeletons)
            .map(|(c, frame)| frame.map(|p| [c[0] + p[0], c[1] + p[1], c[2] + p[2]]))
            .collect()
    }

    /// Length of the dance in seconds.
    pub fn seconds(&self) -> f64 {
        self.frames() as f64 / FPS
    }
}

/// The dataset folder: the flag if given, else the [`DATA_ENV`] environment
/// variable if set and not empty, else [`DEFAULT_DATA_DIR`].
pub fn dataset_dir(flag: Option<&Path>) -> PathBuf {
    if let Some(dir) = flag {
        return dir.to_path_buf();
    }
    match std::env::var_os(DATA_ENV) {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => PathBuf::from(DEFAULT_DATA_DIR),
    }
}

/// Splits a sequence name `DANCE_<letter>_<number>` into style and number.
pub fn parse_name(name: &str) -> Option<(Style, u32)> {
    let rest = name.strip_prefix("DANCE_")?;
    let (letter, number) = rest.split_once('_')?;
    let mut chars = letter.chars();
    let style = Style::from_letter(chars.next()?)?;
    if chars.next().is_some() || number.is_empty() || !number.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some((style, number.parse().ok()?))
}

/// Names of the sequence folders in `dir`: those named `DANCE_<S>_<N>` and
/// any other folder with a `skeletons.json`, ordered by style (the
/// dataset's four first, see [`Style`]), then by number, then by name.
pub fn sequence_names(dir: &Path) -> Result<Vec<String>, DatasetError> {
    if !dir.is_dir() {
        return Err(DatasetError::DirMissing(dir.to_path_buf()));
    }
    let io = |source| DatasetError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut names = Vec::new();
    for entry in fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let Ok(name) = entry.file_name().into_string() else {
            continue;
        };
        let folder = entry.path();
        if !folder.is_dir() {
            continue;
        }
        let key = match parse_name(&name) {
            Some((style, number)) => (Some(style), number),
            // Another folder counts if it has a capture; an unreadable style
            // sorts last and is reported when the sequence is loaded.
            None if folder.join(SKELETONS).is_file() => {
                (read_config(&folder).ok().and_then(|c| c.style), 0)
            }
            None => continue,
        };
        names.push((key, name));
    }
    names.sort_by(|((sa, na), a), ((sb, nb), b)| {
        let style = |s: &Option<Style>| (s.is_none(), *s);
        (style(sa), na, a).cmp(&(style(sb), nb, b))
    });
    Ok(names.into_iter().map(|(_, name)| name).collect())
}

/// The motion's file in a sequence folder.
const SKELETONS: &str = "skeletons.json";
/// The settings' file in a sequence folder.
const CONFIG: &str = "config.json";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Config {
    start_position: usize,
    end_position: usize,
    /// The style, for a folder not named after it.
    #[serde(default)]
    style: Option<Style>,
    /// Beats in a bar of the song, when not the style's default.
    #[serde(default)]
    beats_per_bar: Option<usize>,
}

fn read_config(folder: &Path) -> Result<Config, DatasetError> {
    read_json(&folder.join(CONFIG))
}

/// The song of a sequence folder: `audio.<ext>` in any song format
/// ([`crate::audio::song_beside`]).
fn find_song(folder: &Path) -> Option<PathBuf> {
    crate::audio::song_beside(&folder.join("audio"))
}

#[derive(Deserialize)]
struct Skeletons {
    length: usize,
    center: Vec<[f32; 3]>,
    skeletons: Vec<[[f32; 3]; POINTS]>,
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, DatasetError> {
    let text = fs::read_to_string(path).map_err(|source| DatasetError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de).map_err(|err| {
        let field = match err.path().to_string() {
            root if root == "." => String::new(),
            field => field,
        };
        DatasetError::Json {
            path: path.to_path_buf(),
            field,
            message: err.into_inner().to_string(),
        }
    })
}

/// Loads the sequence `name` from the dataset folder `dir`, checking that the
/// files are there, that `length` matches the arrays and that every
/// coordinate is a finite number.
pub fn load_sequence(dir: &Path, name: &str) -> Result<Sequence, DatasetError> {
    if !dir.is_dir() {
        return Err(DatasetError::DirMissing(dir.to_path_buf()));
    }
    let folder = dir.join(name);
    let named = parse_name(name).map(|(style, _)| style);
    if named.is_none() && !folder.join(SKELETONS).is_file() {
        return Err(DatasetError::BadName(name.to_string()));
    }
    let Some(audio) = find_song(&folder) else {
        return Err(DatasetError::Io {
            path: folder.join("audio.mp3"),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "the song is missing"),
        });
    };

    let config_path = folder.join(CONFIG);
    let config = read_config(&folder)?;
    let style = config
        .style
        .or(named)
        .ok_or_else(|| DatasetError::BadName(name.to_string()))?;
    let beats_per_bar = config
        .beats_per_bar
        .unwrap_or(style.default_beats_per_bar());
    if !BEATS_PER_BAR.contains(&beats_per_bar) {
        return Err(DatasetError::Invalid {
            path: config_path,
            field: "beats_per_bar".into(),
            message: format!(
                "{beats_per_bar} is not {} to {}",
                BEATS_PER_BAR.start(),
                BEATS_PER_BAR.end()
            ),
        });
    }
    if config.end_position < config.start_position {
        return Err(DatasetError::Invalid {
            path: config_path,
            field: "end_position".into(),
            message: format!(
                "{} is before start_position {}",
                config.end_position, config.start_position
            ),
        });
    }

    let skel_path = folder.join(SKELETONS);
    let skel: Skeletons = read_json(&skel_path)?;
    let invalid = |field: String, message: String| DatasetError::Invalid {
        path: skel_path.clone(),
        field,
        message,
    };
    for (field, len) in [
        ("center", skel.center.len()),
        ("skeletons", skel.skeletons.len()),
    ] {
        if len != skel.length {
            return Err(invalid(
                field.into(),
                format!("has {len} frames but length is {}", skel.length),
            ));
        }
    }
    if let Some(i) = skel.center.iter().position(|p| !finite(p)) {
        return Err(invalid(
            format!("center[{i}]"),
            "not a finite number".into(),
        ));
    }
    for (i, frame) in skel.skeletons.iter().enumerate() {
        if let Some(j) = frame.iter().position(|p| !finite(p)) {
            return Err(invalid(
                format!("skeletons[{i}][{j}]"),
                "not a finite number".into(),
            ));
        }
    }

    Ok(Sequence {
        name: name.to_string(),
        style,
        beats_per_bar,
        start_position: config.start_position,
        end_position: config.end_position,
        center: skel.center,
        skeletons: skel.skeletons,
        audio,
    })
}

/// Loads every sequence of the dataset folder, in [`sequence_names`] order.
pub fn load_all(dir: &Path) -> Result<Vec<Sequence>, DatasetError> {
    sequence_names(dir)?
        .iter()
        .map(|name| load_sequence(dir, name))
        .collect()
}

fn finite(p: &[f32; 3]) -> bool {
    p.iter().all(|v| v.is_finite())
}
