//! A dance's plan: for each bar, the captured unit danced there, the song
//! frames its beats are laid onto, whether it is danced as its mirror image,
//! and the seed it was chosen with.
//!
//! The plan is everything the choreography decided, so rendering it
//! ([`render`]) gives back the dance it came from. Bars marked
//! [`Bar::again`] are composed anew ([`again`]) between the bars kept: a
//! search over their slots alone, whose first unit pays its join from the
//! bar before and whose last its join into the bar after, as every join of
//! a whole dance is paid. Those bars are chosen without the song (their
//! stretch onto the beats, their feet and rhythm, their joins, reuse and the
//! new seed), so a plan is danced again without listening to the music.

use std::borrow::Cow;

use crate::motion::Style;
use crate::motion::target::Target;

use super::graph::transition;
use super::library::Library;
use super::search::{self, Between, REUSE_SLOTS};
use super::slots::Slot;
use super::unit::Unit;
use super::{Settings, StyleUnits, warp};

/// One bar of a plan.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bar {
    /// The bar's number in the dance, from 1.
    pub bar: usize,
    /// Its beats, downbeat to the next bar's downbeat, in frames of the
    /// danced music at [`crate::features::FPS`].
    pub beats: Vec<f64>,
    /// The unit danced: its index in the unit library.
    pub unit: usize,
    /// The unit's source dance, as the library names it.
    pub source: String,
    /// The unit's bar in its source dance, from 1.
    pub source_bar: usize,
    /// Danced as its mirror image: left and right exchanged, the travel and
    /// the turns mirrored.
    #[serde(default)]
    pub mirrored: bool,
    /// The seed the bar's unit was chosen with.
    #[serde(default)]
    pub seed: u64,
    /// Compose this bar anew.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub again: bool,
}

impl Bar {
    /// Bar `index` (from 0) on `slot`, danced with library unit `unit`,
    /// chosen with `seed`.
    pub fn new(library: &Library, index: usize, slot: &Slot, unit: usize, seed: u64) -> Bar {
        let u = &library.units[unit];
        Bar {
            bar: index + 1,
            beats: slot.beats.clone(),
            unit,
            source: library.sources[u.source].name.clone(),
            source_bar: u.bar + 1,
            mirrored: false,
            seed,
            again: false,
        }
    }

    /// The slot it fills.
    pub fn slot(&self) -> Slot {
        Slot {
            beats: self.beats.clone(),
        }
    }

    /// Its unit as danced: mirrored when the bar says so.
    pub fn danced<'a>(&self, library: &'a Library) -> Cow<'a, Unit> {
        let unit = &library.units[self.unit];
        if self.mirrored {
            Cow::Owned(unit.mirrored())
        } else {
            Cow::Borrowed(unit)
        }
    }
}

/// Why a plan cannot be danced: each names the bar.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// A bar does not fit the song, the style or the library.
    #[error("bar {bar} of the plan: {why}")]
    Bar {
        /// The bar, from 1.
        bar: usize,
        /// What is wrong with it.
        why: String,
    },
    /// The plan has no bars.
    #[error("the plan has no bars")]
    Empty,
}

fn bar_error(bar: usize, why: impl Into<String>) -> PlanError {
    PlanError::Bar {
        bar,
        why: why.into(),
    }
}

