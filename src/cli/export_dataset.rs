//! `dance2gltf export-dataset NAME [--data DIR] -o OUT [--fps N] [--joints-json FILE] [--no-foot-lock]`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::parse_fps;
use crate::export::{self, Metadata};
use crate::motion;
use crate::retarget::{Armature, Motion, armature::DANCER_HEIGHT, plant_feet, solve};
use crate::skeleton::{Bone, Clip};

/// Arguments of `dance2gltf export-dataset`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dataset sequence to export, like DANCE_W_1.
    pub name: String,
    /// The dataset folder (default: $DANCE2GLTF_DATA, else ../shared/dataset).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Output file; the extension picks the format: .glb, .gltf (with a .bin
    /// beside it) or .bvh.
    #[arg(short, long)]
    pub out: PathBuf,
    /// Output frame rate: 25 (the capture's) or 24, 30, 60 (resampled).
    #[arg(long, default_value_t = 25, value_parser = parse_fps)]
    pub fps: u32,
    /// Also write the armature's bone head positions per output frame (world,
    /// metres, glTF axes) as JSON, for checking other tools' imports.
    #[arg(long)]
    pub joints_json: Option<PathBuf>,
    /// Leave the feet as captured instead of holding them in place while
    /// they stand on the floor.
    #[arg(long)]
    pub no_foot_lock: bool,
}

/// Bone head positions per frame, as `--joints-json` writes them.
#[derive(Debug, Serialize)]
struct JointsJson<'a> {
    fps: f32,
    bones: Vec<&'a str>,
    /// frames[frame][bone] = [x, y, z] in metres.
    frames: Vec<Vec<[f32; 3]>>,
}

/// Writes the bone head positions of every frame of a clip as JSON.
pub fn write_joints_json(path: &Path, armature: &Armature, clip: &Clip) -> anyhow::Result<()> {
    let frames = (0..clip.poses.len())
        .map(|i| {
            armature
                .pose_globals(&clip.poses[i])
                .iter()
                .map(|g| g.position.to_array())
                .collect()
        })
        .collect();
    let doc = JointsJson {
        fps: clip.fps,
        bones: Bone::ALL.iter().map(|b| b.name()).collect(),
        frames,
    };
    let json = serde_json::to_vec(&doc)?;
    crate::output::write_atomically(path, &json)?;
    Ok(())
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    export::Format::from_path(&args.out)?;
    let dir = motion::dataset_dir(args.data.as_deref());
    let seq = motion::load_sequence(&dir, &args.name)?;
    let fps = motion::dataset::FPS as f32;
    let input = Motion::from_dataset(&seq.world_joints(), fps).facing_plus_z();
    let armature = Armature::fit(&input, DANCER_HEIGHT)?;
    let clip = solve(&armature, &input)?;
    let clip = export::resample::resample(&clip, args.fps as f32)?;
    let (clip, contacts) = if args.no_foot_lock {
        (clip, None)
    } else {
        let (locked, contacts) = plant_feet(&armature, &clip);
        (locked, Some(contacts))
    };
    let meta = Metadata {
        name: Some(seq.name.clone()),
        song: seq
            .audio
            .file_name()
            .map(|n| n.to_string_lossy().into_owned()),
        style: Some(seq.style.name().to_string()),
        audio_offset: seq.start_position as f64 / motion::dataset::FPS,
        contacts,
        root: None,
        plan: None,
    };
    export::write(&args.out, &armature, &clip, &meta)?;
    if let Some(path) = &args.joints_json {
        write_joints_json(path, &armature, &clip)?;
    }
    Ok(())
}
