//! `dance2gltf features SONG [-o OUT.npy|OUT.csv] [--full]`.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::features::{self, Matrix, Width};
use crate::output;

/// Arguments of `dance2gltf features`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The song to analyse (wav, mp3, flac, ogg).
    pub song: PathBuf,
    /// Where to write the frames x features matrix: .npy (float32) or .csv
    /// (with a header naming each column). Without it only the summary is
    /// printed.
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    /// Write every feature (20 MFCC, 20 deltas, 12 chroma, 384 tempogram
    /// lags, onset) instead of the paper's 16, before the 3 temporal indexes.
    #[arg(long)]
    pub full: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let format = match &args.out {
        Some(out) => Some(Format::of(out)?),
        None => None,
    };
    let (_, analysis) = features::analyze_file(&args.song)?;
    let width = if args.full { Width::Full } else { Width::Paper };
    let (table, names) = analysis.table(width);
    if let (Some(out), Some(format)) = (&args.out, format) {
        let mut bytes = Vec::new();
        match format {
            Format::Npy => write_npy(&mut bytes, &table),
            Format::Csv => write_csv(&mut bytes, &table, &names),
        }
        .with_context(|| format!("cannot encode {}", out.display()))?;
        output::write_atomically(out, &bytes)?;
    }
    let tempo = if analysis.beats.is_empty() {
        "none (no beats found)".to_string()
    } else {
        format!("{:.1} BPM", analysis.tempo)
    };
    println!("duration: {:.2} s", analysis.duration);
    println!("frames: {} at {} fps", analysis.frames(), features::FPS);
    println!("tempo: {tempo}");
    println!("beats: {}", analysis.beats.len());
    println!(
        "tuning: {:+.2} of a 1/36-octave bin from A440",
        analysis.tuning
    );
    if let Some(out) = &args.out {
        println!(
            "wrote: {} ({} x {})",
            out.display(),
            table.rows(),
            table.cols()
        );
    }
    Ok(())
}

#[derive(Debug, Clone, Copy)]
enum Format {
    Npy,
    Csv,
}

impl Format {
    fn of(path: &Path) -> anyhow::Result<Self> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("npy") => Ok(Self::Npy),
            Some("csv") => Ok(Self::Csv),
            _ => bail!("{}: the output must end in .npy or .csv", path.display()),
        }
    }
}

fn write_npy(w: &mut Vec<u8>, table: &Matrix) -> std::io::Result<()> {
    use npyz::WriterBuilder;
    let shape = [table.rows() as u64, table.cols() as u64];
    let mut writer = npyz::WriteOptions::<f32>::new()
        .default_dtype()
        .shape(&shape)
        .writer(w)
        .begin_nd()?;
    writer.extend(table.as_slice().iter().copied())?;
    writer.finish()
}

fn write_csv(w: &mut Vec<u8>, table: &Matrix, names: &[String]) -> std::io::Result<()> {
    writeln!(w, "{}", names.join(","))?;
    for row in table.iter_rows() {
        let cells: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        writeln!(w, "{}", cells.join(","))?;
    }
    Ok(())
}
