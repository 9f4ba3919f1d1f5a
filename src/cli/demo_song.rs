//! `dance2gltf demo-song -o OUT.wav`: a synthesised tune with a known tempo.

use std::path::PathBuf;

use crate::audio::synth::{Tune, synthesize, write_wav};

/// Arguments of `dance2gltf demo-song`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The WAV file to write.
    #[arg(short, long)]
    pub out: PathBuf,
    /// Tempo in beats per minute.
    #[arg(long, default_value_t = 125.0)]
    pub bpm: f64,
    /// Beats per bar (3 for a waltz).
    #[arg(long, default_value_t = 4)]
    pub beats_per_bar: usize,
    /// Length in seconds.
    #[arg(long, default_value_t = 30.0)]
    pub seconds: f64,
    /// Sample rate in Hz.
    #[arg(long, default_value_t = 44_100)]
    pub sample_rate: u32,
    /// Channels (all carry the same tune).
    #[arg(long, default_value_t = 2)]
    pub channels: u16,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.bpm > 0.0 && args.bpm.is_finite(),
        "--bpm must be a positive number"
    );
    anyhow::ensure!(args.beats_per_bar > 0, "--beats-per-bar must be at least 1");
    anyhow::ensure!(
        args.seconds > 0.0 && args.seconds <= 7200.0,
        "--seconds must be in (0, 7200]"
    );
    anyhow::ensure!(
        (8000..=192_000).contains(&args.sample_rate),
        "--sample-rate must be 8000..192000"
    );
    anyhow::ensure!((1..=8).contains(&args.channels), "--channels must be 1..8");
    let tune = Tune {
        bpm: args.bpm,
        beats_per_bar: args.beats_per_bar,
        seconds: args.seconds,
        sample_rate: args.sample_rate,
    };
    let samples = synthesize(&tune);
    write_wav(&args.out, &samples, args.sample_rate, args.channels)?;
    println!(
        "wrote: {} ({} s at {} BPM)",
        args.out.display(),
        args.seconds,
        args.bpm
    );
    Ok(())
}
