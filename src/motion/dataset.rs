//! Loading the music-dance dataset: one folder per sequence, `DANCE_<S>_<N>`,
//! each with `audio.mp3`, `config.json` and `skeletons.json`.

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::joints::POINTS;

/// Environment variable naming the dataset folder when no flag is given.
pub const DATA_ENV: &str = "DANCE2GLTF_DATA";
/// Dataset folder used when neither a flag nor [`DATA_ENV`] is given,
/// relative to the current directory.
pub const DEFAULT_DATA_DIR: &str = "../shared/dataset";
/// Frame rate of both the motion and the music frames.
pub const FPS: f64 = 25.0;

/// The four dance styles of the dataset.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Style {
    /// Waltz, sequences `DANCE_W_*`.
    Waltz,
    /// Tango, sequences `DANCE_T_*`.
    Tango,
    /// Cha-cha, sequences `DANCE_C_*`.
    ChaCha,
    /// Rumba, sequences `DANCE_R_*`.
    Rumba,
}

impl Style {
    /// All styles, in a fixed order.
    pub const ALL: [Style; 4] = [Style::Waltz, Style::Tango, Style::ChaCha, Style::Rumba];

    /// The style's name: "waltz", "tango", "cha-cha" or "rumba".
    pub fn name(self) -> &'static str {
        match self {
            Style::Waltz => "waltz",
            Style::Tango => "tango",
            Style::ChaCha => "cha-cha",
            Style::Rumba => "rumba",
        }
    }

    /// The letter that stands for the style in sequence names (W, T, C, R).
    pub fn letter(self) -> char {
        match self {
            Style::Waltz => 'W',
            Style::Tango => 'T',
            Style::ChaCha => 'C',
            Style::Rumba => 'R',
        }
    }

    /// Beats in a bar of the style's music: 3 for the waltz, 4 for the
    /// others.
    pub fn beats_per_bar(self) -> usize {
        match self {
            Style::Waltz => 3,
            Style::Tango | Style::ChaCha | Style::Rumba => 4,
        }
    }

    /// The style with this name (as [`Style::name`] gives it, any case).
    pub fn from_name(name: &str) -> Option<Style> {
        Style::ALL
            .into_iter()
            .find(|s| s.name().eq_ignore_ascii_case(name))
    }

    /// The style with this letter (W, T, C or R, any case).
    pub fn from_letter(letter: char) -> Option<Style> {
        Style::ALL
            .into_iter()
            .find(|s| s.letter().eq_ignore_ascii_case(&letter))
    }
}

impl fmt::Display for Style {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What can go wrong when reading the dataset.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The dataset folder does not exist.
    #[error(
        "dataset folder {0} not found (give it with --data DIR or the {DATA_ENV} environment variable)"
    )]
    DirMissing(PathBuf),
    /// A sequence name does not follow `DANCE_<W|T|C|R>_<number>`.
    #[error("{0:?} is not a sequence name (expected DANCE_<W|T|C|R>_<number>)")]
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
/// `start_position + i`.
#[derive(Clone, Debug)]
pub struct Sequence {
    /// Folder name, like `DANCE_W_12`.
    pub name: String,
    /// Style, from the letter in the name.
    pub style: Style,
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

/// Names of the sequence folders in `dir`, ordered by style
/// ([`Style::ALL`]) and then by number.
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
        if let Some(key) = parse_name(&name)
            && entry.path().is_dir()
        {
            names.push((key, name));
        }
    }
    names.sort();
    Ok(names.into_iter().map(|(_, name)| name).collect())
}

#[derive(Deserialize)]
struct Config {
    start_position: usize,
    end_position: usize,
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
    let (style, _) = parse_name(name).ok_or_else(|| DatasetError::BadName(name.to_string()))?;
    if !dir.is_dir() {
        return Err(DatasetError::DirMissing(dir.to_path_buf()));
    }
    let folder = dir.join(name);
    let audio = folder.join("audio.mp3");
    if !audio.is_file() {
        return Err(DatasetError::Io {
            path: audio,
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "the song is missing"),
        });
    }

    let config_path = folder.join("config.json");
    let config: Config = read_json(&config_path)?;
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

    let skel_path = folder.join("skeletons.json");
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
