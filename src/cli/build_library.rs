//! `dance2gltf build-library [--data DIR] [--model FILE] [-o OUT]`: cuts the
//! training dances into bar units and writes the unit library the
//! choreography engine composes from (see [`crate::choreo::library`]).

use std::path::PathBuf;

use anyhow::Context;

use crate::choreo::Library;
use crate::model::{self, ModelFile};
use crate::motion::{self, Part};

/// Arguments of `dance2gltf build-library`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dataset folder (default: $DANCE2GLTF_DATA, else ../shared/dataset).
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// The model whose code describes the units' music (default: the model
    /// built into the binary; dancing with the library needs the same
    /// model).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// The library file to write.
    #[arg(short, long, value_name = "OUT", default_value = "units.d2u")]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let dir = motion::dataset_dir(args.data.as_deref());
    let sequences = motion::load_all(&dir)?;
    let training: Vec<_> = sequences
        .into_iter()
        .filter(|s| Part::of(&s.name) == Part::Train)
        .collect();
    let device = model::device();
    let model = match &args.model {
        Some(path) => ModelFile::load(path, &device)
            .with_context(|| format!("cannot use the model file {}", path.display()))?,
        None => model::weights::pretrained(&device).context("the built-in model")?,
    };
    let library = Library::build(&training, &model, &mut |name| {
        eprintln!("build-library: cutting {name}")
    })?;
    library.save(&args.out)?;
    let bytes = std::fs::metadata(&args.out).map(|m| m.len()).unwrap_or(0);
    println!(
        "wrote {} ({:.2} MB): {} units from {} of {} training dances",
        args.out.display(),
        bytes as f64 / 1e6,
        library.units.len(),
        library.sources.iter().filter(|s| s.kept).count(),
        library.sources.len()
    );
    for (style, count) in library.counts() {
        println!("  {style}: {count} units");
    }
    for source in library.sources.iter().filter(|s| !s.kept) {
        println!(
            "  left out {}: its dance keeps to the bars found in its music with R {:.2}",
            source.name, source.lock.r
        );
    }
    Ok(())
}
