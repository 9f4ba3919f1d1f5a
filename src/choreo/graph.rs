//! Which unit may follow which: the transition graph of one style.
//!
//! Unit `a` may follow unit `b` when `b`'s exit, where its dance went on to
//! at the next downbeat (its last frame), is close to `a`'s entry (its first
//! frame) in pose and velocity and both have the same feet planted
//! ([`transition`]); and every unit may follow its captured predecessor.
//! The graph is pruned to its largest strongly connected part, so that from
//! every unit every other can be reached and no path ends in a unit with
//! nowhere to go.
//!
//! How close is close enough depends on the style: a waltz's bars begin in
//! much the same pose, a cha-cha's arms are somewhere else at every
//! downbeat. So the largest transition cost is the smallest of
//! [`COST_LADDER_CM`] at which the strongly connected part keeps
//! [`KEEP_SHARE`] of the style's units and gives the median unit
//! [`MIN_CHOICES`] ways on ([`Graph::for_style`]); the blend at a join
//! lengthens with the difference it hides ([`super::blend::blend_frames`]).

use petgraph::algo::tarjan_scc;
use petgraph::graph::DiGraph;
use petgraph::visit::EdgeRef;

use crate::motion::Style;
use crate::motion::target::{POSE_DIMS, Target};
use crate::skeleton::joint::JOINTS;

use super::library::Library;
use super::unit::Unit;

/// Frames over which a velocity difference counts as a position difference
/// in [`transition`]: a join's velocity difference dies out over this long
/// ([`super::blend::VELOCITY_FRAMES`]).
pub const VELOCITY_FRAMES: f32 = super::blend::VELOCITY_FRAMES as f32;

/// The transition costs (cm per joint, see [`transition`]) tried, in turn,
/// as the largest an edge may have. A captured bar follows its predecessor
/// at about one frame's motion (3 to 6 cm, 12 for the tango); the ladder
/// starts a little above that.
pub const COST_LADDER_CM: [f32; 9] = [8.0, 12.0, 16.0, 20.0, 24.0, 28.0, 32.0, 40.0, 48.0];

/// The share of a style's units the strongly connected part must keep.
pub const KEEP_SHARE: f64 = 0.9;

/// The ways on (out-edges) the median unit must have, so that a path can
/// choose by the music and the model rather than follow the one edge there
/// is.
pub const MIN_CHOICES: usize = 4;

/// The cost of `entry` following `exit`, in cm per joint: the root mean
/// square over the 21 joints (and the centre's height) of the position
/// difference between `exit`'s last frame and `entry`'s first, plus
/// [`VELOCITY_FRAMES`] times that of their velocities; `None` when the two
/// frames differ in which feet are planted.
pub fn transition(exit: &Unit, entry: &Unit) -> Option<f32> {
    let n = exit.frames.len();
    if n < 2 || entry.frames.len() < 2 {
        return None;
    }
    if exit.feet[n - 1] != entry.feet[0] {
        return None;
    }
    let (a, a0) = (&exit.frames[n - 1], &exit.frames[n - 2]);
    let (b, b1) = (&entry.frames[0], &entry.frames[1]);
    let position = rms_difference(a, b);
    let velocity = rms_velocity_difference(a0, a, b, b1);
    Some(position + VELOCITY_FRAMES * velocity)
}

/// RMS over the joints and the centre's height of the difference of two
/// frames (cm).
fn rms_difference(a: &Target, b: &Target) -> f32 {
    let height = POSE_DIMS + 2;
    let sum: f32 = (0..POSE_DIMS)
        .chain(std::iter::once(height))
        .map(|d| (a[d] - b[d]).powi(2))
        .sum();
    (sum / (JOINTS + 1) as f32).sqrt()
}

/// RMS over the joints and the centre's height of the difference between
/// the velocities `a1 − a0` and `b1 − b0` (cm a frame).
fn rms_velocity_difference(a0: &Target, a1: &Target, b0: &Target, b1: &Target) -> f32 {
    let height = POSE_DIMS + 2;
    let sum: f32 = (0..POSE_DIMS)
        .chain(std::iter::once(height))
        .map(|d| ((a1[d] - a0[d]) - (b1[d] - b0[d])).powi(2))
        .sum();
    (sum / (JOINTS + 1) as f32).sqrt()
}

