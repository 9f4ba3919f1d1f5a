//! `dance2gltf eval [--data DIR] [--model FILE] [--library FILE] [--ablation]
//! [--seed N] [--seeds K] [--out DIR] [--json]`: the quality report of both
//! engines (the model's own dance and the choreography) on the validation
//! songs, next to the real dances (see [`crate::evaluation`]), at one seed or
//! at several side by side.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::choreo::Library;
use crate::evaluation::{self, ablation, report, seeds};
use crate::model::{self, ModelFile};
use crate::output::write_all_atomically;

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
    /// Evaluate at this many seeds, from --seed on, and report the judged
    /// rows at each side by side (the figures and the per-song tables are
    /// --seed's).
    #[arg(long, default_value_t = 1, value_name = "K", value_parser = clap::value_parser!(u64).range(1..=100))]
    pub seeds: u64,
    /// Print the numbers as JSON on stdout.
    #[arg(long)]
    pub json: bool,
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
    if args.seed.checked_add(args.seeds - 1).is_none() {
        anyhow::bail!(
            "--seed {} with --seeds {} runs past the largest seed",
            args.seed,
            args.seeds
        );
    }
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
    if let Some(folder) = report_path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder)
            .with_context(|| format!("cannot create the folder {}", folder.display()))?;
    }

    let (model, label) = load_model(args.model.as_deref())?;
    let loaded;
    let library: &Library = match &args.library {
        Some(path) => {
            loaded = Library::load(path)?;
            &loaded
        }
        None => Library::embedded().context("the built-in unit library")?,
    };
    let (methods, about): (Vec<_>, Vec<String>) = ablation::methods(library, args.ablation)
        .into_iter()
        .unzip();

    let mut evals = Vec::new();
    for k in 0..args.seeds {
        let seed = args.seed + k;
        let who = if args.seeds > 1 {
            format!("eval, seed {seed}")
        } else {
            "eval".to_string()
        };
        let mut progress = |what: &str| eprintln!("{who}: {what}");
        evals.push(evaluation::evaluate(
            &dir,
            &model,
            &label,
            &methods,
            seed,
            &mut progress,
        )?);
    }
    let across = (evals.len() > 1).then(|| seeds::across(&evals)).flatten();
    let eval = &evals[0];
    let progress = |what: &str| eprintln!("eval: {what}");

    progress("drawing the figures");
    let layout = report::Layout {
        figures: &args.out,
        report: &report_path,
    };
    let files = report::render(eval, &layout, &command_line(), &about, across.as_ref())?;
    let refs: Vec<(&Path, &[u8])> = files
        .iter()
        .map(|(p, b)| (p.as_path(), b.as_slice()))
        .collect();
    write_all_atomically(&refs)?;

    if args.json {
        let json = Json {
            evaluation: eval,
            across_seeds: across.as_ref(),
        };
        println!("{}", serde_json::to_string_pretty(&json)?);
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
        if let Some(across) = &across {
            for m in &across.methods {
                let won: usize = m.at.matching_wins.iter().sum();
                println!(
                    "{} at seeds {}: matching {won} of {} pairs, BAS (Bailando) {}",
                    m.name,
                    seed_range(&across.seeds),
                    across.matching_pairs * across.seeds.len(),
                    m.at.bas_bailando
                        .iter()
                        .map(|v| format!("{v:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
    }
    Ok(())
}

/// `--json`'s output: the evaluation at --seed, and with --seeds, the
/// judged rows at every seed.
#[derive(serde::Serialize)]
struct Json<'a> {
    #[serde(flatten)]
    evaluation: &'a evaluation::Evaluation,
    #[serde(skip_serializing_if = "Option::is_none")]
    across_seeds: Option<&'a seeds::Seeds>,
}

/// "0 to 3" for seeds 0, 1, 2 and 3.
fn seed_range(seeds: &[u64]) -> String {
    match (seeds.first(), seeds.last()) {
        (Some(a), Some(b)) if a != b => format!("{a} to {b}"),
        (Some(a), _) => a.to_string(),
        _ => String::new(),
    }
}

/// The model to evaluate, a file's or the built-in one, with the report's
/// label for it.
fn load_model(path: Option<&Path>) -> anyhow::Result<(ModelFile, String)> {
    Ok(match path {
        Some(path) => {
            let model = ModelFile::load(path)?;
            let label = format!(
                "{} ({}, {} training steps)",
                path.file_name().unwrap_or_default().to_string_lossy(),
                model.header.config.variant.name(),
                model.header.steps
            );
            (model, label)
        }
        None => {
            let model = model::weights::pretrained().context("the built-in model")?;
            let label = format!(
                "the built-in model ({}, styles {}, {} training steps)",
                model.header.config.variant.name(),
                model.header.styles.join(", "),
                model.header.steps
            );
            (model, label)
        }
    })
}
