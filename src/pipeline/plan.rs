//! A dance's plan as a file: the choreography's bars ([`crate::choreo::plan`])
//! with what the dance heard in its song, so that the plan dances again
//! without listening to the music.
//!
//! `dance2gltf SONG --plan-out PLAN.json` writes it, and every `.glb` and
//! `.gltf` we write carries it in its animation's extras (`"plan"`), so a
//! file says how it was made. `--plan PLAN.json` (or the `.glb`) dances it:
//! when the song is the plan's (the same bytes, by their SHA-256) what the
//! plan heard stands; another file is heard again and must have the plan's
//! bars.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::choreo::plan::{Bar, mark_again};
use crate::features::Analysis;
use crate::hearing::bars::Bars;
use crate::hearing::count::Count;
use crate::hearing::metre::Metre;
use crate::hearing::{Choice, Guess};
use crate::motion::Style;

/// What a plan file says it is.
pub const FORMAT: &str = "dance2gltf plan";

/// The version of the plan's layout this build reads and writes.
pub const VERSION: u32 = 1;

/// The largest plan file read (a plan of an hour's song is under 2 MB).
const MAX_PLAN_BYTES: u64 = 64 << 20;

/// A dance's plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The song it was made for.
    pub song: SongMark,
    /// What the dance heard in it.
    pub heard: Heard,
    /// The style danced.
    pub style: Style,
    /// Beats a bar of the dance.
    pub beats_per_bar: usize,
    /// The bars, in order.
    pub bars: Vec<Bar>,
}

/// The song a plan was made for, and the part of it danced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SongMark {
    /// Its file name (no folder).
    pub file: String,
    /// The SHA-256 of the file's bytes, hex.
    pub sha256: String,
    /// Where in the song the dance starts (s).
    pub start: f64,
    /// Seconds danced, or none for the rest of the song.
    pub duration: Option<f64>,
    /// Frames of the danced music at [`crate::features::FPS`].
    pub frames: usize,
}

/// What a dance heard in its song.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Heard {
    /// Seconds of music danced.
    pub duration: f64,
    /// The beat tracker's tempo (BPM).
    pub tempo: f64,
    /// The tempo the dance keeps (BPM).
    pub dance_tempo: f64,
    /// Why the two differ, when they do.
    pub tempo_reason: Option<String>,
    /// The metre heard.
    pub metre: Option<Metre>,
    /// Beats the tracker found.
    pub beats: usize,
    /// The song's bars.
    pub bars: Bars,
    /// Why the style.
    pub style_reason: String,
    /// The classifier's guesses.
    pub style_guesses: Vec<Guess>,
    /// Whether the classifier was sure.
    pub style_sure: bool,
}

impl Heard {
    /// What a dance heard: the analysis, the beats counted, the bars at
    /// the dance's beats a bar and the style chosen.
    pub fn of(analysis: &Analysis, count: &Count, bars: Bars, choice: Choice) -> Heard {
        Heard {
            duration: analysis.duration,
            tempo: analysis.tempo,
            dance_tempo: count.tempo,
            tempo_reason: count.reason.clone(),
            metre: count.metre,
            beats: analysis.beats.len(),
            bars,
            style_reason: choice.reason,
            style_guesses: choice.guesses,
            style_sure: choice.sure,
        }
    }
}

/// Why a plan file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PlanFileError {
    /// The file could not be read.
    #[error("{}: cannot read the plan: {source}", .path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a plan.
    #[error("{}: not a dance plan: {why}", .path.display())]
    NotAPlan {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        why: String,
    },
}

impl Plan {
    /// The plan as the JSON file `--plan-out` writes: a field a line, the
    /// bars one a line (for editing by hand), what was heard last.
    pub fn to_json(&self) -> String {
        let bars: Vec<String> = self
            .bars
            .iter()
            .map(|b| format!("    {}", line(b)))
            .collect();
        format!(
            "{{\n  \"format\": {},\n  \"version\": {},\n  \"song\": {},\n  \"style\": {},\n  \"beats_per_bar\": {},\n  \"bars\": [\n{}\n  ],\n  \"heard\": {}\n}}\n",
            line(&self.format),
            line(&self.version),
            line(&self.song),
            line(&self.style),
            line(&self.beats_per_bar),
            bars.join(",\n"),
            line(&self.heard),
        )
    }

