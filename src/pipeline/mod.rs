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
//! [`Dance`], renders to glTF or BVH with [`Dance::render`]. Given a plan
//! ([`Options::plan`], [`plan`]) it dances that instead, without listening to
//! a song the plan knows, its bars marked again composed anew between the
//! bars it keeps.

pub mod engine;
pub mod looped;
mod page;
pub mod plan;
pub mod session;

pub use engine::Engine;
pub use looped::Loop;
pub use plan::Plan;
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
use crate::motion::Style;
use crate::motion::root;
use crate::motion::target::{POSE_DIMS, Target, place, pose, root_motion, world_joints};
use crate::retarget::travel::{self, Travel};
use crate::retarget::{
    Armature, Motion, RetargetError, armature::DANCER_HEIGHT, onto::NodeClip, plant_feet, solve,
};
use crate::skeleton::{Clip, JOINTS, Joints};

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
    /// Dance this plan ([`plan`]) rather than compose one: its bars marked
    /// again composed anew with [`Options::seed`], the others as they are.
    /// The plan fixes the style and the part of the song danced.
    pub plan: Option<Plan>,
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
            plan: None,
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
    /// The plan does not fit the song or the library.
    #[error(transparent)]
    Plan(#[from] choreo::plan::PlanError),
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
    /// The dance's plan (the choreography's bars; none for the model's own
    /// dance and for loops).
    pub plan: Option<Plan>,
    /// The bars of the plan danced again (from 1), when it was danced from
    /// one with bars marked again.
    pub redanced: Vec<usize>,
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
        let glb = self.on_character(character)?;
        let bytes = if export::Format::from_path(path).ok() == Some(export::Format::Fbx) {
            export::fbx::from_glb(&glb)?
        } else {
            glb
        };
        Ok(vec![File {
            path: path.to_path_buf(),
            bytes,
        }])
    }

    /// `character`'s file with this dance added as an animation, as binary
    /// glTF.
    fn on_character(&self, character: &Character) -> Result<Vec<u8>, ExportError> {
        let clip = self
            .onto(&character.rig, &character.humanoid)
            .ok_or_else(|| ExportError::CharacterNoRoot(character.path.clone()))?;
        export::character::glb(
            &character.document,
            &clip,
            self.animation_name(),
            self.meta.plan.as_ref(),
        )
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
            let danced = crate::retarget::onto::retarget(
                &self.armature,
                clip,
                contacts,
                rig,
                humanoid,
                crate::retarget::onto::Follow::Directions,
            );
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
    if let Some(plan) = &options.plan {
        return dance_plan(session, path, options, plan, progress);
    }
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
    let (targets, cycle, bars_planned) = match (options.engine, options.loop_bars) {
        // check() refuses a loop of the model's own dance.
        (Engine::Model, _) => (dancer.dance(&analysis, options.seed), None, None),
        (Engine::Choreo, None) => {
            progress(Stage::Choreograph);
            let library = session.library()?;
            let settings = Settings::default();
            let dance =
                choreo::for_song(library, dancer, &analysis, &bars, options.seed, &settings)?;
            (dance.targets, None, Some(dance.plan))
        }
        (Engine::Choreo, Some(loop_bars)) => {
            progress(Stage::Choreograph);
            let library = session.library()?;
            let near = options.start * FPS;
            let settings = Settings::default();
            let cycle = choreo::cycle::for_song(
                library,
                dancer,
                &analysis,
                &bars,
                options.seed,
                &settings,
                loop_bars,
                near,
            )?;
            (
                choreo::cycle::played(&cycle.targets, choreo::cycle::ROUNDS),
                Some(cycle),
                None,
            )
        }
    };
    let style = choice.style;
    let heard = plan::Heard::of(&analysis, &count, bars, choice);
    let plan = match bars_planned {
        Some(bars) => Some(Plan {
            format: plan::FORMAT.into(),
            version: plan::VERSION,
            song: song_mark(path, options, analysis.frames())?,
            heard: heard.clone(),
            style,
            beats_per_bar,
            bars,
        }),
        None => None,
    };
    let danced = Danced {
        style,
        heard,
        targets,
        cycle,
        audio,
        plan,
        kept: None,
    };
    finish(path, options, danced, progress)
}

/// What the stages before retargeting made of a song.
struct Danced {
    style: Style,
    heard: plan::Heard,
    targets: Vec<Target>,
    cycle: Option<choreo::cycle::Cycle>,
    audio: Option<Audio>,
    plan: Option<Plan>,
    /// For bars danced again: the dance before, whose room and armature the
    /// new dance keeps.
    kept: Option<Vec<Target>>,
}

