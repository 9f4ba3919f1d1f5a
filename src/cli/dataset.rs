//! `dance2gltf dataset [--data DIR]`: a summary of the dance dataset per style.

use std::path::{Path, PathBuf};

use crate::motion::{self, Part, Sequence, Style, dataset::FPS};
use crate::skeleton::JOINTS;
use crate::{audio, features};

/// Arguments of `dance2gltf dataset`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dataset folder (default: $DANCE2GLTF_DATA, else ../shared/dataset).
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
}

/// The tempo of a song in beats per minute ([`features::beat::tempo`] of its
/// onset strength); `None` if the song cannot be decoded, which the table
/// marks.
fn song_tempo(path: &Path) -> Option<f64> {
    let audio = audio::load(path).ok()?;
    let onset = features::onset::onset_strength(&features::mel::mel_db(&audio.samples));
    Some(features::beat::tempo(&onset))
}

/// Mean speed (cm/s) of joints 0 to 20 in the room, over all frame steps.
fn joint_speed_sum(seq: &Sequence) -> (f64, usize) {
    let world = seq.world_joints();
    let mut sum = 0.0;
    for pair in world.windows(2) {
        for (a, b) in pair[0][..JOINTS].iter().zip(&pair[1][..JOINTS]) {
            let d: f32 = a.iter().zip(b).map(|(p, q)| (q - p).powi(2)).sum();
            sum += f64::from(d.sqrt()) * FPS;
        }
    }
    (sum, world.len().saturating_sub(1) * JOINTS)
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let dir = motion::dataset_dir(args.data.as_deref());
    let sequences = motion::load_all(&dir)?;
    println!("dataset {} ({} sequences)", dir.display(), sequences.len());
    println!(
        "{:<8} {:>9} {:>7} {:>7} {:>13} {:>17}",
        "style", "sequences", "frames", "minutes", "tempo (BPM)", "joint speed cm/s"
    );
    let mut tempo_missing = false;
    let mut styles: Vec<Style> = sequences.iter().map(|s| s.style).collect();
    styles.sort();
    styles.dedup();
    for style in styles {
        let own: Vec<&Sequence> = sequences.iter().filter(|s| s.style == style).collect();
        if own.is_empty() {
            continue;
        }
        let frames: usize = own.iter().map(|s| s.frames()).sum();
        let (speed, steps) = own
            .iter()
            .map(|s| joint_speed_sum(s))
            .fold((0.0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        let tempos: Vec<f64> = own.iter().filter_map(|s| song_tempo(&s.audio)).collect();
        let tempo = if tempos.len() == own.len() {
            let lo = tempos.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = tempos.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            format!("{lo:.0}-{hi:.0}")
        } else {
            tempo_missing = true;
            "n/a *".to_string()
        };
        println!(
            "{:<8} {:>9} {:>7} {:>7.1} {:>13} {:>17.1}",
            style.name(),
            own.len(),
            frames,
            own.iter().map(|s| s.seconds()).sum::<f64>() / 60.0,
            tempo,
            speed / steps.max(1) as f64
        );
    }
    println!(
        "{:<8} {:>9} {:>7} {:>7.1}",
        "all",
        sequences.len(),
        sequences.iter().map(|s| s.frames()).sum::<usize>(),
        sequences.iter().map(|s| s.seconds()).sum::<f64>() / 60.0
    );
    if tempo_missing {
        println!("* tempo: some songs of these styles could not be decoded");
    }
    let validation: Vec<&str> = sequences
        .iter()
        .filter(|s| Part::of(&s.name) == Part::Validation)
        .map(|s| s.name.as_str())
        .collect();
    if validation.is_empty() {
        println!("validation split: none (every sequence trains)");
    } else {
        println!("validation split: {}", validation.join(", "));
    }
    Ok(())
}
