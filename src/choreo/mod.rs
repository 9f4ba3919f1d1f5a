//! Choreography: a dance composed of captured bars, chosen to follow the
//! music and the LSTM-autoencoder.
//!
//! The song's bars ([`crate::hearing::bars`]), re-counted at the dance's
//! beat ([`slots`]), are each filled with one unit, a bar of a captured
//! training dance ([`library`]): a beam search ([`search`]) over the units
//! that may follow one another ([`graph`]) picks, slot by slot, units close
//! to what the model dances there, whose music is like the slot's, at the
//! cost of each transition and of repeating itself. Each unit's beats are
//! laid onto the slot's ([`warp`]) and the joins inertialized ([`blend`]).
//!
//! - [`unit`]: a unit, one bar of a captured dance;
//! - [`library`]: the units of the training dances, and how they are cut;
//! - [`file`]: the library's file format;
//! - [`graph`]: which unit may follow which;
//! - [`slots`]: the song's bars at the dance's beat;
//! - [`search`]: the cost terms and the beam search;
//! - [`warp`]: units in the song's time, rendered frame by frame;
//! - [`blend`]: inertialization at the joins;
//! - [`cycle`]: a loop of whole bars that ends where it began;
//! - [`plan`]: a dance's bars as a plan, danced as it is or in part anew.

pub mod blend;
pub mod cycle;
pub mod file;
pub mod graph;
pub mod library;
pub mod plan;
pub mod search;
pub mod slots;
pub mod unit;
pub mod warp;

pub use library::{Library, LibraryError, Source};
pub use search::CostWeights;
pub use unit::Unit;

use crate::features::Analysis;
use crate::hearing::bars::Bars;
use crate::model::Dancer;
use crate::model::song::SongInput;
use crate::motion::Style;
use crate::motion::target::Target;

use graph::Graph;
use search::SongMusic;
use slots::{Time, cut};

/// How a choreography is searched for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The weights of the search's cost terms.
    pub weights: CostWeights,
    /// The largest transition cost an edge may have (cm per joint), or
    /// `None` to choose it per style ([`Graph::for_style`]).
    pub max_cost: Option<f32>,
    /// How far (in beats) a unit's beat may move to the dancer's nearest
    /// pause ([`Unit::anchors`]); 0 keeps the music's beats.
    pub snap: f64,
}

/// The default [`Settings::snap`]: a quarter of a beat.
pub const SNAP_BEATS: f64 = 0.25;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            weights: CostWeights::default(),
            max_cost: None,
            snap: SNAP_BEATS,
        }
    }
}

/// A unit as the choreography used it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Placed {
    /// Its index in the library.
    pub unit: usize,
    /// The source dance's name.
    pub source: String,
    /// Its bar in the source dance.
    pub bar: usize,
    /// The song frame its slot starts at.
    pub start: f64,
}

/// A dance composed for a song.
#[derive(Clone, Debug)]
pub struct Choreography {
    /// One target frame per song frame (as the model's dance).
    pub targets: Vec<Target>,
    /// The units, slot by slot.
    pub placed: Vec<Placed>,
    /// How the song's beats were counted for the dance.
    pub time: Time,
    /// Units of the style in the transition graph, and those pruned from it.
    pub graph_units: (usize, usize),
    /// The dance's plan: its bars, each with its unit and the seed.
    pub plan: Vec<plan::Bar>,
}

impl Choreography {
    /// The lengths of the runs of consecutive slots whose units follow one
    /// another in their source dance (a unit on its own is a run of 1).
    pub fn runs(&self) -> Vec<usize> {
        runs(&self.placed)
    }
}

/// The lengths of runs of placed units that follow one another in their
/// source dance.
pub fn runs(placed: &[Placed]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut run = 0;
    for (i, p) in placed.iter().enumerate() {
        let follows = i > 0 && placed[i - 1].source == p.source && placed[i - 1].bar + 1 == p.bar;
        if follows {
            run += 1;
        } else {
            if run > 0 {
                out.push(run);
            }
            run = 1;
        }
    }
    if run > 0 {
        out.push(run);
    }
    out
}