/// Dances `plan` to the song at `path`: the plan's bars as they are, those
/// marked again composed anew with the options' seed.
fn dance_plan(
    session: &Session,
    path: &Path,
    options: &Options,
    plan: &Plan,
    progress: &mut dyn FnMut(Stage),
) -> Result<Dance, DanceError> {
    progress(Stage::Listen);
    let library = session.library()?;
    let settings = Settings::default();
    choreo::plan::check(library, plan.style, plan.beats_per_bar, &plan.bars)?;
    let units = choreo::StyleUnits::new(library, plan.style, &settings)?;
    let sha256 = fingerprint(path)?;
    let same = sha256 == plan.song.sha256;
    let heard = if same {
        plan.heard.clone()
    } else {
        hear_plan(path, plan)?
    };
    check_bars(library, &units, plan, &heard, (!same).then_some(path))?;
    let frames = plan.song.frames;
    // The bars cover the frames (the last bar ends at or past the song's
    // end): a plan claiming more frames is not danced, nor allocated.
    let end = plan.bars.last().map_or(0.0, |b| b.beats[b.beats.len() - 1]);
    if frames == 0 || frames as f64 > end + 1.0 {
        return Err(DanceError::Plan(choreo::plan::PlanError::Bar {
            bar: plan.bars.len(),
            why: format!("the plan's song has {frames} frames, its bars end at frame {end:.0}"),
        }));
    }
    progress(Stage::Choreograph);
    let danced = choreo::plan::render(library, &plan.bars, frames, &settings);
    let bars = choreo::plan::again(library, &units, &plan.bars, &settings, options.seed)?;
    // With bars danced again, the dance of the plan as it was is kept: the
    // new bars are made from it and keep its room and armature.
    let (targets, kept) = if plan.bars.iter().any(|b| b.again) {
        let mut targets =
            choreo::plan::render_again(library, &plan.bars, &bars, &settings, &danced);
        keep_the_room(&danced, &mut targets);
        (targets, Some(danced))
    } else {
        (danced, None)
    };
    let song = plan::SongMark {
        file: song_file_name(path),
        sha256,
        ..plan.song.clone()
    };
    let danced = Danced {
        style: plan.style,
        heard: heard.clone(),
        targets,
        cycle: None,
        audio: None,
        plan: Some(Plan {
            song,
            heard,
            bars,
            ..plan.clone()
        }),
        kept,
    };
    let options = Options {
        start: plan.song.start,
        duration: plan.song.duration,
        ..options.clone()
    };
    finish(path, &options, danced, progress)
}

/// What the song at `path` makes a dance hear, for a plan made for another
/// file.
fn hear_plan(path: &Path, plan: &Plan) -> Result<plan::Heard, DanceError> {
    let options = Options {
        start: plan.song.start,
        duration: plan.song.duration,
        style: Some(plan.style),
        ..Options::default()
    };
    let (_, analysis) = listen(path, &options)?;
    if analysis.beats.is_empty() {
        return Err(DanceError::NoBeat(path.to_path_buf()));
    }
    let heard = hearing::metre::metre(&analysis);
    let count = hearing::count::count(&analysis, heard, Some(plan.style));
    let bars = count.bars(&analysis, plan.beats_per_bar);
    Ok(plan::Heard::of(
        &analysis,
        &count,
        bars,
        Choice::asked(plan.style),
    ))
}

/// Checks that the plan's bars are the song's as `heard` (its bars at the
/// dance's beat): as many, each beat within half a frame.
fn check_bars(
    library: &choreo::Library,
    units: &choreo::StyleUnits,
    plan: &Plan,
    heard: &plan::Heard,
    other_file: Option<&Path>,
) -> Result<(), DanceError> {
    let slots = units.slots(library, &heard.bars);
    let misfit = |bar: usize, why: String| {
        let why = match other_file {
            Some(path) => format!("{} is not the plan's song: {why}", song_file_name(path)),
            None => why,
        };
        DanceError::Plan(choreo::plan::PlanError::Bar { bar, why })
    };
    for (i, (slot, bar)) in slots.iter().zip(&plan.bars).enumerate() {
        let off = slot
            .beats
            .iter()
            .zip(&bar.beats)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if off > 0.5 {
            return Err(misfit(
                i + 1,
                format!(
                    "the song's bar {} is {:.2} s to {:.2} s, the plan's {:.2} s to {:.2} s",
                    i + 1,
                    slot.start() / FPS,
                    slot.end() / FPS,
                    bar.beats[0] / FPS,
                    bar.beats[bar.beats.len() - 1] / FPS
                ),
            ));
        }
    }
    if other_file.is_some() && (heard.duration - plan.heard.duration).abs() > 1.0 / FPS {
        return Err(misfit(
            plan.bars.len(),
            format!(
                "the song is {:.2} s long, the plan's {:.2} s",
                heard.duration, plan.heard.duration
            ),
        ));
    }
    if slots.len() != plan.bars.len() {
        return Err(misfit(
            slots.len().min(plan.bars.len()) + 1,
            format!(
                "the song has {} bars ({:.2} s), the plan {}",
                slots.len(),
                heard.duration,
                plan.bars.len()
            ),
        ));
    }
    Ok(())
}

