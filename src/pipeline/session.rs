//! Many songs danced with what the pipeline loads once: a [`Session`].
//!
//! Dancing a song needs a model (the embedded one, or a model file of one's
//! own: [`Session::with_files`]), read into a [`Dancer`] for the style
//! danced, and for the [`super::Engine::Choreo`] engine a unit library (the
//! embedded one, [`Library::embedded`], read once per process, or one's
//! own).
//! [`super::dance_song`] reads the model anew for its one song; a session
//! keeps each style's dancer from the first song of that style on, so a
//! folder of songs reads the model at most once a style, whatever the number
//! of songs. A session is shared by reference across threads: each song's
//! work is its own, the dancers are only read.

use std::path::Path;
use std::sync::OnceLock;

use crate::choreo::Library;
use crate::model::{Dancer, ModelFile};
use crate::motion::Style;

use super::{Dance, DanceError, Options, Stage};

/// The dancers and the unit library kept for the songs danced with it.
#[derive(Debug, Default)]
pub struct Session {
    /// One dancer per style, in [`Style::ALL`]'s order, made on first use.
    dancers: [OnceLock<Dancer>; Style::ALL.len()],
    /// The model the dancers come from; `None` for the embedded one.
    model: Option<ModelFile>,
    /// The unit library; `None` for the embedded one.
    library: Option<Library>,
}

impl Session {
    /// A session with the embedded model and unit library that has read
    /// nothing yet: the first song of each style reads the model.
    pub fn new() -> Session {
        Session::default()
    }

    /// A session dancing with `model` and `library` in place of the
    /// embedded ones (`None` keeps the embedded one). A library works only
    /// with the model it was built with: the choreography refuses a pair
    /// that does not belong together, and each style needs a model trained
    /// on it and a library with units of it.
    pub fn with_files(model: Option<ModelFile>, library: Option<Library>) -> Session {
        Session {
            model,
            library,
            ..Session::default()
        }
    }

    /// The unit library the choreography composes from.
    pub fn library(&self) -> Result<&Library, DanceError> {
        match &self.library {
            Some(library) => Ok(library),
            None => Ok(Library::embedded()?),
        }
    }

    /// The model's dancer of `style`, made on the first call for that style
    /// and kept.
    pub fn dancer(&self, style: Style) -> Result<&Dancer, DanceError> {
        let index = Style::ALL.iter().position(|&s| s == style).unwrap_or(0);
        let slot = &self.dancers[index];
        if let Some(dancer) = slot.get() {
            return Ok(dancer);
        }
        // Two threads meeting an empty slot both read the model; one
        // dancer is kept. Reading is quick and the dancers are equal.
        let dancer = match &self.model {
            Some(model) => Dancer::new(model.clone(), style)?,
            None => Dancer::embedded(style)?,
        };
        Ok(slot.get_or_init(|| dancer))
    }

    /// Reads the unit library now rather than with the first song, so that
    /// a batch fails at once when it cannot be read and the first song's
    /// time is its own.
    pub fn preload_library(&self) -> Result<(), DanceError> {
        self.library()?;
        Ok(())
    }

    /// Dances a song file as [`super::dance_song`] does, with this
    /// session's dancers: every stage, calling `progress` as each one
    /// starts.
    pub fn dance(
        &self,
        path: &Path,
        options: &Options,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Dance, DanceError> {
        super::dance_in(self, path, options, progress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_style_is_read_once_and_kept() {
        let session = Session::new();
        let first: *const Dancer = session.dancer(Style::Tango).unwrap();
        let again: *const Dancer = session.dancer(Style::Tango).unwrap();
        assert_eq!(first, again, "the second call gives the kept dancer");
        assert_eq!(session.dancer(Style::Tango).unwrap().style(), Style::Tango);
        assert_eq!(session.dancer(Style::Waltz).unwrap().style(), Style::Waltz);
    }

    #[test]
    fn a_session_is_shared_across_threads() {
        fn shared<T: Send + Sync>() {}
        shared::<Session>();
    }
}