/// An edge of the graph.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// The unit that follows (an index into [`Graph::units`]).
    pub to: usize,
    /// Its [`transition`] cost (cm per joint).
    pub cost: f32,
    /// Whether it is the captured successor.
    pub captured: bool,
}

/// The transition graph of one style's units.
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    /// The style.
    pub style: Style,
    /// The units in the graph (indexes into [`Library::units`]), those of
    /// the largest strongly connected part.
    pub units: Vec<usize>,
    /// The edges out of each unit of [`Graph::units`], cheapest first.
    pub edges: Vec<Vec<Edge>>,
    /// Units of the style left out because they are not in the strongly
    /// connected part.
    pub pruned: usize,
    /// The largest transition cost of an edge that is not a captured
    /// successor (cm per joint).
    pub max_cost: f32,
}

/// The transition costs between all units of a style.
struct Costs {
    /// The style's units (indexes into the library).
    units: Vec<usize>,
    /// Row-major, exit by entry: the cost, or `None` where the feet differ;
    /// and whether the entry is the exit's captured successor.
    costs: Vec<(Option<f32>, bool)>,
}

impl Costs {
    fn of(library: &Library, style: Style) -> Costs {
        let units = library.of_style(style);
        let mut costs = Vec::with_capacity(units.len() * units.len());
        for &b in &units {
            let successor = library.successor(b);
            for &a in &units {
                costs.push((
                    transition(&library.units[b], &library.units[a]),
                    successor == Some(a),
                ));
            }
        }
        Costs { units, costs }
    }

    /// The graph with edges up to `max_cost`, pruned to its largest strongly
    /// connected part.
    fn graph(&self, style: Style, max_cost: f32) -> Graph {
        let all = &self.units;
        let mut g = DiGraph::<usize, (f32, bool)>::with_capacity(all.len(), all.len() * 16);
        let nodes: Vec<_> = all.iter().map(|&u| g.add_node(u)).collect();
        for i in 0..all.len() {
            for j in 0..all.len() {
                match self.costs[i * all.len() + j] {
                    (Some(c), captured) if captured || c <= max_cost => {
                        g.add_edge(nodes[i], nodes[j], (c, captured));
                    }
                    (None, true) => {
                        g.add_edge(nodes[i], nodes[j], (0.0, true));
                    }
                    _ => {}
                }
            }
        }
        let largest = tarjan_scc(&g)
            .into_iter()
            .max_by_key(|c| c.len())
            .unwrap_or_default();
        let mut index = vec![usize::MAX; all.len()];
        let mut units = Vec::with_capacity(largest.len());
        let mut kept = largest;
        kept.sort_by_key(|n| n.index());
        for n in &kept {
            index[n.index()] = units.len();
            units.push(g[*n]);
        }
        let edges = kept
            .iter()
            .map(|&n| {
                let mut out: Vec<Edge> = g
                    .edges(n)
                    .filter_map(|e| {
                        let to = index[e.target().index()];
                        (to != usize::MAX).then(|| Edge {
                            to,
                            cost: e.weight().0,
                            captured: e.weight().1,
                        })
                    })
                    .collect();
                out.sort_by(|x, y| x.cost.total_cmp(&y.cost));
                out
            })
            .collect();
        Graph {
            style,
            pruned: all.len() - units.len(),
            max_cost,
            units,
            edges,
        }
    }
}

impl Graph {
    /// The graph of `style`'s units with the largest transition cost chosen
    /// from [`COST_LADDER_CM`] (see the module's introduction); the ladder's
    /// last step when none gives enough.
    pub fn for_style(library: &Library, style: Style) -> Graph {
        let costs = Costs::of(library, style);
        let mut graph = Graph::empty(style);
        for &max_cost in &COST_LADDER_CM {
            graph = costs.graph(style, max_cost);
            let mut degrees: Vec<usize> = graph.edges.iter().map(Vec::len).collect();
            degrees.sort_unstable();
            let median = degrees.get(degrees.len() / 2).copied().unwrap_or(0);
            let kept = graph.len() as f64 >= KEEP_SHARE * costs.units.len() as f64;
            if kept && median >= MIN_CHOICES {
                break;
            }
        }
        graph
    }

    /// The graph of `style`'s units in `library` with edges up to
    /// `max_cost` (cm per joint), pruned to its largest strongly connected
    /// part. Empty when the style has no units.
    pub fn build(library: &Library, style: Style, max_cost: f32) -> Graph {
        Costs::of(library, style).graph(style, max_cost)
    }

