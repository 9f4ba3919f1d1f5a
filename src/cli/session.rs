//! `--model` and `--library`: dancing with a model and a unit library of
//! one's own, for `dance2gltf SONG` and `dance2gltf batch`.

use std::path::PathBuf;

use crate::choreo::Library;
use crate::model::ModelFile;
use crate::pipeline::Session;

/// The model and unit library files to dance with.
#[derive(Debug, Clone, clap::Args)]
pub struct SessionArgs {
    /// A model file (from `dance2gltf train`) in place of the built-in
    /// model.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// A unit library (from `dance2gltf build-library`) in place of the
    /// built-in one, for the choreo engine; it must have been built with
    /// the model that dances.
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
}

impl SessionArgs {
    /// A session with the files read (their errors name them).
    pub fn session(&self) -> anyhow::Result<Session> {
        let model = self.model.as_deref().map(ModelFile::load).transpose()?;
        let library = self.library.as_deref().map(Library::load).transpose()?;
        Ok(Session::with_files(model, library))
    }
}
