//! Units in the song's time: each unit's beats laid onto its slot's beats,
//! and the placed units rendered frame by frame with their joins blended.
//!
//! Between two consecutive beats the unit's time runs linearly, so each of
//! its beats lands on the song's beat ([`unit_time`]). The pose features
//! and the centre's height are read at that time; the root's steps and turn
//! are per frame, so they are scaled by how fast the unit's time runs
//! (a bar stretched to 1.2 times its length takes 1.2 times as many
//! frames to cover the same ground). [`render`] joins the placed units with
//! [`super::blend`]'s inertialization.

use crate::motion::target::{DIMS, POSE_DIMS, Target};
use crate::skeleton::joint::{ANKLE_LEFT, ANKLE_RIGHT, HEEL_LEFT, HEEL_RIGHT, TOE_LEFT, TOE_RIGHT};

use super::blend::{Offset, VELOCITY_FRAMES, blend_frames};
use super::slots::Slot;
use super::unit::Unit;

/// The root channels that are rates (per frame): forward, sideways, turn.
const RATES: [usize; 3] = [POSE_DIMS, POSE_DIMS + 1, POSE_DIMS + 3];

/// The unit's time (frames from its first) at song frame `t`, and how many
/// unit frames pass per song frame there, for a unit with beats
/// `unit_beats` placed on song beats `slot_beats` (same count). Outside the
/// slot the first or last segment's line carries on.
pub fn unit_time(unit_beats: &[f32], slot_beats: &[f64], t: f64) -> (f64, f64) {
    let n = unit_beats.len().min(slot_beats.len());
    if n < 2 {
        return (t - slot_beats.first().copied().unwrap_or(0.0), 1.0);
    }
    let k = slot_beats[..n].partition_point(|&s| s <= t).clamp(1, n - 1) - 1;
    let (s0, s1) = (slot_beats[k], slot_beats[k + 1]);
    let (b0, b1) = (f64::from(unit_beats[k]), f64::from(unit_beats[k + 1]));
    let rate = (b1 - b0) / (s1 - s0).max(1e-9);
    (b0 + (t - s0) * rate, rate)
}

/// A unit placed on a slot: the unit, its times that land on the slot's
/// beats ([`Unit::anchors`]) and the slot.
#[derive(Clone, Copy, Debug)]
pub struct Placement<'a> {
    /// The unit.
    pub unit: &'a Unit,
    /// Its times (frames from its first) that land on the slot's beats.
    pub anchors: &'a [f32],
    /// The slot.
    pub slot: &'a Slot,
}

/// The largest factor by which a unit's beat (from one anchor to the next)
/// is stretched or squeezed to fit its slot (1 when the beats match; at
/// least 1).
pub fn stretch(anchors: &[f32], slot: &Slot) -> f64 {
    anchors
        .windows(2)
        .zip(slot.beats.windows(2))
        .map(|(b, s)| {
            let r = (s[1] - s[0]) / f64::from(b[1] - b[0]).max(1e-9);
            r.max(1.0 / r)
        })
        .fold(1.0, f64::max)
}

/// A placed unit's frame at song frame `t`.
pub fn warped(p: &Placement<'_>, t: f64) -> Target {
    let (u, rate) = unit_time(p.anchors, &p.slot.beats, t);
    let mut frame = p.unit.frame_at(u);
    for c in RATES {
        frame[c] *= rate as f32;
    }
    frame
}

/// The horizontal pose channels (x and z) of each foot's ankle, heel and
/// toe, left then right.
const FEET: [[usize; 6]; 2] = foot_channels();

const fn foot_channels() -> [[usize; 6]; 2] {
    let joints = [
        [ANKLE_LEFT, HEEL_LEFT, TOE_LEFT],
        [ANKLE_RIGHT, HEEL_RIGHT, TOE_RIGHT],
    ];
    let mut out = [[0; 6]; 2];
    let mut f = 0;
    while f < 2 {
        let mut k = 0;
        while k < 6 {
            // x is channel 0 of a joint, z channel 2.
            out[f][k] = 3 * joints[f][k / 2] + 2 * (k % 2);
            k += 1;
        }
        f += 1;
    }
    out
}

