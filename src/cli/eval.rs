//! `dance2gltf eval [--data DIR] [--model FILE] [--library FILE] [--ablation]
//! [--out DIR] [--json]`: the quality report of both engines (the model's own
//! dance and the choreography) on the validation songs, next to the real
//! dances (see [`crate::evaluation`]).

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::choreo::Library;
use crate::evaluation::{self, ablation, report};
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

    let mut progress = |what: &str| eprintln!("eval: {what}");
    let eval = evaluation::evaluate(&dir, &model, &label, &methods, args.seed, &mut progress)?;

    progress("drawing the figures");
    let layout = report::Layout {
        figures: &args.out,
        report: &report_path,
    };
    let files = report::render(&eval, &layout, &command_line(), &about)?;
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
