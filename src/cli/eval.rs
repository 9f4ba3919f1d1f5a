//! `dance2gltf eval [--data DIR] [--model FILE] [--library FILE] [--ablation]
//! [--out DIR] [--json]`: the quality report of both engines (the model's own
//! dance and the choreography) on the validation songs, next to the real
//! dances (see [`crate::quality`]).

use std::path::{Component, Path, PathBuf};

use anyhow::Context;

use crate::choreo::{Library, Settings, Weights};
use crate::model::{self, ModelFile};
use crate::output::write_all_atomically;
use crate::quality::evaluate::Method;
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
    /// A unit library for the choreographies (default: the one built into
    /// the binary).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
    /// Also score the choreography without the model term, without the
    /// music term, and a random walk on its graph.
    #[arg(long)]
    pub ablation: bool,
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

    let loaded;
    let library: &Library = match &args.library {
        Some(path) => {
            loaded = Library::load(path)?;
            &loaded
        }
        None => Library::embedded().context("the built-in unit library")?,
    };
    let full = Settings::default();
    let mut methods = vec![
        (
            Method::model(),
            "the LSTM-autoencoder's own dance (`--engine model`)".to_string(),
        ),
        (
            Method::choreo("choreo", library, full),
            "bars of the training dances composed by the full cost (`--engine choreo`)".into(),
        ),
    ];
    if args.ablation {
        let with = |change: fn(&mut Weights)| {
            let mut settings = full;
            change(&mut settings.weights);
            settings
        };
        methods.extend([
            (
                Method::choreo("no model", library, with(|w| w.model = 0.0)),
                "the choreography without the LSTM-autoencoder term".to_string(),
            ),
            (
                Method::choreo("no music", library, with(|w| w.music = 0.0)),
                "the choreography without the music term".into(),
            ),
            (
                Method::choreo(
                    "random walk",
                    library,
                    with(|w| {
                        *w = Weights {
                            model: 0.0,
                            music: 0.0,
                            feet: 0.0,
                            rhythm: 0.0,
                            stretch: 0.0,
                            transition: 0.0,
                            reuse: 0.0,
                            run: 0.0,
                            noise: 1.0,
                        }
                    }),
                ),
                "a random walk on the same transition graph (every cost term off, the seed's \
                 noise alone)"
                    .into(),
            ),
        ]);
    }
    let (methods, about): (Vec<Method>, Vec<String>) = methods.into_iter().unzip();

    let mut progress = |what: &str| eprintln!("eval: {what}");
    let eval = quality::evaluate(&dir, &model, &label, &methods, args.seed, &mut progress)?;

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
    // The figures show the real dances and the two engines.
    let shown = eval.methods.len().min(2);
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for (file, title, value) in bars {
        let mut columns: Vec<(String, Vec<f64>)> = vec![(
            "real".into(),
            eval.songs.iter().map(|s| value(&s.real)).collect(),
        )];
        for k in 0..shown {
            columns.push((
                eval.methods[k].name.clone(),
                eval.songs
                    .iter()
                    .map(|s| value(&s.methods[k].quality))
                    .collect(),
            ));
        }
        let series: Vec<plot::Series> = columns
            .iter()
            .map(|(n, v)| (n.as_str(), v.as_slice()))
            .collect();
        let png = plot::song_bars(file, title, &names, &series)?;
        files.push((args.out.join(file), png));
    }
    let mut curves = Vec::new();
    for c in &eval.curves {
        let file = format!("speed-{}.png", c.name);
        let mut series: Vec<plot::Series> = vec![("real", c.real.as_slice())];
        for k in 0..shown {
            series.push((eval.methods[k].name.as_str(), c.methods[k].as_slice()));
        }
        let png = plot::speed_over_time(&file, &c.name, &series, &c.beats, CURVE_SECONDS)?;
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
    let report = markdown::render(&eval, &figures, &command_line(), &about);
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
        for m in eval.methods.iter().chain([&eval.real]) {
            println!(
                "{}: BAS (Bailando) {:.4}, FID_k {}, FID_g {}, matching {:.0}%",
                m.name,
                m.quality.bas_bailando,
                m.fid_k.map_or("n/a".into(), |v| format!("{v:.2}")),
                m.fid_g.map_or("n/a".into(), |v| format!("{v:.2}")),
                100.0 * m.matching_share
            );
        }
    }
    Ok(())
}
