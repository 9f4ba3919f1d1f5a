//! `dance2gltf analyze-styles [--data DIR] [--write FILE] [--json]`: how well
//! the style classifier tells the dataset's styles apart, each song
//! classified by a classifier trained on all the other songs, next to the
//! tempo and metre rules, and each song's tempo by the tracker and as its
//! style is danced ([`crate::hearing::grid`]); `--write` saves the songs' rhythm signatures as
//! the table the classifier ships with.

use std::path::PathBuf;

use anyhow::Context;
use serde::Serialize;

use crate::features::analyze_file;
use crate::hearing::check::Confusion;
use crate::hearing::grid::dance_grid;
use crate::hearing::songs::{self, Song};
use crate::hearing::{classifier::Example, rhythm, rules};
use crate::motion::{self, Style};

/// Arguments of `dance2gltf analyze-styles`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dataset folder (default: $DANCE2GLTF_DATA, else ../shared/dataset).
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// Write the songs' styles and rhythm signatures to this CSV file (the
    /// classifier's table, `assets/styles/songs.csv`).
    #[arg(long, value_name = "FILE")]
    pub write: Option<PathBuf>,
    /// Print the result as JSON instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// One song's line of the result.
#[derive(Debug, Serialize)]
struct Line {
    song: String,
    style: Style,
    /// The classifier's pick, trained without this song.
    learned: Option<Style>,
    /// Its probability.
    probability: Option<f64>,
    /// The rules' pick.
    rules: Style,
    /// The beat tracker's tempo, BPM.
    tempo: f64,
    /// The tempo its own style is danced at ([`crate::hearing::grid`]).
    dance_tempo: f64,
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct Report {
    songs: Vec<Line>,
    learned_right: usize,
    rules_right: usize,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let dir = motion::dataset_dir(args.data.as_deref());
    let names = motion::dataset::sequence_names(&dir)?;
    anyhow::ensure!(!names.is_empty(), "{}: no dance sequences", dir.display());
    let mut table = Vec::with_capacity(names.len());
    let mut by_rules = Vec::with_capacity(names.len());
    let mut tempos = Vec::with_capacity(names.len());
    for name in &names {
        let seq = motion::load_sequence(&dir, name)?;
        let (_, analysis) = analyze_file(&seq.audio)?;
        by_rules.push(rules::choose(&analysis).style);
        tempos.push((
            analysis.tempo,
            dance_grid(&analysis, seq.style).counted_tempo(),
        ));
        table.push(Song {
            name: name.clone(),
            example: Example {
                style: seq.style,
                features: rhythm::signature(&analysis.tempogram),
            },
        });
    }
    if let Some(path) = &args.write {
        let bytes = songs::write(&table)?;
        crate::output::write_atomically(path, &bytes)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let guesses = songs::leave_one_out(&table);
    let lines: Vec<Line> = table
        .iter()
        .zip(&guesses)
        .zip(&by_rules)
        .zip(&tempos)
        .map(|(((song, g), &rules), &(tempo, dance_tempo))| Line {
            song: song.name.clone(),
            style: song.example.style,
            learned: g.first().map(|g| g.style),
            probability: g.first().map(|g| g.probability),
            rules,
            tempo,
            dance_tempo,
        })
        .collect();
    let learned = Confusion::of(
        &lines
            .iter()
            .filter_map(|l| Some((l.style, l.learned?)))
            .collect::<Vec<_>>(),
    );
    let rules = Confusion::of(&lines.iter().map(|l| (l.style, l.rules)).collect::<Vec<_>>());
    if args.json {
        let report = Report {
            learned_right: learned.right(),
            rules_right: rules.right(),
            songs: lines,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "{:<14} {:<8} {:<16} {:<8} {:>7} {:>7}",
        "song", "danced", "learned (p)", "rules", "tracker", "danced"
    );
    for l in &lines {
        let learned = match (l.learned, l.probability) {
            (Some(s), Some(p)) => format!("{s} ({p:.2})"),
            _ => "-".to_string(),
        };
        println!(
            "{:<14} {:<8} {:<16} {:<8} {:>7.1} {:>7.1}",
            l.song,
            l.style.name(),
            learned,
            l.rules.name(),
            l.tempo,
            l.dance_tempo
        );
    }
    println!(
        "\nlearned, each song left out of its own training: {} of {} right\n\n{}",
        learned.right(),
        learned.total(),
        learned.markdown()
    );
    println!(
        "rules (tempo and metre; no training): {} of {} right\n\n{}",
        rules.right(),
        rules.total(),
        rules.markdown()
    );
    Ok(())
}
