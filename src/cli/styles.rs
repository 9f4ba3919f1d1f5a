//! `dance2gltf styles [--model FILE] [--library FILE] [--engine choreo|model]`:
//! the styles a model and unit library offer, as `--style` takes them.

use std::path::PathBuf;

use crate::choreo::Library;
use crate::model::ModelFile;
use crate::pipeline::{Engine, Session};

/// Arguments of `dance2gltf styles`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A model file (default: the built-in model).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// A unit library (default: the built-in library).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
    /// The engine that would dance: choreo needs the style in the model
    /// and the library, model only in the model.
    #[arg(long, default_value = "choreo")]
    pub engine: String,
}

/// Runs the subcommand: one line per style.
pub fn run(args: Args) -> anyhow::Result<()> {
    let engine = super::choices::parse_engine(&args.engine)?;
    let model = args.model.as_deref().map(ModelFile::load).transpose()?;
    let library = args.library.as_deref().map(Library::load).transpose()?;
    let session = Session::with_files(model, library);
    if engine == Engine::Choreo {
        session.library()?.check_model(session.model()?)?;
    }
    let styles = session.styles(engine)?;
    anyhow::ensure!(
        !styles.is_empty(),
        "the model and the unit library have no style in common: build the library with this model"
    );
    for style in styles {
        match engine {
            Engine::Choreo => {
                let library = session.library()?;
                println!(
                    "{style}: {} beats a bar, {} units",
                    library.beats_per_bar(style),
                    library.of_style(style).len()
                );
            }
            Engine::Model => println!("{style}"),
        }
    }
    Ok(())
}