/// Share of the way a lifted foot's offset moves towards the blend's each
/// frame: a quarter, so it catches up within the first third of a step.
pub const FOOT_CATCH_UP: f32 = 0.25;

/// How close (cm) a lifted foot's offset comes to the blend's before it is
/// the blend's: a hundredth of a millimetre. A join's blend then ends, feet
/// and all, and the frames after it are the unit's own.
pub const FOOT_SETTLED_CM: f32 = 1e-3;

/// Renders units placed on slots (in order, each slot starting where the
/// previous ends) as `frames` target frames of the song from frame 0:
/// each frame from the placement whose slot holds it, each join
/// inertialized. The pose and the centre's height blend over
/// [`blend_frames`]; the root's steps and turn over [`VELOCITY_FRAMES`]
/// only, since a step that blends for long carries the planted feet with
/// it. A planted foot keeps the offset it has (the blend would slide it
/// over the floor); a lifted one catches up with the blend
/// ([`FOOT_CATCH_UP`]), so a foot's correction happens in the air.
pub fn render(placements: &[Placement<'_>], frames: usize) -> Vec<Target> {
    render_from(None, placements, 0, frames)
}

/// [`render`] over song frames `first..frames` only, the first placement
/// joined onto `incoming` (the value and the velocity, per frame, of the
/// motion it follows at frame `first`) as any two placements are joined;
/// without `incoming` the first starts as it is.
pub fn render_from(
    incoming: Option<(Target, Target)>,
    placements: &[Placement<'_>],
    first: usize,
    frames: usize,
) -> Vec<Target> {
    let mut out = Vec::with_capacity(frames.saturating_sub(first));
    let Some(&start) = placements.first() else {
        return vec![[0.0; DIMS]; frames.saturating_sub(first)];
    };
    let mut current = start;
    // The current blend (its offset and first frame), and the offsets the
    // feet have.
    let mut blend: Option<(Offset, f64)> = None;
    let mut feet = [[0.0f32; 6]; 2];
    let join = |from: Target,
                from_velocity: Target,
                current: &Placement<'_>,
                t: f64,
                feet: &mut [[f32; 6]; 2]| {
        let to = warped(current, t);
        let to_velocity = difference(&warped(current, t + 1.0), &to);
        let offset = Offset::between(
            (&from, &from_velocity),
            (&to, &to_velocity),
            &lengths(current, &from, &to),
            beat_of(current.slot),
        );
        for (held, channels) in feet.iter_mut().zip(FEET) {
            for (h, c) in held.iter_mut().zip(channels) {
                *h = offset.value[c];
            }
        }
        (offset, t)
    };
    if let Some((from, from_velocity)) = incoming {
        blend = Some(join(from, from_velocity, &current, first as f64, &mut feet));
    }
    let mut next = 1;
    for t in first..frames {
        let t = t as f64;
        while next < placements.len() && current.slot.end() <= t {
            // A join: carry the motion so far on into the next unit.
            let previous = current;
            current = placements[next];
            next += 1;
            let from = blended(&previous, &blend, &feet, t);
            let from_velocity = difference(&from, &blended(&previous, &blend, &feet, t - 1.0));
            blend = Some(join(from, from_velocity, &current, t, &mut feet));
        }
        let planted = planted_at(&current, t);
        if let Some((offset, t0)) = &blend {
            let ideal = offset.at(t - t0);
            catch_up(&mut feet, &ideal, planted);
        }
        out.push(blended(&current, &blend, &feet, t));
    }
    out
}

/// The blend lengths (frames) per channel at a join from `from` onto `to`
/// in `placement`'s slot: the pose and the height over [`blend_frames`],
/// the root's steps and turn over [`VELOCITY_FRAMES`].
fn lengths(placement: &Placement<'_>, from: &Target, to: &Target) -> Target {
    let mut lengths =
        [blend_frames(pose_rms(&difference(from, to)), beat_of(placement.slot)) as f32; DIMS];
    for c in RATES {
        lengths[c] = VELOCITY_FRAMES as f32;
    }
    lengths
}

/// The first beat of a slot (frames): the step a blend dies out in.
fn beat_of(slot: &Slot) -> f64 {
    slot.beats.get(1).map_or(1.0, |b| b - slot.start())
}

/// Which feet the placed unit has planted at song frame `t`.
fn planted_at(placement: &Placement<'_>, t: f64) -> [bool; 2] {
    let (u, _) = unit_time(placement.anchors, &placement.slot.beats, t);
    placement.unit.feet_at(u)
}

/// Moves each lifted foot's offsets towards the blend's `ideal` by
/// [`FOOT_CATCH_UP`] (to it once within [`FOOT_SETTLED_CM`]); a planted
/// foot keeps its own.
fn catch_up(feet: &mut [[f32; 6]; 2], ideal: &Target, planted: [bool; 2]) {
    for (f, (held, channels)) in feet.iter_mut().zip(FEET).enumerate() {
        if !planted[f] {
            for (h, c) in held.iter_mut().zip(channels) {
                *h += (ideal[c] - *h) * FOOT_CATCH_UP;
                if (ideal[c] - *h).abs() < FOOT_SETTLED_CM {
                    *h = ideal[c];
                }
            }
        }
    }
}

/// Frames over which [`reach`] takes out the velocity difference, and the
/// root's steps and turn their difference: half a second, three times a
/// join's [`VELOCITY_FRAMES`], since the kept motion cannot give way and
/// the frames before it take the whole change.
pub const REACH_FRAMES: f64 = 12.0;

/// Blends the end of rendered frames onto a motion that stays as it is:
/// `frames` (song frames from `first`, through `at + 1`) are made to arrive
/// at frame `at` with the value and velocity of `kept` (that motion's frame
/// at `at` and its step to `at + 1`), the difference added before `at` and
/// dying out backwards in time as a join's offset dies out forwards, the
/// feet's part changing only while a foot is lifted (as at a join), the
/// velocity's and the root's part over [`REACH_FRAMES`]. From
/// `at` on the frames are `kept`'s to use; those before are returned
/// changed. `placements` are the units the frames were rendered from.
pub fn reach(
    placements: &[Placement<'_>],
    frames: &mut [Target],
    first: usize,
    at: usize,
    kept: (Target, Target),
) {
    let (Some(k), Some(last)) = (at.checked_sub(first), placements.last()) else {
        return;
    };
    if k + 1 >= frames.len() {
        return;
    }
    let (value, velocity) = (frames[k], difference(&frames[k + 1], &frames[k]));
    // Backwards in time the velocities change sign: the offset's velocity
    // is the rendered motion's less the kept one's.
    let offset = Offset {
        value: difference(&kept.0, &value),
        velocity: difference(&velocity, &kept.1),
        frames: {
            let mut frames = lengths(last, &kept.0, &value);
            for c in RATES {
                frames[c] = REACH_FRAMES as f32;
            }
            frames.map(|f| f.max(1.0))
        },
        beat: beat_of(last.slot).max(1.0),
        velocity_frames: REACH_FRAMES,
    };
    let mut feet = [[0.0f32; 6]; 2];
    for (held, channels) in feet.iter_mut().zip(FEET) {
        for (h, c) in held.iter_mut().zip(channels) {
            *h = offset.value[c];
        }
    }
    let holding = |t: f64| {
        placements
            .iter()
            .rev()
            .find(|p| p.slot.start() <= t)
            .unwrap_or(&placements[0])
    };
    for i in (0..k).rev() {
        let t = (first + i) as f64;
        let tau = (at - first - i) as f64;
        let ideal = offset.at(tau);
        catch_up(&mut feet, &ideal, planted_at(holding(t), t));
        let mut o = ideal;
        for (held, channels) in feet.iter().zip(FEET) {
            for (&h, c) in held.iter().zip(channels) {
                o[c] = h;
            }
        }
        for (v, d) in frames[i].iter_mut().zip(o) {
            *v += d;
        }
    }
}

/// A placed unit's frame at song frame `t` with the blend's offset added,
/// the feet's channels with the feet's own offsets.
fn blended(
    placement: &Placement<'_>,
    blend: &Option<(Offset, f64)>,
    feet: &[[f32; 6]; 2],
    t: f64,
) -> Target {
    let mut f = warped(placement, t);
    if let Some((offset, t0)) = blend {
        let mut o = offset.at(t - t0);
        for (held, channels) in feet.iter().zip(FEET) {
            for (&h, c) in held.iter().zip(channels) {
                o[c] = h;
            }
        }
        for (v, d) in f.iter_mut().zip(o) {
            *v += d;
        }
    }
    f
}

/// The root mean square over the joints of a difference of two frames'
/// pose features (cm).
fn pose_rms(d: &Target) -> f64 {
    let sum: f32 = d[..POSE_DIMS].iter().map(|v| v * v).sum();
    f64::from(sum / (POSE_DIMS / 3) as f32).sqrt()
}

/// `a − b`, channel by channel.
fn difference(a: &Target, b: &Target) -> Target {
    std::array::from_fn(|d| a[d] - b[d])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit whose every channel counts its frames, with the given beats.
    fn counting(beats: Vec<f32>, offset: f32) -> Unit {
        let n = beats.last().unwrap().round() as usize + 1;
        Unit {
            style: crate::motion::Style::WALTZ,
            source: 0,
            bar: 0,
            frames: (0..n).map(|t| [t as f32 + offset; DIMS]).collect(),
            feet: vec![[true, false]; n],
            music: vec![0.0; 16 * (beats.len() - 1)],
            code: Vec::new(),
            beats,
        }
    }

    fn leak<T>(value: T) -> &'static T {
        Box::leak(Box::new(value))
    }

    #[test]
    fn each_beat_lands_on_the_songs_beat() {
        let unit = counting(vec![0.0, 10.0, 20.0, 30.0], 0.0);
        let slot = Slot {
            beats: vec![100.0, 112.0, 121.0, 136.0],
        };
        for (b, s) in unit.beats.iter().zip(&slot.beats) {
            assert!((unit_time(&unit.beats, &slot.beats, *s).0 - f64::from(*b)).abs() < 1e-9);
        }
        // Halfway between beats 1 and 2 of the song is halfway in the unit.
        assert!((unit_time(&unit.beats, &slot.beats, 116.5).0 - 15.0).abs() < 1e-9);
        assert!((stretch(&unit.beats, &slot) - 1.5).abs() < 1e-9);
        // Rates scale with the unit's time: 10 unit frames over 12.
        let placed = Placement {
            unit: &unit,
            anchors: &unit.beats,
            slot: &slot,
        };
        let f = warped(&placed, 106.0);
        assert!((f[0] - 5.0).abs() < 1e-5);
        assert!((f[POSE_DIMS] - 5.0 * 10.0 / 12.0).abs() < 1e-4);
        assert!((f[POSE_DIMS + 2] - 5.0).abs() < 1e-5);
    }

    #[test]
    fn a_join_carries_the_motion_on_and_settles() {
        let a = counting(vec![0.0, 10.0, 20.0], 0.0);
        let b = counting(vec![0.0, 10.0, 20.0], 50.0);
        let s1 = Slot {
            beats: vec![0.0, 10.0, 20.0],
        };
        let s2 = Slot {
            beats: vec![20.0, 30.0, 40.0],
        };
        let place = |unit: &'static Unit, slot: &'static Slot| Placement {
            unit,
            anchors: &unit.beats,
            slot,
        };
        let (a, b, s1, s2) = (leak(a), leak(b), leak(s1), leak(s2));
        let out = render(&[place(a, s1), place(b, s2)], 41);
        assert_eq!(out.len(), 41);
        // Before the join: the first unit as it is.
        assert!((out[10][0] - 10.0).abs() < 1e-5);
        // At the join the output goes on from 19 by a frame's step, not
        // jumping to the second unit's 50.
        assert!((out[20][0] - 20.0).abs() < 1e-4, "{}", out[20][0]);
        // The 30 cm offset (52 cm over the joints) needs a blend of 13 beats
        // of 10 frames; it falls by a thirteenth a beat and rests on each
        // beat, so 11/13 of it are left at frame 40. It never adds more than
        // the blend's limit to the units' own step of 1.
        let left = 70.0 - 30.0 * 11.0 / 13.0;
        assert!((out[40][0] - left).abs() < 1e-3, "{}", out[40][0]);
        let limit = 1.0 + super::super::blend::ADDED_SPEED_CM as f32;
        let steps: Vec<f32> = out.windows(2).map(|w| w[1][0] - w[0][0]).collect();
        assert!(
            steps.iter().all(|&s| s > 0.0 && s <= limit + 1e-3),
            "{steps:?}"
        );
    }
}