/// Checks that `bars` can be danced in `style` from `library` with
/// `beats_per_bar` beats a bar: numbered in order, each bar's beats
/// increasing from where the bar before ended, each unit in the library, of
/// the style and metre, and the one the bar names.
pub fn check(
    library: &Library,
    style: Style,
    beats_per_bar: usize,
    bars: &[Bar],
) -> Result<(), PlanError> {
    if bars.is_empty() {
        return Err(PlanError::Empty);
    }
    for (i, b) in bars.iter().enumerate() {
        let n = i + 1;
        if b.bar != n {
            return Err(bar_error(
                n,
                format!("it is numbered {} (bars go 1, 2, 3, ... in order)", b.bar),
            ));
        }
        if b.beats.len() != beats_per_bar + 1 {
            return Err(bar_error(
                n,
                format!(
                    "it has {} beat times; a bar of {beats_per_bar} beats has {} (its downbeat to the next)",
                    b.beats.len(),
                    beats_per_bar + 1
                ),
            ));
        }
        if !b.beats.iter().all(|t| t.is_finite()) || b.beats.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bar_error(n, "its beat times do not increase"));
        }
        if i > 0 && bars[i - 1].beats.last() != b.beats.first() {
            return Err(bar_error(n, "it does not start where the bar before ends"));
        }
        let Some(unit) = library.units.get(b.unit) else {
            return Err(bar_error(
                n,
                format!(
                    "unit {} is past the library, which has {} units",
                    b.unit,
                    library.units.len()
                ),
            ));
        };
        let source = &library.sources[unit.source].name;
        if unit.style != style {
            return Err(bar_error(
                n,
                format!(
                    "unit {} ({source}, bar {}) is a {} bar; the plan dances the {}",
                    b.unit,
                    unit.bar + 1,
                    unit.style.name(),
                    style.name()
                ),
            ));
        }
        if unit.beats_per_bar() != beats_per_bar {
            return Err(bar_error(
                n,
                format!(
                    "unit {} has {} beats a bar, the plan {beats_per_bar}",
                    b.unit,
                    unit.beats_per_bar()
                ),
            ));
        }
        if *source != b.source || unit.bar + 1 != b.source_bar {
            return Err(bar_error(
                n,
                format!(
                    "unit {} is {source}'s bar {}, not {}'s bar {} (give the unit's number and its source as `dance2gltf --plan-out` writes them)",
                    b.unit,
                    unit.bar + 1,
                    b.source,
                    b.source_bar
                ),
            ));
        }
    }
    Ok(())
}

/// The plan's dance: `frames` target frames from frame 0, each bar's unit
/// (mirrored where it says) laid onto its beats and the joins blended, as
/// the choreography renders the dance it chose.
pub fn render(library: &Library, bars: &[Bar], frames: usize, settings: &Settings) -> Vec<Target> {
    let units: Vec<Cow<'_, Unit>> = bars.iter().map(|b| b.danced(library)).collect();
    let anchors: Vec<Vec<f32>> = units.iter().map(|u| u.anchors(settings.snap)).collect();
    let slots: Vec<Slot> = bars.iter().map(Bar::slot).collect();
    let placements: Vec<warp::Placement<'_>> = units
        .iter()
        .zip(&anchors)
        .zip(&slots)
        .map(|((unit, anchors), slot)| warp::Placement {
            unit: unit.as_ref(),
            anchors,
            slot,
        })
        .collect();
    warp::render(&placements, frames)
}

/// The dance of `after`, a plan whose bars marked again in `before` were
/// composed anew ([`again`]), made from `kept`, the dance of `before`
/// ([`render`]): the bars kept stay `kept`'s frame for frame; each run of
/// new bars is joined onto the kept bar before it as any join is
/// ([`warp::render_from`]) and reaches the kept bar after it with its
/// value and velocity ([`warp::reach`]), so the bar after starts as it did.
pub fn render_again(
    library: &Library,
    before: &[Bar],
    after: &[Bar],
    settings: &Settings,
    kept: &[Target],
) -> Vec<Target> {
    let frames = kept.len();
    let mut out = kept.to_vec();
    let units: Vec<Cow<'_, Unit>> = after.iter().map(|b| b.danced(library)).collect();
    let anchors: Vec<Vec<f32>> = units.iter().map(|u| u.anchors(settings.snap)).collect();
    let slots: Vec<Slot> = after.iter().map(Bar::slot).collect();
    // The frame a bar's join happens at: the first whole frame from its
    // downbeat on.
    let join_frame = |k: usize| (slots[k].start().ceil().max(0.0) as usize).min(frames);
    for (i, j) in runs(before) {
        let placements: Vec<warp::Placement<'_>> = (i..j)
            .map(|k| warp::Placement {
                unit: units[k].as_ref(),
                anchors: &anchors[k],
                slot: &slots[k],
            })
            .collect();
        let first = if i == 0 { 0 } else { join_frame(i) };
        let end = if j < after.len() {
            join_frame(j)
        } else {
            frames
        };
        if first >= end {
            continue;
        }
        let step = |t: usize| -> Target { std::array::from_fn(|d| out[t][d] - out[t - 1][d]) };
        let incoming = (first > 0).then(|| (out[first], step(first)));
        let reaches = end + 1 < frames;
        let upto = if reaches { end + 2 } else { frames };
        let mut rendered = warp::render_from(incoming, &placements, first, upto);
        if reaches {
            warp::reach(
                &placements,
                &mut rendered,
                first,
                end,
                (out[end], step(end + 1)),
            );
        }
        out[first..end].copy_from_slice(&rendered[..end - first]);
    }
    out
}