    fn empty(style: Style) -> Graph {
        Graph {
            style,
            max_cost: 0.0,
            units: Vec::new(),
            edges: Vec::new(),
            pruned: 0,
        }
    }

    /// Number of units.
    pub fn len(&self) -> usize {
        self.units.len()
    }

    /// Whether the graph has no units.
    pub fn is_empty(&self) -> bool {
        self.units.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::choreo::library::Source;
    use crate::measure::timing::Circular;
    use crate::motion::target::DIMS;

    /// A unit of source `source`, bar `bar`, standing still at `from` and
    /// gliding to `to` (every channel), the left foot planted.
    pub(crate) fn glide(source: usize, bar: usize, from: f32, to: f32) -> Unit {
        let n = 18;
        Unit {
            style: Style::WALTZ,
            source,
            bar,
            frames: (0..n)
                .map(|t| [from + (to - from) * t as f32 / (n - 1) as f32; DIMS])
                .collect(),
            beats: vec![0.0, 6.0, 12.0, 17.0],
            feet: vec![[true, false]; n],
            music: vec![0.0; 3 * 16],
            code: Vec::new(),
        }
    }

    pub(crate) fn library(units: Vec<Unit>) -> Library {
        let sources = (0..=units.iter().map(|u| u.source).max().unwrap_or(0))
            .map(|i| Source {
                name: format!("DANCE_W_{i}"),
                style: Style::WALTZ,
                tempo: 88.0,
                beat_frames: 6.0,
                lock: Circular::default(),
                downbeat_shift: 0,
                kept: true,
            })
            .collect();
        Library {
            model: 0,
            code_dims: 0,
            sources,
            units,
        }
    }

    #[test]
    fn units_that_meet_are_joined_and_dead_ends_are_pruned() {
        // 0 -> 1 captured, 1 -> 2 and 2 -> 0 by pose (all near 0); unit 3,
        // far off at 50, can only follow itself.
        let lib = library(vec![
            glide(0, 0, 0.0, 0.0),
            glide(0, 1, 0.0, 0.0),
            glide(1, 0, 1.0, 1.0),
            glide(2, 0, 50.0, 50.0),
        ]);
        assert!(transition(&lib.units[1], &lib.units[2]).unwrap() < 2.0);
        let g = Graph::build(&lib, Style::WALTZ, 2.0);
        assert_eq!(g.units, [0, 1, 2]);
        assert_eq!(g.pruned, 1);
        // Every unit has a way on, and the captured edge is marked.
        assert!(g.edges.iter().all(|e| !e.is_empty()));
        assert!(g.edges[0].iter().any(|e| e.to == 1 && e.captured));
        assert!(g.edges[1].iter().any(|e| e.to == 2 && !e.captured));
        // A velocity difference counts: gliding up at 1 cm a frame into one
        // gliding down, 2 cm a frame apart on the 63 pose channels and the
        // height, over the 21 joints and the height.
        let (up, down) = (glide(3, 0, 0.0, 17.0), glide(4, 0, 17.0, 0.0));
        let cost = transition(&up, &down).unwrap();
        let expected = VELOCITY_FRAMES * (64.0f32 * 4.0 / 22.0).sqrt();
        assert!((cost - expected).abs() < 1e-3, "{cost} against {expected}");
        // Feet that differ never join, however close.
        let mut lifted = glide(3, 0, 0.0, 0.0);
        lifted.feet = vec![[false, true]; 18];
        assert_eq!(transition(&lifted, &lib.units[1]), None);
    }

    #[test]
    fn the_ladder_stops_at_the_first_cost_that_connects_the_style() {
        // Two kinds of still bars, 4 cm apart on every channel (6.8 cm per
        // joint): joined from the ladder's first step, 8 cm.
        let units: Vec<Unit> = (0..12)
            .map(|i| {
                let level = (i % 2) as f32 * 4.0;
                glide(i, 0, level, level)
            })
            .collect();
        let lib = library(units);
        let g = Graph::for_style(&lib, Style::WALTZ);
        assert_eq!(g.max_cost, COST_LADDER_CM[0]);
        assert_eq!(g.len(), 12);
        // Below that, only one kind joins up.
        assert_eq!(Graph::build(&lib, Style::WALTZ, 0.5).len(), 6);
        assert!(Graph::for_style(&lib, Style::TANGO).is_empty());
    }
}
