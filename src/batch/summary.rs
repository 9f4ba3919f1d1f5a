//! What became of each song of a batch ([`Row`]) and the summary table of
//! them (CSV, the columns of [`COLUMNS`]).
//!
//! Numbers are rounded to hundredths (probability, tempos, duration, seconds
//! taken) and written as the shortest decimal that reads back as the same
//! number; an empty field is a value that does not apply (a skipped song's
//! tempo, a danced song's error).

use std::path::Path;

use serde::Serialize;

use crate::pipeline::Dance;

use super::{BatchError, Job};

/// The summary table's columns, in order.
pub const COLUMNS: [&str; 13] = [
    "path",
    "output",
    "status",
    "style",
    "style_probability",
    "tempo",
    "dance_tempo",
    "beats_per_bar",
    "metre_confidence",
    "duration",
    "frames",
    "seconds",
    "error",
];

/// What became of a song.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Danced and written.
    Done,
    /// Its output existed already, so it was left as it was.
    Skipped,
    /// It could not be danced or written; the row says why.
    Failed,
}

/// One song's line of the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The song file.
    pub path: String,
    /// Its dance's file.
    pub output: String,
    /// What became of it.
    pub status: Status,
    /// The style danced.
    pub style: Option<String>,
    /// How sure the classifier was of it, 0 to 1 (none where the style was
    /// asked for, or picked by the tempo and metre rules).
    pub style_probability: Option<f64>,
    /// The music's tempo by the beat tracker, BPM.
    pub tempo: Option<f64>,
    /// The tempo it was danced at, the one a dancer counts, BPM
    /// (`hearing::count`).
    pub dance_tempo: Option<f64>,
    /// Beats a bar heard in the music (none when too short to hear).
    pub beats_per_bar: Option<usize>,
    /// How sure that metre is, 0 to 1 (under 0.5: a guess).
    pub metre_confidence: Option<f64>,
    /// Seconds of music danced.
    pub duration: Option<f64>,
    /// Frames of the animation.
    pub frames: Option<usize>,
    /// Seconds the song took, from the start of its decoding to its written
    /// file (or its failure).
    pub seconds: Option<f64>,
    /// Why it failed.
    pub error: Option<String>,
}

impl Row {
    /// The row of a song danced and written in `seconds`.
    pub fn done(job: &Job, dance: &Dance, seconds: f64) -> Row {
        Row {
            style: Some(dance.style.name().to_string()),
            style_probability: dance
                .style_guesses
                .iter()
                .find(|g| g.style == dance.style)
                .map(|g| hundredths(g.probability)),
            tempo: Some(hundredths(dance.tempo)),
            dance_tempo: Some(hundredths(dance.dance_tempo)),
            beats_per_bar: dance.metre.map(|m| m.beats_per_bar()),
            metre_confidence: dance.metre.map(|m| hundredths(m.confidence)),
            duration: Some(hundredths(dance.duration)),
            frames: Some(dance.frames()),
            seconds: Some(hundredths(seconds)),
            ..Row::new(job, Status::Done)
        }
    }

    /// The row of a song whose output exists.
    pub fn skipped(job: &Job) -> Row {
        Row::new(job, Status::Skipped)
    }

    /// The row of a song that failed after `seconds`, with why.
    pub fn failed(job: &Job, error: String, seconds: f64) -> Row {
        Row {
            seconds: Some(hundredths(seconds)),
            error: Some(error),
            ..Row::new(job, Status::Failed)
        }
    }

    /// A row with the job's paths and nothing else known.
    fn new(job: &Job, status: Status) -> Row {
        Row {
            path: job.song.display().to_string(),
            output: job.out.display().to_string(),
            status,
            style: None,
            style_probability: None,
            tempo: None,
            dance_tempo: None,
            beats_per_bar: None,
            metre_confidence: None,
            duration: None,
            frames: None,
            seconds: None,
            error: None,
        }
    }
}

/// Rounds to hundredths.
pub(crate) fn hundredths(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// The summary table of `rows` as CSV: a header of [`COLUMNS`], then one
/// line per row.
pub fn to_csv(rows: &[Row]) -> Result<Vec<u8>, csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    if rows.is_empty() {
        writer.write_record(COLUMNS)?;
    }
    for row in rows {
        writer.serialize(row)?;
    }
    writer
        .into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))
}

/// Writes the summary table of `rows` to `path`, all or nothing.
pub fn write_csv(path: &Path, rows: &[Row]) -> Result<(), BatchError> {
    let err = |reason: String| BatchError::Summary {
        path: path.to_path_buf(),
        reason,
    };
    let bytes = to_csv(rows).map_err(|e| err(e.to_string()))?;
    crate::output::write_atomically(path, &bytes).map_err(|e| err(e.source.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_the_columns_and_empty_fields_for_what_does_not_apply() {
        let job = Job {
            song: "m/a, b.mp3".into(),
            out: "out/a, b.glb".into(),
            same_output_as: None,
        };
        let rows = [
            Row::skipped(&job),
            Row::failed(&job, "m/a, b.mp3: empty file".into(), 0.004),
        ];
        let text = String::from_utf8(to_csv(&rows).unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], COLUMNS.join(","));
        assert_eq!(
            lines[1],
            "\"m/a, b.mp3\",\"out/a, b.glb\",skipped,,,,,,,,,,"
        );
        assert_eq!(
            lines[2],
            "\"m/a, b.mp3\",\"out/a, b.glb\",failed,,,,,,,,,0.0,\"m/a, b.mp3: empty file\""
        );
        let empty = String::from_utf8(to_csv(&[]).unwrap()).unwrap();
        assert_eq!(empty.trim_end(), COLUMNS.join(","));
    }
}