/// A song as the choreography reads it.
#[derive(Clone, Debug)]
pub struct Song<'a> {
    /// Its bars with the style's beats per bar
    /// ([`Library::beats_per_bar`]).
    pub bars: &'a Bars,
    /// The model's input for it, whose acoustic features the music term
    /// compares.
    pub input: &'a SongInput,
    /// The model's dance of it: a target frame per song frame.
    pub guide: &'a [Target],
    /// The autoencoder's code of each frame (frames × the library's code
    /// dimensions), or empty.
    pub code: &'a [f32],
}

/// What the search needs of a style and a song: the style's transition
/// graph, each graph unit's times that land on the beats, and the song's
/// slots.
struct Ground {
    graph: Graph,
    anchors: Vec<Vec<f32>>,
    grid: slots::DanceGrid,
}

/// A style's units as the search sees them: their transition graph and
/// each graph unit's times that land on the beats ([`Unit::anchors`]).
/// Made once for a plan, which checks its bars and dances some again with
/// it.
pub struct StyleUnits {
    graph: Graph,
    anchors: Vec<Vec<f32>>,
}

impl StyleUnits {
    /// The units of `style` in `library` under `settings`.
    pub fn new(
        library: &Library,
        style: Style,
        settings: &Settings,
    ) -> Result<StyleUnits, LibraryError> {
        let graph = match settings.max_cost {
            Some(max_cost) => Graph::build(library, style, max_cost),
            None => Graph::for_style(library, style),
        };
        if graph.is_empty() {
            return Err(library.no_style(style));
        }
        let anchors = graph
            .units
            .iter()
            .map(|&u| library.units[u].anchors(settings.snap))
            .collect();
        Ok(StyleUnits { graph, anchors })
    }

    /// The style.
    pub fn style(&self) -> Style {
        self.graph.style
    }

    /// The slots a choreography of the style fills along the song's `bars`.
    pub fn slots(&self, library: &Library, bars: &Bars) -> Vec<slots::Slot> {
        let unit_beat = median_unit_beat(library, &self.graph);
        cut(bars, unit_beat, library.beats_per_bar(self.graph.style)).slots
    }
}

impl Ground {
    /// The graph of `style`'s units and the song's slots at their beat.
    fn new(
        library: &Library,
        style: Style,
        song: &Song<'_>,
        settings: &Settings,
    ) -> Result<Ground, LibraryError> {
        let StyleUnits { graph, anchors } = StyleUnits::new(library, style, settings)?;
        let per_bar = library.beats_per_bar(style);
        let unit_beat = median_unit_beat(library, &graph);
        let grid = cut(song.bars, unit_beat, per_bar);
        Ok(Ground {
            graph,
            anchors,
            grid,
        })
    }

    /// The search's terms over `slots`.
    fn terms(
        &self,
        library: &Library,
        song: &Song<'_>,
        slots: &[slots::Slot],
        settings: &Settings,
    ) -> search::Terms {
        let music = SongMusic {
            acoustic: &song.input.acoustic,
            code: song.code,
            code_dims: library.code_dims,
        };
        search::terms(
            library,
            &self.graph,
            &self.anchors,
            settings.snap,
            slots,
            song.guide,
            &music,
        )
    }