/// Bars danced again end where the dance before them did: over each run
/// of frames where `targets` differ from `kept` (the bars danced again), the
/// travel and the turns are bent ([`root::bend`]) so that they add up to
/// what `kept`'s did there. The bend grows from nothing over
/// [`BEND_EASE_FRAMES`] at each end, so the run joins the frames around it
/// without a change of speed, and goes where the feet are off the floor
/// ([`PLANTED_BEND`]), so a planted foot is not carried.
fn keep_the_room(kept: &[Target], targets: &mut [Target]) {
    let feet = crate::measure::feet::planted(&world_joints(targets, Default::default()));
    for (first, last) in differing(kept, targets) {
        // Frame `t`'s step and turn lead from `t - 1` to `t`: the run ends
        // where frame `last` stands.
        let old: Vec<_> = kept[first..=last].iter().map(root_motion).collect();
        let (turn, path) = root::travel(&old);
        let mut new: Vec<_> = targets[first..=last].iter().map(root_motion).collect();
        let n = new.len();
        let weight = |k: usize| {
            let u = ((k + 1).min(n - k) as f64 / (BEND_EASE_FRAMES + 1) as f64).min(1.0);
            let planted = feet[first + k].iter().filter(|&&p| p).count() as f64 / 2.0;
            u * u * (3.0 - 2.0 * u) * (1.0 - PLANTED_BEND * planted)
        };
        // Twice: the second takes out what rounding the first to f32 left.
        root::bend(&mut new, turn, path, &weight);
        root::bend(&mut new, turn, path, &weight);
        for (t, r) in targets[first..=last].iter_mut().zip(new) {
            t[POSE_DIMS..].copy_from_slice(&r.to_array());
        }
    }
}

/// Frames over which the travel's bend for bars danced again grows from
/// nothing at each end ([`root::bend`]): half a second.
const BEND_EASE_FRAMES: usize = 12;

/// How much less of the bend a frame takes with both feet planted (half as
/// much less with one).
const PLANTED_BEND: f64 = 0.9;

/// The runs of frames (first, last) where `targets` differ from `kept`.
fn differing(kept: &[Target], targets: &[Target]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for t in (0..kept.len().min(targets.len())).filter(|&t| kept[t] != targets[t]) {
        match out.last_mut() {
            Some(run) if run.1 + 1 == t => run.1 = t,
            _ => out.push((t, t)),
        }
    }
    out
}

/// The joints of `targets` in the room, a dance that differs from `kept`
/// only in some runs of frames whose travel ends where `kept`'s did
/// ([`keep_the_room`]): every other frame stands exactly where `kept`'s
/// does.
fn joints_keeping(kept: &[Target], targets: &[Target]) -> Vec<Joints> {
    let path = |targets: &[Target]| {
        root::integrate(
            &targets.iter().map(root_motion).collect::<Vec<_>>(),
            Default::default(),
        )
    };
    let before = path(kept);
    let mut after = path(targets);
    for t in (0..kept.len().min(targets.len())).filter(|&t| kept[t] == targets[t]) {
        after.center[t] = before.center[t];
        after.yaw[t] = before.yaw[t];
    }
    let poses: Vec<_> = targets.iter().map(pose).collect();
    place(&poses, &after)
}

/// The file name of the song at `path`, for messages and plans.
fn song_file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// The SHA-256 of the song file at `path` ([`plan::fingerprint`]), its
/// read error the song's.
fn fingerprint(path: &Path) -> Result<String, DanceError> {
    plan::fingerprint(path).map_err(|e| {
        DanceError::Song(SongError::from(audio::AudioError::new(
            path,
            audio::AudioErrorKind::Io(e),
        )))
    })
}

