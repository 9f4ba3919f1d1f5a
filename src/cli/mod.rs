//! The `dance2gltf` command line: `dance2gltf SONG` ([`dance`]) and one
//! submodule per subcommand.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::export::resample::FRAME_RATES;

mod analyze_styles;
mod batch;
mod build_library;
mod choices;
mod dance;
mod dataset;
mod demo_song;
mod eval;
mod export_dataset;
mod features;
mod import_capture;
mod retarget;
mod rig;
mod styles;
#[cfg(feature = "train")]
mod train;

/// Give it a song, get a dance: `dance2gltf song.mp3` writes song.glb.
#[derive(Debug, Parser)]
#[command(
    name = "dance2gltf",
    version,
    about,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    dance: dance::Args,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Dance every song of some folders or lists into an output folder
    /// (resumable; songs that fail are reported and the rest danced).
    Batch(batch::Args),
    /// Write a song's acoustic features and temporal indexes to .npy or .csv.
    Features(features::Args),
    /// Write a synthesised dance tune with a known tempo (for demos and tests).
    DemoSong(demo_song::Args),
    /// Summarise the dance dataset per style.
    Dataset(dataset::Args),
    /// Score a model's dances on the validation songs next to the real ones
    /// (beat alignment, FID, feet, Eq. 10) and write a Markdown report.
    Eval(eval::Args),
    /// Cut the training dances into bar units: the library the choreography
    /// engine composes dances from.
    BuildLibrary(build_library::Args),
    /// Convert a folder of motion capture (BVH files, each with its song) into
    /// the dataset's layout.
    ImportCapture(import_capture::Args),
    /// List the styles a model and unit library offer (`--style` takes
    /// them).
    Styles(styles::Args),
    /// How well the style classifier tells the dataset's styles apart, each
    /// song left out of its own training, next to the tempo rules.
    AnalyzeStyles(analyze_styles::Args),
    /// Show how a character file's skeleton maps onto the dancer's bones
    /// (which of its bones plays each of ours, what was not found, its height
    /// and rest pose).
    Rig(rig::Args),
    /// Put a VRM Animation (.vrma) on a character: the character's file
    /// with the dance added, as `--character` writes it.
    Retarget(retarget::Args),
    /// Retarget a dataset dance to the armature and write it as .glb, .gltf or .bvh.
    ExportDataset(export_dataset::Args),
    /// Train a dance model on the dataset and write a model file.
    #[cfg(feature = "train")]
    Train(train::Args),
    /// Train a dance model (this build cannot: it needs the `train` feature).
    #[cfg(not(feature = "train"))]
    #[command(disable_help_flag = true)]
    Train {
        /// Whatever was given; training is not built in.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

/// Parses the command line, runs the subcommand and turns any error into one
/// message on stderr and a non-zero exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => dance::run(cli.dance),
        Some(command) => run(command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("dance2gltf: error: {}", message(&err));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes on one line, each cause left out when the
/// message before it already says it (the library's error messages often
/// name their source).
fn message(err: &anyhow::Error) -> String {
    let mut out = err.to_string();
    for cause in err.chain().skip(1) {
        let text = cause.to_string();
        if !out.contains(&text) {
            out.push_str(": ");
            out.push_str(&text);
        }
    }
    out
}

/// Runs a subcommand.
fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Batch(args) => batch::run(args),
        Command::Features(args) => features::run(args),
        Command::DemoSong(args) => demo_song::run(args),
        Command::Dataset(args) => dataset::run(args),
        Command::Eval(args) => eval::run(args),
        Command::ExportDataset(args) => export_dataset::run(args),
        Command::ImportCapture(args) => import_capture::run(args),
        Command::Styles(args) => styles::run(args),
        Command::AnalyzeStyles(args) => analyze_styles::run(args),
        Command::Rig(args) => rig::run(args),
        Command::Retarget(args) => retarget::run(args),
        Command::BuildLibrary(args) => build_library::run(args),
        #[cfg(feature = "train")]
        Command::Train(args) => train::run(args),
        #[cfg(not(feature = "train"))]
        Command::Train { .. } => anyhow::bail!(
            "this build of dance2gltf cannot train: training needs the `train` feature, \
             as in `cargo run --release --features train -- train ...` \
             (or `cargo install --path . --features train`)"
        ),
    }
}

/// Parses a `--fps` value: one of the frame rates the exporter writes.
fn parse_fps(s: &str) -> Result<u32, String> {
    let fps: u32 = s.parse().map_err(|e| format!("{e}"))?;
    if FRAME_RATES.contains(&fps) {
        Ok(fps)
    } else {
        Err(format!("frame rate must be one of {FRAME_RATES:?}"))
    }
}
