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
use crate::model::config::STYLE_DIMS;
use crate::model::{Dancer, ModelFile};
use crate::motion::Style;

use super::{Dance, DanceError, Engine, Options, Stage};

/// The dancers and the unit library kept for the songs danced with it.
#[derive(Debug, Default)]
pub struct Session {
    /// One dancer per style of the model, at the style's one-hot position,
    /// made on first use.
    dancers: [OnceLock<Dancer>; STYLE_DIMS],
    /// The model the dancers come from; `None` for the embedded one, read
    /// into [`Session::embedded`] on first use.
    model: Option<ModelFile>,
    embedded: OnceLock<ModelFile>,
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

    /// The model the dancers come from.
    pub fn model(&self) -> Result<&ModelFile, DanceError> {
        if let Some(model) = &self.model {
            return Ok(model);
        }
        if let Some(model) = self.embedded.get() {
            return Ok(model);
        }
        // Two threads meeting it unread both read it; one copy is kept.
        let model = crate::model::weights::pretrained()?;
        Ok(self.embedded.get_or_init(|| model))
    }

    /// The model's dancer of `style`, made on the first call for that style
    /// and kept.
    pub fn dancer(&self, style: Style) -> Result<&Dancer, DanceError> {
        let model = self.model()?;
        let index = model.header.slot(style).unwrap_or(0);
        let kept = &self.dancers[index.min(STYLE_DIMS - 1)];
        if let Some(dancer) = kept.get().filter(|d| d.style() == style) {
            return Ok(dancer);
        }
        // A style the model lacks fails here, with the styles it knows.
        let dancer = Dancer::new(model.clone(), style)?;
        Ok(kept.get_or_init(|| dancer))
    }

    /// The styles this session can dance with `engine`: those of the model,
    /// and for the choreography those the unit library also has units of.
    pub fn styles(&self, engine: Engine) -> Result<Vec<Style>, DanceError> {
        let mut styles = self.model()?.header.style_list();
        if engine == Engine::Choreo {
            let library = self.library()?.styles();
            styles.retain(|s| library.contains(s));
        }
        styles.sort();
        Ok(styles)
    }

    /// Checks that this session can dance `style` with `engine` (the model
    /// dances it and, for the choreography, the library was built with the
    /// model and has units of it), so that a command fails before any song
    /// when it cannot.
    pub fn check_style(&self, style: Style, engine: Engine) -> Result<(), DanceError> {
        let dancer = self.dancer(style)?;
        if engine == Engine::Choreo {
            let library = self.library()?;
            library.check_model(dancer.model())?;
            if library.of_style(style).is_empty() {
                return Err(library.no_style(style).into());
            }
        }
        Ok(())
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
        let first: *const Dancer = session.dancer(Style::TANGO).unwrap();
        let again: *const Dancer = session.dancer(Style::TANGO).unwrap();
        assert_eq!(first, again, "the second call gives the kept dancer");
        assert_eq!(session.dancer(Style::TANGO).unwrap().style(), Style::TANGO);
        assert_eq!(session.dancer(Style::WALTZ).unwrap().style(), Style::WALTZ);
    }

    #[test]
    fn a_session_is_shared_across_threads() {
        fn shared<T: Send + Sync>() {}
        shared::<Session>();
    }
}
