//! Importing motion capture: a folder of BVH files, each with its song
//! beside it and an optional sidecar, into the dataset's layout the trainer
//! reads (one folder per capture with `audio.<ext>`, `config.json` and
//! `skeletons.json`).
//!
//! - [`bvh`]: the BVH parser;
//! - [`skeleton`]: forward kinematics and bone tails;
//! - [`names`]: which joint is which of our bones (Mixamo, CMU, Rigify,
//!   dance2gltf presets);
//! - [`units`]: the file's unit and up axis, and the change to the
//!   dataset's axes;
//! - [`points`]: the dataset's 23 points and the centre of mass from the
//!   bones;
//! - [`resample`]: to 25 fps;
//! - [`sidecar`]: the `<stem>.json` beside a capture;
//! - [`error`]: what can go wrong;
//! - [`dataset`]: the output folder of one capture.

pub mod bvh;
pub mod dataset;
pub mod error;
pub mod names;
pub mod points;
pub mod resample;
pub mod sidecar;
pub mod skeleton;
pub mod units;

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use crate::motion::Style;

pub use error::{BvhError, BvhErrorKind, CaptureError};

use crate::skeleton::Bone;
use crate::skeleton::Preset;
use units::{LengthUnit, Mismatch, Up};

/// What the caller chooses for every capture of a folder.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The style of captures whose sidecar gives none.
    pub style: Option<Style>,
    /// Import captures whose output folder exists again, replacing it.
    pub force: bool,
}

/// A capture that was imported.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The output folder.
    pub out: PathBuf,
    /// Frames of the capture.
    pub source_frames: usize,
    /// The capture's frame rate.
    pub source_fps: f64,
    /// Frames written at 25 fps.
    pub frames: usize,
    /// The file's unit.
    pub unit: LengthUnit,
    /// The file's up axis.
    pub up: Up,
    /// The dancer's height in the rest pose, metres.
    pub height_m: f64,
    /// The naming scheme of the bones.
    pub preset: Preset,
    /// The style written.
    pub style: Style,
    /// `start_position` written.
    pub start: usize,
    /// `end_position` written.
    pub end: usize,
}

/// How one capture of a folder went.
#[derive(Debug)]
pub enum Outcome {
    /// Imported.
    Imported(Imported),
    /// Left alone: its output folder exists (and no `force`).
    Skipped(PathBuf),
    /// Not imported; nothing was written for it.
    Failed(CaptureError),
}

/// One capture's report.
#[derive(Debug)]
pub struct Report {
    /// The BVH file.
    pub bvh: PathBuf,
    /// What happened.
    pub outcome: Outcome,
}

/// The output folder name of a BVH: its stem with every character other
/// than ASCII letters, digits, `_` and `-` replaced by `_`.
pub fn folder_name(bvh: &Path) -> String {
    let stem = bvh
        .file_stem()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let name: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if name.is_empty() {
        "capture".into()
    } else {
        name
    }
}

/// The BVH files of a folder (not its subfolders), by name.
pub fn find_captures(dir: &Path) -> Result<Vec<PathBuf>, CaptureError> {
    let folder = |message: &str| CaptureError::Folder {
        path: dir.to_path_buf(),
        message: message.into(),
    };
    if !dir.is_dir() {
        return Err(folder("no such folder"));
    }
    let entries = std::fs::read_dir(dir).map_err(|source| CaptureError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
        })
        .collect();
    if found.is_empty() {
        return Err(folder("no BVH files (*.bvh) in the folder"));
    }
    found.sort();
    Ok(found)
}

/// Imports every BVH of `dir` into `out` (created if missing), calling
/// `progress` with each capture's report as it is done. A failing capture
/// is reported and the others go on; only a missing or empty `dir` or an
/// output folder that cannot be made is an error of the whole.
pub fn import_folder(
    dir: &Path,
    out: &Path,
    options: &Options,
    progress: &mut dyn FnMut(&Report),
) -> Result<Vec<Report>, CaptureError> {
    let captures = find_captures(dir)?;
    std::fs::create_dir_all(out).map_err(|source| CaptureError::OutputFolder {
        path: out.to_path_buf(),
        source,
    })?;
    let mut names = HashSet::new();
    let mut reports = Vec::with_capacity(captures.len());
    for bvh in captures {
        let name = folder_name(&bvh);
        let outcome = if !names.insert(name.clone()) {
            Outcome::Failed(CaptureError::Folder {
                path: bvh.clone(),
                message: format!("another capture of the folder also makes {name}"),
            })
        } else {
            import_file(&bvh, &out.join(&name), options)
        };
        let report = Report { bvh, outcome };
        progress(&report);
        reports.push(report);
    }
    Ok(reports)
}

