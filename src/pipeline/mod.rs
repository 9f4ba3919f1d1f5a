//! Song to dance: the stages run in order for the front ends (the command
//! line and the Python module).
//!
//! [`dance_song`] decodes and analyses a song ([`crate::features`]), picks
//! a style ([`crate::hearing`]), lets the embedded model dance it
//! ([`crate::model::Dancer`]), with the [`Engine::Choreo`] engine composes
//! the dance from captured bars guided by the model's
//! ([`crate::choreo`]), places the dance in the room
//! ([`crate::motion::target`]) and retargets it onto a fitted armature
//! ([`crate::retarget`]), sampled at the chosen frame rate, its feet held
//! where they stand unless [`Options::foot_lock`] is off. The result, a
//! [`Dance`], renders to glTF or BVH with [`Dance::render`].

pub mod engine;
pub mod looped;
mod page;
pub mod session;

pub use engine::Engine;
pub use looped::Loop;
pub use session::Session;

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::audio::{self, Audio, SAMPLE_RATE};
use crate::character::{Character, Humanoid, Rig};
use crate::choreo::{self, LibraryError, Settings};
use crate::export::{self, ExportError, File, Metadata, resample::FRAME_RATES};
use crate::features::{Analysis, FPS, SongError, analyze, analyze_file};
use crate::hearing::bars::Bars;
use crate::hearing::{self, Choice, Guess};
use crate::model::ModelError;
use crate::motion::{Style, target::world_joints};
use crate::retarget::travel::{self, Travel};
use crate::retarget::{
    Armature, Motion, RetargetError, armature::DANCER_HEIGHT, onto::NodeClip, plant_feet, solve,
};
use crate::skeleton::{Clip, JOINTS};

/// What to make of a song.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The style to dance, or `None` to pick one from the music
    /// ([`hearing::choose_among`]).
    pub style: Option<Style>,
    /// Picks one of the model's dances to the song: the same seed gives the
    /// same dance.
    pub seed: u64,
    /// Frames per second of the result: 25 (the model's) or 24, 30, 60.
    pub fps: u32,
    /// Where in the song the dance starts, in seconds.
    pub start: f64,
    /// How many seconds to dance, or `None` for the rest of the song.
    pub duration: Option<f64>,
    /// Which engine makes the dance.
    pub engine: Engine,
    /// Hold the feet in place while they stand on the floor
    /// ([`crate::retarget::plant_feet`]).
    pub foot_lock: bool,
    /// Make a loop of this many bars ([`crate::choreo::cycle`]) starting at
    /// the downbeat nearest [`Options::start`], rather than dance the song.
    pub loop_bars: Option<usize>,
    /// The animation's name in the files, or `None` for the song's title
    /// and the style ([`clip_name`]).
    pub clip_name: Option<String>,
    /// Where the travel goes: on the hips, a root bone or nowhere.
    pub travel: Travel,
}

impl Default for Options {
    /// Style from the music, seed 0, 25 fps, the whole song, the default
    /// engine, feet locked.
    fn default() -> Self {
        Options {
            style: None,
            seed: 0,
            fps: 25,
            start: 0.0,
            duration: None,
            engine: Engine::default(),
            foot_lock: true,
            loop_bars: None,
            clip_name: None,
            travel: Travel::Hips,
        }
    }
}

/// The stages of [`dance_song`], in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Decoding the song and analysing the music.
    Listen,
    /// The model dancing the song.
    Synthesise,
    /// Composing the dance from captured bars ([`Engine::Choreo`] only).
    Choreograph,
    /// Fitting the armature and solving its rotations.
    Retarget,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; 4] = [
        Stage::Listen,
        Stage::Synthesise,
        Stage::Choreograph,
        Stage::Retarget,
    ];

    /// What the stage does, for a progress display.
    pub fn label(self) -> &'static str {
        match self {
            Stage::Listen => "decoding and analysing the music",
            Stage::Synthesise => "dancing",
            Stage::Choreograph => "composing the dance from captured bars",
            Stage::Retarget => "retargeting onto the armature",
        }
    }
}