/// The runs of bars marked again: (first, one past the last) indexes.
fn runs(bars: &[Bar]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < bars.len() {
        if bars[i].again {
            let j = (i..bars.len())
                .find(|&k| !bars[k].again)
                .unwrap_or(bars.len());
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// The plan with its bars marked [`Bar::again`] composed anew with `seed`
/// in `style`, each run of them between the bars kept around it (see the
/// module's introduction); the bars kept as they are.
pub fn again(
    library: &Library,
    units: &StyleUnits,
    bars: &[Bar],
    settings: &Settings,
    seed: u64,
) -> Result<Vec<Bar>, PlanError> {
    let mut out = bars.to_vec();
    let StyleUnits { graph, anchors } = units;
    let style = units.style();
    // A bar's unit in the graph, unless it is danced mirrored (the graph's
    // units are not).
    let in_graph = |b: &Bar| graph.units.iter().position(|&u| u == b.unit && !b.mirrored);
    for (i, j) in runs(bars) {
        let slots: Vec<Slot> = out[i..j].iter().map(Bar::slot).collect();
        let mut terms = search::beat_terms(library, graph, anchors, settings.snap, &slots);
        terms.travel = travel_term(library, graph, &bars[i..j]);
        let joins = |from: &Unit| -> Vec<Option<f32>> {
            graph
                .units
                .iter()
                .map(|&u| transition(from, &library.units[u]))
                .collect()
        };
        let into = |to: &Unit| -> Vec<Option<f32>> {
            graph
                .units
                .iter()
                .map(|&u| transition(&library.units[u], to))
                .collect()
        };
        let between = Between {
            entry: (i > 0).then(|| joins(&out[i - 1].danced(library))),
            exit: (j < out.len()).then(|| into(&out[j].danced(library))),
            recent: out[i.saturating_sub(REUSE_SLOTS)..i]
                .iter()
                .filter_map(in_graph)
                .collect(),
            avoid: out[j..(j + REUSE_SLOTS).min(out.len())]
                .iter()
                .filter_map(in_graph)
                .collect(),
            was: out[i..j].iter().map(in_graph).collect(),
        };
        // Each run its own draw of the seed's noise.
        let run_seed = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let path = search::search_between(graph, &terms, &settings.weights, run_seed, &between);
        if path.len() != j - i {
            return Err(bar_error(
                i + 1,
                format!("no {} unit of the library can be danced here", style.name()),
            ));
        }
        for (k, g) in (i..j).zip(path) {
            let slot = out[k].slot();
            out[k] = Bar::new(library, k, &slot, graph.units[g], seed);
        }
    }
    Ok(out)
}

/// Per slot of `bars` (a run danced again) and graph unit, how far the
/// unit's travel and turn are from the unit the bar danced before: the
/// distance between the two ends of travel, the turn's difference counted
/// at [`TURN_RADIUS_CM`], over its median. A run that travels as the bars
/// before it did needs little bending to end where they ended.
fn travel_term(library: &Library, graph: &super::graph::Graph, bars: &[Bar]) -> Vec<f64> {
    let travels: Vec<(f64, glam::DVec3)> = graph
        .units
        .iter()
        .map(|&u| library.units[u].travel())
        .collect();
    let mut out = Vec::with_capacity(bars.len() * travels.len());
    for bar in bars {
        let (turn, path) = bar.danced(library).travel();
        for (t, p) in &travels {
            let turned = crate::motion::root::wrap(t - turn).abs() * TURN_RADIUS_CM;
            out.push(p.distance(path) + turned);
        }
    }
    let mut sorted = out.clone();
    let median = crate::stats::median(&mut sorted).unwrap_or(0.0);
    if median > 1e-9 {
        out.iter_mut().for_each(|v| *v /= median);
    }
    out
}

/// The radius (cm) at which a difference of turn counts as a distance in
/// [`travel_term`]: about a step.
pub const TURN_RADIUS_CM: f64 = 50.0;

/// Marks the bars numbered in `numbers` (from 1) to be danced again.
/// Returns the first number past the plan, if any.
pub fn mark_again(bars: &mut [Bar], numbers: impl IntoIterator<Item = usize>) -> Result<(), usize> {
    for n in numbers {
        match n.checked_sub(1).and_then(|i| bars.get_mut(i)) {
            Some(b) => b.again = true,
            None => return Err(n),
        }
    }
    Ok(())
}

/// The seed one past the largest a bar of the plan was chosen with: what
/// bars danced again are chosen with unless a seed is given.
pub fn next_seed(bars: &[Bar]) -> u64 {
    bars.iter()
        .map(|b| b.seed)
        .max()
        .map_or(0, |s| s.wrapping_add(1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::target::{DIMS, POSE_DIMS, mirrored};
    use crate::skeleton::joint::{ANKLE_LEFT, ANKLE_RIGHT, WAIST};

    #[test]
    fn a_mirror_image_exchanges_the_sides_and_turns_the_other_way() {
        let mut t = [0.0f32; DIMS];
        for (d, v) in t.iter_mut().enumerate() {
            *v = d as f32 + 1.0;
        }
        let m = mirrored(&t);
        // The left ankle takes the right's place, x negated.
        assert_eq!(m[3 * ANKLE_LEFT], -t[3 * ANKLE_RIGHT]);
        assert_eq!(m[3 * ANKLE_LEFT + 1], t[3 * ANKLE_RIGHT + 1]);
        assert_eq!(m[3 * ANKLE_RIGHT + 2], t[3 * ANKLE_LEFT + 2]);
        assert_eq!(m[3 * WAIST], -t[3 * WAIST]);
        // Forward and height kept, sideways and turn reversed.
        assert_eq!(m[POSE_DIMS], t[POSE_DIMS]);
        assert_eq!(m[POSE_DIMS + 1], -t[POSE_DIMS + 1]);
        assert_eq!(m[POSE_DIMS + 2], t[POSE_DIMS + 2]);
        assert_eq!(m[POSE_DIMS + 3], -t[POSE_DIMS + 3]);
        assert_eq!(mirrored(&m), t);
    }

    fn bar(n: usize, beats: Vec<f64>) -> Bar {
        Bar {
            bar: n,
            beats,
            unit: 0,
            source: String::new(),
            source_bar: 1,
            mirrored: false,
            seed: 3,
            again: false,
        }
    }

    #[test]
    fn bars_are_marked_by_number_and_the_next_seed_is_past_them_all() {
        let mut bars = vec![bar(1, vec![0.0, 10.0]), bar(2, vec![10.0, 20.0])];
        bars[1].seed = 7;
        assert_eq!(next_seed(&bars), 8);
        assert_eq!(mark_again(&mut bars, [2]), Ok(()));
        assert!(!bars[0].again && bars[1].again);
        assert_eq!(mark_again(&mut bars, [1, 3]), Err(3));
        assert_eq!(mark_again(&mut bars, [0]), Err(0));
    }
}