    /// The graph units of `path` laid onto `slots` (the path repeated when
    /// there are more slots than its units).
    fn placements<'a>(
        &'a self,
        library: &'a Library,
        path: &[usize],
        slots: &'a [slots::Slot],
    ) -> Vec<warp::Placement<'a>> {
        path.iter()
            .cycle()
            .zip(slots)
            .map(|(&g, slot)| warp::Placement {
                unit: &library.units[self.graph.units[g]],
                anchors: &self.anchors[g],
                slot,
            })
            .collect()
    }

    /// The plan of `path` on `slots`, each bar chosen with `seed`.
    fn plan(
        &self,
        library: &Library,
        path: &[usize],
        slots: &[slots::Slot],
        seed: u64,
    ) -> Vec<plan::Bar> {
        path.iter()
            .zip(slots)
            .enumerate()
            .map(|(i, (&g, slot))| plan::Bar::new(library, i, slot, self.graph.units[g], seed))
            .collect()
    }

    /// What the choreography used of each graph unit of `path` on `slots`.
    fn placed(&self, library: &Library, path: &[usize], slots: &[slots::Slot]) -> Vec<Placed> {
        path.iter()
            .zip(slots)
            .map(|(&g, slot)| {
                let unit = self.graph.units[g];
                let u = &library.units[unit];
                Placed {
                    unit,
                    source: library.sources[u.source].name.clone(),
                    bar: u.bar,
                    start: slot.start(),
                }
            })
            .collect()
    }
}

/// Composes a dance in `style` for a song; `seed` picks among near-best
/// compositions.
pub fn choreograph(
    library: &Library,
    style: Style,
    song: &Song<'_>,
    seed: u64,
    settings: &Settings,
) -> Result<Choreography, LibraryError> {
    let ground = Ground::new(library, style, song, settings)?;
    let slots = &ground.grid.slots;
    let terms = ground.terms(library, song, slots, settings);
    let path = search::search(&ground.graph, &terms, &settings.weights, seed);
    let targets = warp::render(&ground.placements(library, &path, slots), song.input.frames);
    Ok(Choreography {
        targets,
        placed: ground.placed(library, &path, slots),
        time: ground.grid.time,
        graph_units: (ground.graph.len(), ground.graph.pruned),
        plan: ground.plan(library, &path, slots, seed),
    })
}

/// A song's choreography as the pipeline makes it: `dancer` (the model)
/// dances the song first with `seed`, and its dance and its code of the
/// music guide the search through `library` along the song's `bars` (those
/// of its count, [`crate::hearing::count::Count::bars`], at the library's
/// beats a bar for the dancer's style).
pub fn for_song(
    library: &Library,
    dancer: &Dancer,
    analysis: &Analysis,
    bars: &Bars,
    seed: u64,
    settings: &Settings,
) -> Result<Choreography, LibraryError> {
    guided(library, dancer, analysis, bars, seed, |song| {
        choreograph(library, dancer.style(), song, seed, settings)
    })?
}

/// What `compose` makes of the song as [`for_song`] reads it: the model's
/// dance with `seed` and its code of the music along `bars`.
fn guided<T>(
    library: &Library,
    dancer: &Dancer,
    analysis: &Analysis,
    bars: &Bars,
    seed: u64,
    compose: impl FnOnce(&Song<'_>) -> T,
) -> Result<T, LibraryError> {
    library.check_model(dancer.model())?;
    let guide = dancer.dance(analysis, seed);
    let code = dancer.code(analysis).unwrap_or_default();
    let input = dancer.input(analysis);
    let song = Song {
        bars,
        input: &input,
        guide: &guide,
        code: &code,
    };
    Ok(compose(&song))
}

/// The median beat (frames) of the graph's units.
fn median_unit_beat(library: &Library, graph: &Graph) -> f64 {
    let mut beats: Vec<f64> = graph
        .units
        .iter()
        .map(|&u| {
            let unit = &library.units[u];
            f64::from(unit.length()) / unit.beats_per_bar().max(1) as f64
        })
        .collect();
    crate::stats::median(&mut beats).unwrap_or(12.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn placed(source: &str, bar: usize) -> Placed {
        Placed {
            unit: 0,
            source: source.into(),
            bar,
            start: 0.0,
        }
    }

    #[test]
    fn runs_count_bars_that_follow_in_their_source() {
        let p = [
            placed("A", 3),
            placed("A", 4),
            placed("A", 5),
            placed("B", 6),
            placed("A", 6),
            placed("A", 9),
        ];
        assert_eq!(runs(&p), [3, 1, 1, 1]);
        assert!(runs(&[]).is_empty());
    }
}
