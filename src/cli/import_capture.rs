//! `dance2gltf import-capture DIR -o DATASET_DIR [--style NAME] [--force]`:
//! every BVH of a folder, with its song, into the dataset's layout
//! ([`crate::capture`]), one line per capture and a summary; the command
//! fails (exit 1) when any capture did.

use std::path::{Path, PathBuf};

use crate::capture::{self, Options, Outcome, Report};
use crate::motion::Style;

/// Arguments of `dance2gltf import-capture`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The folder of captures: BVH files, each with its song (same stem:
    /// .wav, .mp3, .flac, .ogg, ...) and optionally a `<stem>.json` sidecar.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The dataset folder to write: one folder per capture, named after
    /// its BVH.
    #[arg(short, long, value_name = "DATASET_DIR")]
    pub out: PathBuf,
    /// The style of captures whose sidecar names none (lowercase letters,
    /// digits and '-').
    #[arg(long, value_name = "NAME", value_parser = parse_style)]
    pub style: Option<Style>,
    /// Import captures whose output folder exists again, replacing it.
    #[arg(short, long)]
    pub force: bool,
}

fn parse_style(s: &str) -> Result<Style, String> {
    Style::new(s).map_err(|e| e.to_string())
}

/// A file's name for the report lines.
fn shown(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// One capture's line.
fn line(report: &Report) -> String {
    let file = shown(&report.bvh);
    match &report.outcome {
        Outcome::Imported(i) => format!(
            "imported {file} -> {}: {} frames at {:.4} fps -> {} at 25 fps, {} names, unit {}, {} up, {:.2} m tall, style {}, music frames {}..{}",
            shown(&i.out),
            i.source_frames,
            i.source_fps,
            i.frames,
            i.preset.name(),
            i.unit.name(),
            i.up.name(),
            i.height_m,
            i.style,
            i.start,
            i.end
        ),
        Outcome::Skipped(out) => {
            format!(
                "skipped {file}: {} exists (--force replaces it)",
                shown(out)
            )
        }
        Outcome::Failed(e) => {
            let text = e.to_string();
            let full = report.bvh.display().to_string();
            // Most errors lead with the file's path; say the file once.
            let reason = text
                .strip_prefix(&full)
                .map(|r| r.trim_start_matches(':').trim_start())
                .unwrap_or(&text);
            format!("failed {file}: {reason}")
        }
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let options = Options {
        style: args.style,
        force: args.force,
    };
    let reports = capture::import_folder(&args.dir, &args.out, &options, &mut |r| {
        println!("{}", line(r));
    })?;
    let count = |f: fn(&Outcome) -> bool| reports.iter().filter(|r| f(&r.outcome)).count();
    let imported = count(|o| matches!(o, Outcome::Imported(_)));
    let skipped = count(|o| matches!(o, Outcome::Skipped(_)));
    let failed = count(|o| matches!(o, Outcome::Failed(_)));
    println!(
        "imported {imported} captures, skipped {skipped} (already there), failed {failed}, into {}",
        args.out.display()
    );
    anyhow::ensure!(failed == 0, "{failed} of {} captures failed", reports.len());
    Ok(())
}
