//! The dataset folder of one capture: the song copied byte for byte as
//! `audio.<ext>`, `config.json` (where the dance sits in the song, its
//! style and bar) and `skeletons.json` (centre of mass and the 23 points
//! relative to it, per 25 fps frame, in cm, +Y up), written all or nothing.

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Serialize;

use super::error::CaptureError;
use super::points;
use super::resample::FPS;
use crate::audio::MonoDecoder;
use crate::motion::Style;
use crate::skeleton::joint::POINTS;

/// How far, in 25 fps frames, a capture may run past its song's end and be
/// cut to it (the rounding of the offset and of the song's length).
pub const OVERRUN_FRAMES: usize = 1;

/// `config.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Config {
    /// Music frame (25 fps) of the first motion frame.
    pub start_position: usize,
    /// Music frame where the dance ends.
    pub end_position: usize,
    /// The dance's style.
    pub style: Style,
    /// Beats in a bar.
    pub beats_per_bar: u32,
}

/// `skeletons.json`.
#[derive(Serialize)]
struct Skeletons {
    length: usize,
    center: Vec<[f64; 3]>,
    skeletons: Vec<Vec<[f64; 3]>>,
}

/// The song beside a BVH: the same stem with a song extension
/// ([`crate::audio::song_beside`]).
pub fn find_song(bvh: &Path) -> Result<PathBuf, CaptureError> {
    crate::audio::song_beside(bvh).ok_or_else(|| CaptureError::NoSong {
        path: bvh.to_path_buf(),
        stem: bvh
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    })
}

/// The song's length in seconds, decoded to the end.
pub fn song_seconds(song: &Path) -> Result<f64, CaptureError> {
    let mut decoder = MonoDecoder::open(song)?;
    let rate = f64::from(decoder.sample_rate());
    let mut samples = 0usize;
    while let Some(chunk) = decoder.next_chunk()? {
        samples += chunk.len();
    }
    Ok(samples as f64 / rate)
}

/// `start_position` and `end_position` of a capture of `frames` frames
/// starting `offset` seconds into the song: S = round(offset · 25),
/// E = S + frames, cut to the song's length; a capture that runs past the
/// song by more than one frame is an error.
pub fn placement_in_song(
    bvh: &Path,
    song: &Path,
    offset: f64,
    frames: usize,
) -> Result<(usize, usize), CaptureError> {
    let seconds = song_seconds(song)?;
    let song_frames = (seconds * FPS).floor() as usize;
    let start = (offset * FPS).round() as usize;
    let end = start.saturating_add(frames);
    if end > song_frames.saturating_add(OVERRUN_FRAMES) {
        return Err(CaptureError::TooLong {
            path: bvh.to_path_buf(),
            frames,
            offset,
            song_frames,
            seconds,
        });
    }
    Ok((start, end.min(song_frames)))
}

/// A point to four decimals of a centimetre (a micrometre): the files stay
/// small and lose nothing a capture resolves.
fn round(v: DVec3) -> [f64; 3] {
    (v * 1e4).round().to_array().map(|c| c / 1e4)
}

/// A file's JSON, or the error of the file it was for.
fn to_json<T: Serialize>(path: &Path, value: &T) -> Result<Vec<u8>, CaptureError> {
    serde_json::to_vec(value).map_err(|e| {
        CaptureError::Output(crate::output::OutputError {
            path: path.to_path_buf(),
            source: std::io::Error::other(e),
        })
    })
}

/// Writes the folder `out` (replacing an existing one when `replace`).
pub fn write(
    out: &Path,
    song: &Path,
    config: &Config,
    frames: &[[DVec3; POINTS]],
    replace: bool,
) -> Result<(), CaptureError> {
    let centres: Vec<DVec3> = frames.iter().map(points::centre).collect();
    let skeletons = Skeletons {
        length: frames.len(),
        center: centres.iter().map(|&c| round(c)).collect(),
        skeletons: frames
            .iter()
            .zip(&centres)
            .map(|(f, &c)| f.iter().map(|&p| round(p - c)).collect())
            .collect(),
    };
    let config_json = to_json(&out.join("config.json"), config)?;
    let skeletons_json = to_json(&out.join("skeletons.json"), &skeletons)?;
    let audio = std::fs::read(song).map_err(|source| CaptureError::Io {
        path: song.to_path_buf(),
        source,
    })?;
    let ext = song
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let audio_name = format!("audio.{ext}");
    crate::output::write_folder_atomically(
        out,
        &[
            (audio_name.as_str(), &audio),
            ("config.json", &config_json),
            ("skeletons.json", &skeletons_json),
        ],
        replace,
    )?;
    Ok(())
}