/// Imports one BVH into the dataset folder `out` (all or nothing).
pub fn import_file(bvh_path: &Path, out: &Path, options: &Options) -> Outcome {
    if out.exists() && !options.force {
        return Outcome::Skipped(out.to_path_buf());
    }
    match convert(bvh_path, out, options) {
        Ok(imported) => Outcome::Imported(imported),
        Err(e) => Outcome::Failed(e),
    }
}

fn convert(path: &Path, out: &Path, options: &Options) -> Result<Imported, CaptureError> {
    let bytes = std::fs::read(path).map_err(|source| CaptureError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let bvh = bvh::parse(path, &text)?;
    let mapping = names::map(&bvh).map_err(|bone| CaptureError::UnknownSkeleton {
        path: path.to_path_buf(),
        bone,
    })?;
    let tail = |bone: Bone| {
        let j = mapping.joint(bone);
        skeleton::tail(&bvh, j).ok_or_else(|| bvh.joints[j].name.clone())
    };
    let no_tail = |bone: String| CaptureError::NoTail {
        path: path.to_path_buf(),
        bone,
    };

    // Units and axes from the rest pose.
    let rest = skeleton::pose(&bvh, None);
    let head_top = tail(Bone::Head)
        .map_err(no_tail)?
        .position(mapping.joint(Bone::Head), &rest);
    let mut feet = Vec::new();
    for (foot, toe) in [
        (Bone::LeftFoot, Bone::LeftToeBase),
        (Bone::RightFoot, Bone::RightToeBase),
    ] {
        feet.push(rest[mapping.joint(foot)].position);
        feet.push(
            tail(toe)
                .map_err(no_tail)?
                .position(mapping.joint(toe), &rest),
        );
    }
    let extra: &[LengthUnit] = if mapping.preset == Preset::Cmu {
        &[LengthUnit::Cmu]
    } else {
        &[]
    };
    let conv = units::detect(head_top, &feet, extra).map_err(|m| match m {
        Mismatch::Up(direction) => CaptureError::UpAxis {
            path: path.to_path_buf(),
            direction,
        },
        Mismatch::Height(height) => CaptureError::Height {
            path: path.to_path_buf(),
            height,
        },
    })?;

    let placement = points::Placement::new(&bvh, &mapping, conv, tail).map_err(no_tail)?;
    let frame_time = resample::frame_time(bvh.frame_time);
    let frames = resample::to_25fps(&placement.frames(), frame_time);
    if let Some(frame) = frames.iter().position(|f| f.iter().any(|p| !p.is_finite())) {
        return Err(CaptureError::NotFinite {
            path: path.to_path_buf(),
            frame,
        });
    }

    let song = dataset::find_song(path)?;
    let sidecar_path = path.with_extension("json");
    let sidecar = sidecar::read(&sidecar_path)?.unwrap_or_default();
    let style = match (sidecar.style, options.style) {
        (Some(s), _) | (None, Some(s)) => s,
        (None, None) => {
            return Err(CaptureError::NoStyle {
                path: path.to_path_buf(),
                sidecar: sidecar_path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            });
        }
    };
    let beats_per_bar = sidecar
        .beats_per_bar
        .unwrap_or(style.default_beats_per_bar() as u32);
    let offset = sidecar.offset.unwrap_or(0.0);
    let (start, end) = dataset::placement_in_song(path, &song, offset, frames.len())?;
    dataset::write(
        out,
        &song,
        &dataset::Config {
            start_position: start,
            end_position: end,
            style,
            beats_per_bar,
        },
        &frames,
        options.force,
    )?;
    Ok(Imported {
        out: out.to_path_buf(),
        source_frames: bvh.frames(),
        source_fps: 1.0 / frame_time,
        frames: frames.len(),
        unit: conv.unit,
        up: conv.up,
        height_m: conv.height_m,
        preset: mapping.preset,
        style,
        start,
        end,
    })
}
