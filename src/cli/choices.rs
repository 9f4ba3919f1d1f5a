//! What `dance2gltf SONG` and `dance2gltf batch` both ask of each dance:
//! style, seed, engine, frame rate, the feet, the model and unit library
//! to dance with, and for games a loop and where the travel goes.

use std::path::PathBuf;

use super::parse_fps;
use crate::choreo::Library;
use crate::model::ModelFile;
use crate::motion::Style;
use crate::pipeline::{Engine, Options, Session};

/// The dance options both commands share.
#[derive(Debug, Clone, clap::Args)]
pub struct DanceChoices {
    /// Dance style: auto (from the song's rhythm, by a classifier learned
    /// from the dataset's songs; the summary says how sure), or one the model
    /// and library offer (the built-in ones: waltz, tango, cha-cha and
    /// rumba; `dance2gltf styles` lists them).
    #[arg(long, default_value = "auto")]
    pub style: String,
    /// Picks one of the dances to a song: the same seed gives the same
    /// files (default 0; with --plan, the seed of the bars danced again,
    /// by default one past the plan's largest).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Which engine makes the dance: choreo (bars of captured dances
    /// composed to the song's bars, guided by the model) or model (the
    /// LSTM-autoencoder's own dance).
    #[arg(long, default_value = "choreo")]
    pub engine: String,
    /// Frames per second: 25 (the model's) or 24, 30, 60 (resampled).
    #[arg(long, default_value_t = 25, value_parser = parse_fps)]
    pub fps: u32,
    /// Leave the feet as the dance moves them instead of holding them in
    /// place while they stand on the floor.
    #[arg(long)]
    pub no_foot_lock: bool,
    /// A model file (from `dance2gltf train`) in place of the built-in
    /// model.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// A unit library (from `dance2gltf build-library`) in place of the
    /// built-in one, for the choreo engine; it must have been built with
    /// the model that dances.
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
    /// Make a loop for games: BARS whole bars (2, 4, 8, 16 or 32; 8 when
    /// not given) from the downbeat nearest --start, ending where it began;
    /// the music of the same bars is written beside it (.wav).
    #[arg(long = "loop", value_name = "BARS", num_args = 0..=1, default_missing_value = "8")]
    pub loop_bars: Option<usize>,
    /// Where the travel goes: hips (as danced), root (a root bone at the
    /// floor under the hips carries the travel and the heading, for game
    /// engines' root motion) or in-place (the dance on the spot).
    #[arg(long, value_name = "WHERE", default_value = "hips")]
    pub root_motion: String,
}

impl DanceChoices {
    /// The pipeline's options for the whole song.
    pub fn options(&self) -> anyhow::Result<Options> {
        Ok(Options {
            style: parse_style(&self.style)?,
            seed: self.seed.unwrap_or(0),
            fps: self.fps,
            engine: parse_engine(&self.engine)?,
            foot_lock: !self.no_foot_lock,
            loop_bars: self.loop_bars,
            travel: parse_travel(&self.root_motion)?,
            ..Options::default()
        })
    }

    /// A session with the model and library files read (their errors name
    /// them), checked to offer the style asked for.
    pub fn session(&self) -> anyhow::Result<Session> {
        let model = self.model.as_deref().map(ModelFile::load).transpose()?;
        let library = self.library.as_deref().map(Library::load).transpose()?;
        let session = Session::with_files(model, library);
        if let Some(style) = parse_style(&self.style)? {
            session.check_style(style, parse_engine(&self.engine)?)?;
        }
        Ok(session)
    }
}

/// The engine an `--engine` value names.
pub fn parse_engine(name: &str) -> anyhow::Result<Engine> {
    name.parse().map_err(|_| {
        anyhow::anyhow!(
            "unknown engine {name:?}: use {}",
            Engine::names().join(" or ")
        )
    })
}

/// The style a `--style` value asks for: `None` for `auto`.
fn parse_style(name: &str) -> anyhow::Result<Option<Style>> {
    match name {
        "auto" => Ok(None),
        name => Ok(Some(Style::new(name)?)),
    }
}

/// The travel a `--root-motion` value names.
fn parse_travel(name: &str) -> anyhow::Result<crate::retarget::travel::Travel> {
    use crate::retarget::travel::Travel;
    name.parse().map_err(|_| {
        anyhow::anyhow!(
            "unknown --root-motion {name:?}: use {}",
            Travel::names().join(", ")
        )
    })
}
