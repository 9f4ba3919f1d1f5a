//! `dance2gltf batch INPUT... -o OUTDIR`: a folder of songs in, a folder of
//! dances out ([`crate::batch`]), with a progress bar over the songs, each
//! failing song reported as it fails, and the summary table written at the
//! end.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use serde::Serialize;

use super::choices::DanceChoices;
use super::dance::{FormatArg, draw_target};
use crate::batch::{self, OutputFolder, Row, Status};
use crate::pipeline::Engine;

/// Arguments of `dance2gltf batch`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Songs (WAV, MP3, FLAC, OGG/Vorbis, AAC), folders (searched with their
    /// subfolders for songs) and text files listing songs or folders, one a
    /// line.
    #[arg(required = true, value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,
    /// The output folder: one dance per song, under the same subfolders as
    /// the song was found in.
    #[arg(short, long, value_name = "OUTDIR")]
    pub out: PathBuf,
    /// Songs danced at once, and the threads they share (default: one per
    /// core).
    #[arg(short, long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    #[command(flatten)]
    pub choices: DanceChoices,
    /// Output format: glb, gltf (with a .bin beside each), bvh or html (a
    /// web page that plays the dance with its song).
    #[arg(long, value_enum, default_value = "glb")]
    pub format: FormatArg,
    /// Dance this character instead of our mannequin (a skinned humanoid
    /// glTF 2.0 or VRM file): each output is its file with the song's dance
    /// added, .glb (.vrm for a VRM avatar).
    #[arg(long, value_name = "FILE", conflicts_with = "format")]
    pub character: Option<PathBuf>,
    /// Dance songs whose output exists again, replacing it.
    #[arg(short, long)]
    pub force: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// No progress bar, no per-song failures and no summary on the
    /// terminal (the summary table is still written).
    #[arg(short, long)]
    pub quiet: bool,
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    out: String,
    summary: String,
    danced: usize,
    skipped: usize,
    failed: usize,
    seconds: f64,
    songs: &'a [Row],
}

/// Runs the batch.
pub fn run(args: Args) -> anyhow::Result<()> {
    let options = args.choices.options()?;
    let workers = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    // One pool of `workers` threads for the whole process: the songs and
    // each song's parallel work share it.
    rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .build_global()
        .context("cannot start the worker threads")?;
    // The model and library first: a batch they cannot dance writes nothing.
    let session = args.choices.session()?;
    if options.engine == Engine::Choreo {
        session.preload_library()?;
    }
    // The character too: a batch that cannot put its dances on it writes
    // nothing.
    let character = match &args.character {
        Some(path) => Some(crate::character::load(path)?),
        None => None,
    };
    let songs = batch::find_songs(&args.inputs)?;
    let folder = OutputFolder::open(&args.out)?;
    let extension = match &character {
        Some(c) => c.extension(),
        None => args.format.format().extension(),
    };
    let jobs = batch::plan(&songs, folder.path(), extension);
    folder.clear_leftovers(jobs.iter().map(|j| j.out.as_path()))?;
    let skip: Vec<bool> = jobs.iter().map(|j| !args.force && j.is_done()).collect();
    let todo: Vec<batch::Job> = jobs
        .iter()
        .zip(&skip)
        .filter(|(_, skip)| !**skip)
        .map(|(job, _)| job.clone())
        .collect();

    let bar = progress_bar(todo.len(), args.quiet);
    let started = Instant::now();
    let danced = batch::run(
        &todo,
        &session,
        &options,
        character.as_ref(),
        workers,
        &|row: &Row| {
            if row.status == Status::Failed && !args.quiet {
                bar.suspend(|| eprintln!("dance2gltf: failed: {}", failure(row)));
            }
            bar.set_message(row.path.clone());
            bar.inc(1);
        },
    );
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();

    let mut danced = danced.into_iter();
    let rows: Vec<Row> = jobs
        .iter()
        .zip(&skip)
        .filter_map(|(job, &skip)| {
            if skip {
                Some(Row::skipped(job))
            } else {
                danced.next()
            }
        })
        .collect();
    let summary_path = folder.summary_path();
    batch::summary::write_csv(&summary_path, &rows)?;
    let count = |status| rows.iter().filter(|r| r.status == status).count();
    let summary = Summary {
        out: folder.path().display().to_string(),
        summary: summary_path.display().to_string(),
        danced: count(Status::Done),
        skipped: count(Status::Skipped),
        failed: count(Status::Failed),
        seconds,
        songs: &rows,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else if !args.quiet {
        println!(
            "danced {} songs, skipped {} (already there), failed {}, in {:.1} s{}",
            summary.danced,
            summary.skipped,
            summary.failed,
            seconds,
            if summary.danced > 0 {
                format!(
                    " ({:.1} songs a minute)",
                    summary.danced as f64 * 60.0 / seconds
                )
            } else {
                String::new()
            }
        );
        println!("summary: {}", summary.summary);
    }
    anyhow::ensure!(
        summary.failed == 0,
        "{} of {} songs failed (see {})",
        summary.failed,
        rows.len(),
        summary.summary
    );
    Ok(())
}

/// A failed song's line: its error, led by its path unless the error names
/// it first.
fn failure(row: &Row) -> String {
    let error = row.error.as_deref().unwrap_or("unknown error");
    if error.starts_with(&row.path) {
        error.to_string()
    } else {
        format!("{}: {error}", row.path)
    }
}

/// A progress bar on stderr over the songs to dance, with songs a minute
/// and the time left, or a hidden one (see [`draw_target`]).
fn progress_bar(songs: usize, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(songs as u64), draw_target(quiet));
    let template =
        "{spinner} [{bar:20}] {pos}/{len} songs, {per_minute} a minute, {eta} left: {wide_msg}";
    if let Ok(style) = ProgressStyle::with_template(template) {
        let style = style
            .with_key(
                "per_minute",
                |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = write!(w, "{:.1}", state.per_sec() * 60.0);
                },
            )
            .progress_chars("=> ");
        bar.set_style(style);
    }
    bar.enable_steady_tick(Duration::from_millis(100));
    bar
}
