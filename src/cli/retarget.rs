//! `dance2gltf retarget DANCE.vrma --character FILE`: a VRM Animation (one
//! `-o DANCE.vrma` wrote, or another tool's with all 22 of our bones) put
//! on a character as `dance2gltf SONG --character FILE` puts a dance.

use std::path::PathBuf;

use anyhow::Context;

use crate::character;
use crate::export::{self, ExportError, File};
use crate::retarget::{onto, played};

/// Arguments of `dance2gltf retarget`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dance: a VRM Animation (.vrma).
    #[arg(value_name = "DANCE")]
    pub dance: PathBuf,
    /// The character: a skinned humanoid glTF 2.0 (.glb, .gltf), VRM or FBX
    /// file.
    #[arg(long, value_name = "FILE")]
    pub character: PathBuf,
    /// Output: the character's file with the dance added (.glb, or .vrm for
    /// a VRM avatar); default: the dance's name with the character's
    /// extension.
    #[arg(short, long, value_name = "OUT")]
    pub out: Option<PathBuf>,
    /// Replace OUT if it exists.
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `dance2gltf retarget`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let dance = character::load(&args.dance)?;
    let played = played::read(&dance).with_context(|| args.dance.display().to_string())?;
    let target = character::load(&args.character)?;
    let out = match &args.out {
        Some(out) => out.clone(),
        None => {
            let stem = args
                .dance
                .file_stem()
                .with_context(|| format!("{}: not a file name", args.dance.display()))?;
            PathBuf::from(stem).with_extension(target.extension())
        }
    };
    if !target.can_write(&out) {
        return Err(ExportError::CharacterFormat(out).into());
    }
    super::dance::refuse_overwriting(&out, &target.path)?;
    super::dance::check_target(&out, &args.dance, args.force)?;
    let clip = onto::retarget(
        &played.armature,
        &played.clip,
        played.contacts.as_ref(),
        &target.rig,
        &target.humanoid,
        played.follow(),
    );
    let name = played.name.as_deref().unwrap_or("dance");
    let glb = export::character::glb(&target.document, &clip, name, None)?;
    let bytes = if export::Format::from_path(&out).ok() == Some(export::Format::Fbx) {
        export::fbx::from_glb(&glb)?
    } else {
        glb
    };
    export::write_files(&[File {
        path: out.clone(),
        bytes,
    }])?;
    if !args.quiet {
        println!(
            "{}: {} frames at {} fps on {} -> {}",
            args.dance.display(),
            played.clip.poses.len(),
            played.clip.fps,
            args.character.display(),
            out.display()
        );
        if !played.derived.is_empty() {
            let names: Vec<&str> = played.derived.iter().map(|b| b.name()).collect();
            println!(
                "not in the file, turned with the bone above them: {}",
                names.join(", ")
            );
        }
        if !played.left_out.is_empty() {
            println!(
                "left out (the dance has no bones for them): {}",
                played.left_out.join(", ")
            );
        }
    }
    Ok(())
}