/// The plan's mark of the song at `path`, danced as `options` say over
/// `frames` frames.
fn song_mark(path: &Path, options: &Options, frames: usize) -> Result<plan::SongMark, DanceError> {
    Ok(plan::SongMark {
        file: song_file_name(path),
        sha256: fingerprint(path)?,
        start: options.start,
        duration: options.duration,
        frames,
    })
}

/// Retargets what was danced onto the fitted armature and gathers the
/// dance: the room and the armature those of the dance kept when bars were
/// danced again.
fn finish(
    path: &Path,
    options: &Options,
    danced: Danced,
    progress: &mut dyn FnMut(Stage),
) -> Result<Dance, DanceError> {
    let Danced {
        style,
        heard,
        targets,
        cycle,
        audio,
        plan,
        kept,
    } = danced;
    progress(Stage::Retarget);
    let motion_of = |joints: &[Joints]| Motion::from_body_joints(joints, FPS as f32);
    let (motion, armature) = match &kept {
        None => {
            let motion = motion_of(&world_joints(&targets, Default::default())).facing_plus_z();
            let armature = Armature::fit(&motion, DANCER_HEIGHT)?;
            (motion, armature)
        }
        Some(kept) => {
            // The dance before sets the room and the dancer's body.
            let before = motion_of(&world_joints(kept, Default::default()));
            let facing = before.facing();
            let armature = Armature::fit(&before.placed(&facing), DANCER_HEIGHT)?;
            (
                motion_of(&joints_keeping(kept, &targets)).placed(&facing),
                armature,
            )
        }
    };
    let clip = solve(&armature, &motion)?;
    // A loop's round becomes a whole number of frames at the rate asked.
    let round = cycle
        .as_ref()
        .map(|c| ((c.length / FPS * f64::from(options.fps)).round() as usize).max(1));
    let fps = match (&cycle, round) {
        (Some(c), Some(n)) => (FPS * n as f64 / c.targets.len() as f64) as f32,
        _ => options.fps as f32,
    };
    let clip =
        export::resample::resample(&clip, fps).map_err(|e| DanceError::Options(e.to_string()))?;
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
            downbeats: c.placed.iter().map(|p| (p.start - c.start) / FPS).collect(),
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
        None => clip_name(path, style, looped.is_some()),
    };
    let meta = Metadata {
        name: Some(name),
        song: path.file_name().map(|s| s.to_string_lossy().into_owned()),
        style: Some(style.name().to_string()),
        audio_offset: looped.as_ref().map_or(options.start, |l| l.start),
        contacts,
        root: None,
        plan: plan.as_ref().map(Plan::to_value),
    };
    Ok(Dance {
        song: path.to_path_buf(),
        duration: looped.as_ref().map_or(heard.duration, |l| l.seconds),
        tempo: heard.tempo,
        dance_tempo: heard.dance_tempo,
        tempo_reason: heard.tempo_reason,
        metre: heard.metre,
        beats: heard.beats,
        bars: heard.bars,
        style,
        style_reason: heard.style_reason,
        style_guesses: heard.style_guesses,
        style_sure: heard.style_sure,
        seed: options.seed,
        engine: options.engine,
        armature,
        clip,
        meta,
        looped,
        travel: options.travel,
        plan,
        redanced: options
            .plan
            .iter()
            .flat_map(|p| p.bars.iter().filter(|b| b.again).map(|b| b.bar))
            .collect(),
    })
}

/// The animation's name for a dance of the song at `path` in `style`: the
/// song's title tag (else its file name) and the style, as in "Moon River -
/// waltz", with `-loop` at the end of a loop's (game engines such as Godot
/// loop an animation so named). No brackets: Godot's importer drops them.
pub fn clip_name(path: &Path, style: Style, looped: bool) -> String {
    let title = crate::audio::tags::read(path)
        .title
        .filter(|t| !t.trim().is_empty());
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
    (export::Format::from_path(main).ok() != Some(export::Format::Html))
        .then(|| main.with_extension("wav"))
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
    if options
        .clip_name
        .as_ref()
        .is_some_and(|n| n.trim().is_empty())
    {
        return Err(DanceError::Options(
            "the animation's name (--clip-name) is empty".into(),
        ));
    }
    if options.plan.is_some() {
        let clash = if options.loop_bars.is_some() {
            Some("a loop composes its own bars")
        } else if options.engine == Engine::Model {
            Some("a plan is danced from captured bars: use the choreo engine")
        } else if options
            .style
            .is_some_and(|s| Some(s) != options.plan.as_ref().map(|p| p.style))
        {
            Some("the plan fixes the style")
        } else {
            None
        };
        if let Some(why) = clash {
            return Err(DanceError::Options(format!("a dance from a plan: {why}")));
        }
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
