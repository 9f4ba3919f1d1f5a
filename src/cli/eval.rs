//! `dance2gltf eval [--data DIR] [--model FILE] [--out DIR] [--json]`: the
//! quality report of a model on the validation songs, generated next to
//! real (see [`crate::quality`]).

use std::path::{Component, Path, PathBuf};

use anyhow::Context;

use crate::model::{self, ModelFile};
use crate::output::write_all_atomically;
use crate::quality::{self, markdown, plot};

/// One number of a dance's quality, as the per-song bar charts plot it.
type Measure = fn(&quality::evaluate::MotionQuality) -> f64;

/// Seconds of each song the speed-over-time figures show.
const CURVE_SECONDS: f64 = 20.0;

/// Arguments of `dance2gltf eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dataset folder (default: $DANCE2GLTF_DATA, else ../shared/dataset).
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// A model file to evaluate (default: the model built into the binary).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Folder for the report and its PNG figures.
    #[arg(long, value_name = "DIR", default_value = "eval")]
    pub out: PathBuf,
    /// The Markdown report to write (default: report.md in the --out folder);
    /// its figure links are relative to it.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Seed of the generated dances.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the numbers as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The path of `target` relative to the folder `base` (both existing).
fn relative(base: &Path, target: &Path) -> PathBuf {
    let (Ok(base), Ok(target)) = (base.canonicalize(), target.canonicalize()) else {
        return target.to_path_buf();
    };
    let b: Vec<Component> = base.components().collect();
    let t: Vec<Component> = target.components().collect();
    let common = b.iter().zip(&t).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c);
    }
    out
}

/// A link to a file in `folder` (relative to the report's folder), as
/// Markdown wants it: forward slashes.
fn link(folder: &Path, file: &str) -> String {
    let path = folder.join(file);
    path.to_string_lossy().replace('\\', "/")
}

/// The command line as typed, with the program named `dance2gltf`.
fn command_line() -> String {
    let mut words = vec!["dance2gltf".to_string()];
    for arg in std::env::args().skip(1) {
        if arg.is_empty() || arg.contains(char::is_whitespace) {
            words.push(format!("'{arg}'"));
        } else {
            words.push(arg);
        }
    }
    words.join(" ")
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let dir = crate::motion::dataset_dir(args.data.as_deref());
    // A missing dataset is the commonest mistake: say so before anything.
    crate::motion::sequence_names(&dir)?;
    // Check the output folder first, before a minute of work.
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    tempfile::tempfile_in(&args.out)
        .with_context(|| format!("cannot write to the output folder {}", args.out.display()))?;
    let report_path = args
        .report
        .clone()
        .unwrap_or_else(|| args.out.join("report.md"));
    let report_dir = match report_path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&report_dir)
        .with_context(|| format!("cannot create the folder {}", report_dir.display()))?;

    let device = model::device();
    let (model, label) = match &args.model {
        Some(path) => {
            let model = ModelFile::load(path, &device)
                .with_context(|| format!("cannot use the model file {}", path.display()))?;
            let label = format!(
                "{} ({}, {} training steps)",
                path.file_name().unwrap_or_default().to_string_lossy(),
                model.header.config.variant.name(),
                model.header.steps
            );
            (model, label)
        }
        None => {
            let model = model::weights::pretrained(&device).context("the built-in model")?;
            let label = format!(
                "the built-in model ({}, styles {}, {} training steps)",
                model.header.config.variant.name(),
                model.header.styles.join(", "),
                model.header.steps
            );
            (model, label)
        }
    };

    let mut progress = |what: &str| eprintln!("eval: {what}");
    let eval = quality::evaluate(&dir, &model, &label, args.seed, &mut progress)?;

    progress("drawing the figures");
    let names: Vec<String> = eval
        .songs
        .iter()
        .map(|s| s.name.replace("DANCE_", ""))
        .collect();
    let bars: [(&str, &str, Measure); 2] = [
        ("bas.png", "Beat alignment score (Bailando) per song", |q| {
            q.bas_bailando
        }),
        (
            "speed.png",
            "Joint speed relative to the pelvis (cm/s) per song",
            |q| q.joint_speed_cm_s,
        ),
    ];
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for (file, title, value) in bars {
        let real: Vec<f64> = eval.songs.iter().map(|s| value(&s.real)).collect();
        let generated: Vec<f64> = eval.songs.iter().map(|s| value(&s.generated)).collect();
        let png = plot::song_bars(file, title, &names, &real, &generated)?;
        files.push((args.out.join(file), png));
    }
    let mut curves = Vec::new();
    for c in &eval.curves {
        let file = format!("speed-{}.png", c.name);
        let png = plot::speed_over_time(
            &file,
            &c.name,
            &c.real,
            &c.generated,
            &c.beats,
            CURVE_SECONDS,
        )?;
        files.push((args.out.join(&file), png));
        curves.push((c.name.clone(), file));
    }
    let folder = relative(&report_dir, &args.out);
    let figures = markdown::Figures {
        bas: link(&folder, "bas.png"),
        speed: link(&folder, "speed.png"),
        curves: curves
            .into_iter()
            .map(|(name, file)| (name, link(&folder, &file)))
            .collect(),
        curve_seconds: CURVE_SECONDS,
    };
    let report = markdown::render(&eval, &figures, &command_line());
    files.push((report_path.clone(), report.into_bytes()));
    let refs: Vec<(&Path, &[u8])> = files
        .iter()
        .map(|(p, b)| (p.as_path(), b.as_slice()))
        .collect();
    write_all_atomically(&refs)?;

    if args.json {
        println!("{}", serde_json::to_string_pretty(&eval)?);
    } else {
        println!(
            "wrote {} and {} figures in {}",
            report_path.display(),
            files.len() - 1,
            args.out.display()
        );
        println!(
            "BAS (Bailando) generated {:.4}, real {:.4}; FID_k generated {}, real {}",
            eval.generated.bas_bailando,
            eval.real.bas_bailando,
            eval.distribution
                .fid_k
                .generated
                .map_or("n/a".into(), |v| format!("{v:.2}")),
            eval.distribution
                .fid_k
                .real
                .map_or("n/a".into(), |v| format!("{v:.2}")),
        );
    }
    Ok(())
}