    /// The plan as a JSON value (what a glTF file's extras carry).
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or_default()
    }

    /// A plan from its JSON value, checked to be one this build reads.
    pub fn from_value(value: serde_json::Value) -> Result<Plan, String> {
        let format = value.get("format").and_then(|f| f.as_str());
        if format != Some(FORMAT) {
            return Err(format!("its \"format\" is not \"{FORMAT}\""));
        }
        let version = value.get("version").and_then(|v| v.as_u64());
        if version != Some(u64::from(VERSION)) {
            return Err(format!(
                "it is version {}, this build reads version {VERSION}",
                version.map_or_else(|| "(none)".into(), |v| v.to_string())
            ));
        }
        serde_path_to_error::deserialize(value).map_err(|e| {
            let at = e.path().to_string();
            // "bars[16].unit" names the bar from 1.
            let at = bar_of(&at).map_or(at.clone(), |n| format!("bar {n} ({at})"));
            format!("{at}: {}", e.inner())
        })
    }

    /// The plan with the bars `again` names (as [`parse_bars`] reads them),
    /// or all but those `keep` names, marked to be danced again; errors
    /// name the option as `names` (the front end's names for the two).
    pub fn again(
        mut self,
        again: Option<&str>,
        keep: Option<&str>,
        names: [&str; 2],
    ) -> Result<Plan, String> {
        let bars = self.bars.len();
        let chosen = |text: &str, option: &str| -> Result<Vec<usize>, String> {
            let numbers = parse_bars(text).map_err(|e| format!("{option} {text}: {e}"))?;
            match numbers.iter().find(|&&n| n > bars) {
                Some(n) => Err(format!(
                    "{option} {text}: bar {n} is past the plan, which has {bars} bars"
                )),
                None => Ok(numbers),
            }
        };
        let marked = match (again, keep) {
            (Some(_), Some(_)) => {
                return Err(format!("give {} or {}, not both", names[0], names[1]));
            }
            (Some(text), None) => chosen(text, names[0])?,
            (None, Some(text)) => {
                let kept = chosen(text, names[1])?;
                (1..=bars).filter(|n| !kept.contains(n)).collect()
            }
            (None, None) => Vec::new(),
        };
        mark_again(&mut self.bars, marked)
            .map_err(|n| format!("bar {n} is past the plan, which has {bars} bars"))?;
        Ok(self)
    }

    /// Reads a plan: a JSON file as `--plan-out` writes it, or the plan a
    /// `.glb` or `.gltf` we wrote carries.
    pub fn read(path: &Path) -> Result<Plan, PlanFileError> {
        let not = |why: String| PlanFileError::NotAPlan {
            path: path.to_path_buf(),
            why,
        };
        let read = |source| PlanFileError::Read {
            path: path.to_path_buf(),
            source,
        };
        let size = std::fs::metadata(path).map_err(read)?.len();
        if size > MAX_PLAN_BYTES {
            return Err(not(format!("it is {size} bytes, more than a plan holds")));
        }
        let bytes = std::fs::read(path).map_err(read)?;
        let value: serde_json::Value = if bytes.starts_with(b"glTF") || is_gltf(path) {
            let folder = path.parent().unwrap_or(Path::new("."));
            let doc = crate::character::container::parse(&bytes, folder)
                .map_err(|e| not(e.to_string()))?;
            carried(&doc.json).ok_or_else(|| {
                not("the glTF file carries no plan (a dance2gltf file's animation does)".into())
            })?
        } else {
            serde_json::from_slice(&bytes).map_err(|e| not(format!("malformed JSON: {e}")))?
        };
        Plan::from_value(value).map_err(not)
    }
}

/// One line of JSON of a part of the plan.
fn line<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

/// Whether `path` names a glTF JSON file.
fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf"))
}

/// The plan a glTF document's animation carries in its extras.
fn carried(json: &serde_json::Value) -> Option<serde_json::Value> {
    json.get("animations")?
        .as_array()?
        .iter()
        .find_map(|a| a.get("extras")?.get("plan").cloned())
}

/// The bar (from 1) a path like `bars[16].unit` points into.
fn bar_of(path: &str) -> Option<usize> {
    let rest = path.strip_prefix("bars[")?;
    let index: usize = rest[..rest.find(']')?].parse().ok()?;
    Some(index + 1)
}

/// The SHA-256 of a file's bytes, hex: what a plan knows its song by.
pub fn fingerprint(path: &Path) -> std::io::Result<String> {
    let mut file = std::fs::File::open(path)?;
    let mut hasher = Sha256::new();
    std::io::copy(&mut file, &mut hasher)?;
    Ok(hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// Parses bar numbers as `--again` takes them: `17-20`, `3`, `1-4,9-12`.
pub fn parse_bars(text: &str) -> Result<Vec<usize>, String> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim) {
        let number = |s: &str| {
            s.trim()
                .parse::<usize>()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| format!("{s:?} is not a bar number (bars count from 1)"))
        };
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (number(a)?, number(b)?);
                if b < a {
                    return Err(format!("{part:?}: the range runs backwards"));
                }
                out.extend(a..=b);
            }
            None => out.push(number(part)?),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_ranges_read_as_a_user_writes_them() {
        assert_eq!(parse_bars("17-20"), Ok(vec![17, 18, 19, 20]));
        assert_eq!(parse_bars("3, 5-6"), Ok(vec![3, 5, 6]));
        assert!(parse_bars("0").is_err());
        assert!(parse_bars("9-4").is_err());
        assert!(parse_bars("x").is_err());
        assert!(parse_bars("").is_err());
    }

    #[test]
    fn a_deserialization_error_names_the_bar() {
        assert_eq!(bar_of("bars[16].unit"), Some(17));
        assert_eq!(bar_of("song.file"), None);
    }
}