/// Why a song could not be danced.
#[derive(Debug, thiserror::Error)]
pub enum DanceError {
    /// The song could not be decoded or analysed.
    #[error(transparent)]
    Song(#[from] SongError),
    /// The options do not fit the song or each other.
    #[error("{0}")]
    Options(String),
    /// The music has no beat to dance to (silence, or no rhythm at all).
    #[error("{}: no beat to dance to (is the song silent?)", .0.display())]
    NoBeat(PathBuf),
    /// The model could not be loaded.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The unit library could not be read or used.
    #[error(transparent)]
    Library(#[from] LibraryError),
    /// The dance could not be retargeted.
    #[error(transparent)]
    Retarget(#[from] RetargetError),
    /// The loop could not be made.
    #[error(transparent)]
    Loop(#[from] choreo::cycle::CycleError),
    /// The model and the unit library share no style to dance.
    #[error(
        "the model ({model}) and the unit library ({library}) have no style in common: build the library with this model"
    )]
    NoStyle {
        /// The model's styles.
        model: String,
        /// The library's styles.
        library: String,
    },
}

/// A song's dance on an armature, ready to export.
#[derive(Debug, Clone)]
pub struct Dance {
    /// The song it dances to.
    pub song: PathBuf,
    /// Seconds of music danced.
    pub duration: f64,
    /// The music's tempo by the beat tracker, BPM (0 when it has no beat).
    pub tempo: f64,
    /// The tempo the dance keeps, the one a dancer counts
    /// ([`crate::hearing::count`]): the tracker's, or half of it, or the
    /// beat tracked again at the metre's tempo.
    pub dance_tempo: f64,
    /// Why the dance tempo differs from the tracker's, when it does.
    pub tempo_reason: Option<String>,
    /// The metre heard in the music, if it is long enough for one.
    pub metre: Option<crate::hearing::metre::Metre>,
    /// Beats found in the danced music.
    pub beats: usize,
    /// The bars the dance was danced to (frames of the danced music at
    /// [`crate::features::FPS`]).
    pub bars: Bars,
    /// The style danced.
    pub style: Style,
    /// Why this style: how sure the classifier was, or that it was asked
    /// for.
    pub style_reason: String,
    /// The classifier's probability for each offered style, the danced one
    /// first; empty when the style was asked for or picked by rules.
    pub style_guesses: Vec<Guess>,
    /// False when the classifier's guess says little (music too short, or
    /// unlike every song it learned from); the reason says why.
    pub style_sure: bool,
    /// The seed the dance was made with.
    pub seed: u64,
    /// The engine that made it.
    pub engine: Engine,
    /// The dancer's skeleton, fitted to the dance.
    pub armature: Armature,
    /// The animation at the chosen frame rate.
    pub clip: Clip,
    /// What the exported files say about the dance.
    pub meta: Metadata,
    /// The loop, when the dance is one.
    pub looped: Option<Loop>,
    /// Where the files put the travel ([`Dance::clip`] keeps it on the
    /// hips).
    pub travel: Travel,
}

impl Dance {
    /// Frames of the animation.
    pub fn frames(&self) -> usize {
        self.clip.poses.len()
    }

    /// The files `path` needs, in the format its extension names (`.glb`,
    /// `.gltf` with its `.bin`, `.bvh`, `.html`), rendered but not written.
    pub fn render(&self, path: &Path) -> Result<Vec<File>, ExportError> {
        if export::Format::from_path(path)? == export::Format::Html {
            return Ok(vec![self.page(path)?]);
        }
        let (clip, meta) = self.exported();
        export::render(path, &self.armature, &clip, &meta)
    }

    /// The clip and metadata the files hold: with the travel taken off the
    /// hips for a root bone or for none ([`crate::retarget::travel`]).
    pub(crate) fn exported(&self) -> (Cow<'_, Clip>, Cow<'_, Metadata>) {
        let Some(smoothing) = self.travel.smoothing() else {
            return (Cow::Borrowed(&self.clip), Cow::Borrowed(&self.meta));
        };
        let track = travel::track(&self.armature, &self.clip, smoothing, self.looped.is_some());
        let clip = travel::without(&self.clip, &track);
        let meta = Metadata {
            root: (self.travel == Travel::Root).then_some(track),
            ..self.meta.clone()
        };
        (Cow::Owned(clip), Cow::Owned(meta))
    }

    /// The file `path` that holds `character`'s own file with this dance
    /// added as an animation (`.glb`, or `.vrm` for a VRM character), or a
    /// page (`.html`) with that character dancing, rendered but not written.
    /// Never the character's own file.
    pub fn render_on(&self, character: &Character, path: &Path) -> Result<Vec<File>, ExportError> {
        if crate::output::same_file(path, &character.path) {
            return Err(ExportError::OverCharacter(path.to_path_buf()));
        }
        if export::Format::from_path(path).ok() == Some(export::Format::Html) {
            return Ok(vec![self.page_on(character, path)?]);
        }
        if !character.can_write(path) {
            return Err(ExportError::CharacterFormat(path.to_path_buf()));
        }
        Ok(vec![File {
            path: path.to_path_buf(),
            bytes: self.on_character(character)?,
        }])
    }

    /// `character`'s file with this dance added as an animation, as binary
    /// glTF.
    fn on_character(&self, character: &Character) -> Result<Vec<u8>, ExportError> {
        let clip = self
            .onto(&character.rig, &character.humanoid)
            .ok_or_else(|| ExportError::CharacterNoRoot(character.path.clone()))?;
        export::character::glb(&character.document, &clip, self.animation_name())
    }

    /// The dance on a character's rig, its humanoid found: the loop's round
    /// for a loop, the travel where [`Options::travel`] puts it. None when
    /// the travel goes on a root bone and the rig has none above its hips
    /// ([`travel::character_root`]).
    pub fn onto(&self, rig: &Rig, humanoid: &Humanoid) -> Option<NodeClip> {
        let root = match self.travel {
            Travel::Root => Some(travel::character_root(rig, humanoid)?),
            _ => None,
        };
        // Onto the character as danced; then the travel taken off the body
        // as a whole, so that the feet held on its legs stay held.
        let onto = |clip: &Clip, contacts| {
            let danced = crate::retarget::onto::retarget(&self.armature, clip, contacts, rig, humanoid);
            match self.travel.smoothing() {
                None => danced,
                Some(smoothing) => {
                    let track = travel::track(&self.armature, clip, smoothing, false);
                    travel::without_on(&danced, &track, &self.armature, rig, humanoid, root)
                }
            }
        };
        Some(match &self.looped {
            None => onto(&self.clip, self.meta.contacts.as_ref()),
            Some(looped) => {
                let (rounds, contacts) = looped.rounds();
                looped.node_clip(&onto(rounds, contacts))
            }
        })
    }

    /// The loop's music as the file `path` (a `.wav`), when the dance is a
    /// loop.
    pub fn loop_music(&self, path: &Path) -> Result<Option<File>, ExportError> {
        let Some(looped) = &self.looped else {
            return Ok(None);
        };
        Ok(Some(File {
            path: path.to_path_buf(),
            bytes: looped.wav()?,
        }))
    }

    /// The name of the dance's animation in the files we write.
    fn animation_name(&self) -> &str {
        self.meta.name.as_deref().unwrap_or("dance")
    }

    /// The 21 joints of the animated armature per frame, in metres in glTF's
    /// axes (+Y up, the dancer starting at the origin facing +Z): where the
    /// exported file puts them.
    pub fn joints(&self) -> Vec<[Vec3; JOINTS]> {
        (0..self.frames())
            .map(|i| {
                self.armature
                    .marker_positions(&self.armature.pose_globals(&self.clip.poses[i]))
            })
            .collect()
    }
}

/// Dances a song file: every stage, calling `progress` as each one starts.
/// Reads the model for this one song; to dance many, use a [`Session`].
pub fn dance_song(
    path: &Path,
    options: &Options,
    progress: &mut dyn FnMut(Stage),
) -> Result<Dance, DanceError> {
    Session::new().dance(path, options, progress)
}

/// [`dance_song`] with the dancers of `session` ([`Session::dance`]).
fn dance_in(
    session: &Session,
    path: &Path,
    options: &Options,
    progress: &mut dyn FnMut(Stage),
) -> Result<Dance, DanceError> {
    check(options)?;
    progress(Stage::Listen);
    let (audio, analysis) = listen(path, options)?;
    if analysis.beats.is_empty() {
        return Err(DanceError::NoBeat(path.to_path_buf()));
    }
    let heard = hearing::metre::metre(&analysis);
    let choice = match options.style {
        Some(style) => Choice::asked(style),
        None => {
            let offered = session.styles(options.engine)?;
            if offered.is_empty() {
                let names = |styles: Vec<Style>| {
                    styles
                        .iter()
                        .map(|s| s.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                return Err(DanceError::NoStyle {
                    model: names(session.model()?.header.style_list()),
                    library: names(session.library()?.styles()),
                });
            }
            let metres: Vec<(Style, usize)> = offered
                .into_iter()
                .map(|s| match options.engine {
                    Engine::Choreo => session.library().map(|l| (s, l.beats_per_bar(s))),
                    Engine::Model => Ok((s, s.default_beats_per_bar())),
                })
                .collect::<Result<_, _>>()?;
            hearing::choose_among(&analysis, heard, &metres)
        }
    };
    let beats_per_bar = match options.engine {
        Engine::Choreo => session.library()?.beats_per_bar(choice.style),
        Engine::Model => choice.style.default_beats_per_bar(),
    };
    let count = hearing::count::count(&analysis, heard, Some(choice.style));
    let bars = count.bars(&analysis, beats_per_bar);
    progress(Stage::Synthesise);
    let dancer = session.dancer(choice.style)?;
    let (targets, cycle) = match (options.engine, options.loop_bars) {
        // check() refuses a loop of the model's own dance.
        (Engine::Model, _) => (dancer.dance(&analysis, options.seed), None),
        (Engine::Choreo, None) => {
            progress(Stage::Choreograph);
            let library = session.library()?;
            let settings = Settings::default();
            let dance = choreo::for_song(library, dancer, &analysis, &bars, options.seed, &settings)?;
            (dance.targets, None)
        }
        (Engine::Choreo, Some(loop_bars)) => {
            progress(Stage::Choreograph);
            let library = session.library()?;
            let near = options.start * FPS;
            let settings = Settings::default();
            let cycle = choreo::cycle::for_song(
                library, dancer, &analysis, &bars, options.seed, &settings, loop_bars, near,
            )?;
            (choreo::cycle::played(&cycle.targets, choreo::cycle::ROUNDS), Some(cycle))
        }
    };
    progress(Stage::Retarget);
    let joints = world_joints(&targets, Default::default());
    let motion = Motion::from_body_joints(&joints, FPS as f32).facing_plus_z();
    let armature = Armature::fit(&motion, DANCER_HEIGHT)?;
    let clip = solve(&armature, &motion)?;
    // A loop's round becomes a whole number of frames at the rate asked.
    let round = cycle
        .as_ref()
        .map(|c| ((c.length / FPS * f64::from(options.fps)).round() as usize).max(1));
    let fps = match (&cycle, round) {
        (Some(c), Some(n)) => (FPS * n as f64 / c.targets.len() as f64) as f32,
        _ => options.fps as f32,
    };
    let clip = export::resample::resample(&clip, fps).map_err(|e| DanceError::Options(e.to_string()))?;
    let (clip, contacts) = if options.foot_lock {
        let (locked, contacts) = plant_feet(&armature, &clip);
        (locked, Some(contacts))
    } else {
        (clip, None)
    };
    let looped = match (&cycle, round) {
        (Some(c), Some(frames)) => Some(Loop {
            bars: c.placed.len(),
            first_bar: c.first_bar + 1,
            downbeats: c
                .placed
                .iter()
                .map(|p| (p.start - c.start) / FPS)
                .collect(),
            start: c.start / FPS,
            seconds: c.length / FPS,
            music: music_of(audio.as_ref(), c.start / FPS, c.length / FPS),
            rounds: clip.clone(),
            contacts: contacts.clone(),
            frames,
        }),
        _ => None,
    };
    let (clip, contacts) = match &looped {
        Some(l) => (l.clip(&clip), l.contacts()),
        None => (clip, contacts),
    };
    let name = match &options.clip_name {
        Some(name) => name.clone(),
        None => clip_name(path, choice.style, looped.is_some()),
    };
    let meta = Metadata {
        name: Some(name),
        song: path.file_name().map(|s| s.to_string_lossy().into_owned()),
        style: Some(choice.style.name().to_string()),
        audio_offset: looped.as_ref().map_or(options.start, |l| l.start),
        contacts,
        root: None,
    };
    Ok(Dance {
        song: path.to_path_buf(),
        duration: looped.as_ref().map_or(analysis.duration, |l| l.seconds),
        tempo: analysis.tempo,
        dance_tempo: count.tempo,
        tempo_reason: count.reason.clone(),
        metre: count.metre,
        beats: analysis.beats.len(),
        bars,
        style: choice.style,
        style_reason: choice.reason,
        style_guesses: choice.guesses,
        style_sure: choice.sure,
        seed: options.seed,
        engine: options.engine,
        armature,
        clip,
        meta,
        looped,
        travel: options.travel,
    })
}

/// The animation's name for a dance of the song at `path` in `style`: the
/// song's title tag (else its file name) and the style, as in "Moon River -
/// waltz", with `-loop` at the end of a loop's (game engines such as Godot
/// loop an animation so named). No brackets: Godot's importer drops them.
pub fn clip_name(path: &Path, style: Style, looped: bool) -> String {
    let title = crate::audio::tags::read(path).title.filter(|t| !t.trim().is_empty());
    let title = title.unwrap_or_else(|| {
        path.file_stem()
            .map_or_else(|| "dance".into(), |s| s.to_string_lossy().into_owned())
    });
    let suffix = if looped { "-loop" } else { "" };
    format!("{} - {}{suffix}", title.trim(), style.name())
}

/// Where a loop's music goes beside the dance written to `main`: the same
/// name with `.wav` (none for a page, which holds it).
pub fn loop_music_path(main: &Path) -> Option<PathBuf> {
    (export::Format::from_path(main).ok() != Some(export::Format::Html)).then(|| main.with_extension("wav"))
}

/// The samples of `audio` over `seconds` from `start` (the song's, at
/// [`SAMPLE_RATE`]).
fn music_of(audio: Option<&Audio>, start: f64, seconds: f64) -> Vec<f32> {
    let Some(audio) = audio else {
        return Vec::new();
    };
    let rate = f64::from(SAMPLE_RATE);
    let from = ((start * rate).round() as usize).min(audio.samples.len());
    let to = (from + (seconds * rate).round() as usize).min(audio.samples.len());
    audio.samples[from..to].to_vec()
}

/// Checks the options that do not depend on the song.
fn check(options: &Options) -> Result<(), DanceError> {
    if !FRAME_RATES.contains(&options.fps) {
        return Err(DanceError::Options(format!(
            "frame rate {} is not one of {FRAME_RATES:?}",
            options.fps
        )));
    }
    if !(options.start.is_finite() && options.start >= 0.0) {
        return Err(DanceError::Options(format!(
            "the start ({} s) must be a number of seconds, 0 or more",
            options.start
        )));
    }
    if let Some(d) = options.duration
        && !(d.is_finite() && d > 0.0)
    {
        return Err(DanceError::Options(format!(
            "the duration ({d} s) must be a positive number of seconds"
        )));
    }
    if options.clip_name.as_ref().is_some_and(|n| n.trim().is_empty()) {
        return Err(DanceError::Options("the animation's name (--clip-name) is empty".into()));
    }
    if let Some(bars) = options.loop_bars {
        choreo::cycle::check_bars(bars)?;
        if options.duration.is_some() {
            return Err(DanceError::Options(
                "a loop lasts its bars: give --loop or --duration, not both".into(),
            ));
        }
        if options.engine == Engine::Model {
            return Err(DanceError::Options(
                "a loop is composed from captured bars: use the choreo engine".into(),
            ));
        }
    }
    Ok(())
}

/// Decodes and analyses the part of the song the options ask for (the
/// whole song for a loop, with its samples, which the loop's music comes
/// from).
fn listen(path: &Path, options: &Options) -> Result<(Option<Audio>, Analysis), DanceError> {
    if options.loop_bars.is_some() {
        let (audio, analysis) = analyze_file(path)?;
        return Ok((Some(audio), analysis));
    }
    if options.start == 0.0 && options.duration.is_none() {
        // The whole song: analysis runs while it decodes.
        return Ok((None, analyze_file(path)?.1));
    }
    let song = audio::load(path).map_err(SongError::from)?;
    let rate = f64::from(SAMPLE_RATE);
    let total = song.duration();
    if options.start >= total {
        return Err(DanceError::Options(format!(
            "{}: the start ({} s) is past the end of the song ({total:.2} s)",
            path.display(),
            options.start
        )));
    }
    let from = (options.start * rate).round() as usize;
    let to = options.duration.map_or(song.samples.len(), |d| {
        (from + (d * rate).round() as usize).min(song.samples.len())
    });
    let excerpt = Audio::from_samples(song.samples[from..to].to_vec());
    drop(song);
    let analysis = analyze(&excerpt).map_err(|source| {
        DanceError::Song(SongError::Features {
            path: path.to_path_buf(),
            source,
        })
    })?;
    Ok((None, analysis))
}
