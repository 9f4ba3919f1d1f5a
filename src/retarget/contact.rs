//! Foot contacts: when and where each foot's heel and toe stand on the
//! floor, found from the solved armature's motion.
//!
//! Each part of a foot has an *anchor*, the bone head that holds still while
//! the part stands: the ankle (the foot bone's head) for the heel, the ball
//! of the foot (the toe bone's head) for the toe. A part is in contact while
//! its anchor is
//!
//! - *low*: at most [`Thresholds::low_in`] above where it is when the foot
//!   stands flat on the floor (its height in the rest pose), to start, and
//!   at most [`Thresholds::low_out`] to go on;
//! - *slow*: its speed over [`Thresholds::speed_window`] at most
//!   [`Thresholds::slow_in`] to start and [`Thresholds::slow_out`] to go on;
//! - *in one place*: within [`Thresholds::radius`] of its mean over the
//!   contact so far,
//!
//! for at least [`Thresholds::min_duration`], and a part's next contact
//! starts at least [`Thresholds::min_gap`] after its last one ended. The
//! starting thresholds are stricter than the lasting ones (hysteresis), so
//! noise at the edge does not split a contact. A glide, a foot moving along
//! the floor, is low but neither slow nor in one place, so it stays free.
//!
//! Each contact also gets its place, where [`super::lock`] holds the anchor:
//! the anchor's mean over the contact, raised where the foot held there would
//! go below the floor; or, for a contact that overlaps one of the other part
//! found before it (the foot flat), the foot's length from that one's place
//! along the foot's mean direction over the overlap, so that a flat foot
//! holds both. A contact starts late enough after the part's last one, and
//! after the other part's when held elsewhere than where they would put it
//! (the foot having travelled under alternating heel and toe contacts, or
//! not overlapping them), for the hold to move from the one place to the
//! other at no more than [`REPLANT_SPEED`], and at least
//! [`Thresholds::min_gap`] after.
//!
//! The floor is found as [`crate::measure::feet::floor`] finds it
//! ([`crate::measure::feet::floor_of`]), on the armature's heel and toe
//! joints, but over the [`FLOOR_WINDOW_S`] around
//! each frame rather than the whole dance: the floor of the captured dances
//! rises over the dance, by up to half a metre over the longest
//! (`docs/export.md`), and the generated dances' by a few centimetres.
//!
//! Thresholds are in the armature's metres (the dancer stands
//! [`super::armature::DANCER_HEIGHT`] tall) and in seconds, so that they
//! hold for any dance and frame rate.

use std::ops::Range;

use glam::Vec3;

use super::Armature;
use super::armature::Transform;
use super::ik::drop_to_reach;
use crate::measure::feet::floor_of;
use crate::skeleton::{BONE_COUNT, Bone, Clip, FootPart, Side};
use crate::stats::quantile;

/// The stretch of the dance over which the floor under a frame is found,
/// seconds: long enough to hold a step on each foot, short enough that a
/// floor rising at the captured dances' fastest (7 mm/s) stays within
/// 1.5 cm of it.
pub const FLOOR_WINDOW_S: f32 = 4.0;

/// How often the floor is found, seconds (linear in between).
pub const FLOOR_STEP_S: f32 = 0.5;

/// Fastest a hold moves from one contact's place to the next one's (m/s):
/// a slow step. Contacts start late enough for it, and the lock
/// ([`super::lock`]) moves its holds no faster.
pub const REPLANT_SPEED: f32 = 0.7;

/// The most the hips come down to let a leg reach its held ankle, metres of
/// the armature (which stands 1.62 m tall). Lowering the hips moves every
/// joint above them off its input, so it stays small; contacts the leg
/// cannot reach within it are not made, and the lock ([`super::lock`])
/// lowers them no further.
pub const HIP_DROP_LIMIT: f32 = 0.005;

/// Share of a contact's frames in which the foot, held at the contact's
/// place with its unlocked orientation, may still dip below the floor (the
/// place is not raised for the few frames with the most extreme
/// orientations).
const FLOOR_SLACK: f64 = 0.1;

/// The thresholds of contact detection (see the module's documentation),
/// with the reason for each; `docs/export.md` has the measurements behind
/// them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Highest an anchor starts a contact, above its flat-foot height (m):
    /// 3 cm, the captured markers' own jitter, so that only a foot down on
    /// the floor starts one.
    pub low_in: f32,
    /// Highest an anchor keeps a contact (m): 5 cm, the height under which
    /// [`crate::measure::feet`] counts a foot as planted.
    pub low_out: f32,
    /// Fastest an anchor starts a contact (m/s): 0.25 m/s, the speed above
    /// which [`crate::measure::feet`] counts a planted foot as skating.
    pub slow_in: f32,
    /// Fastest an anchor keeps a contact (m/s): half as fast again as
    /// [`Thresholds::slow_in`], so that a contact is not split by a frame of
    /// noise.
    pub slow_out: f32,
    /// The time over which an anchor's speed is measured, centred on the
    /// frame (s): its displacement over that time divided by it. Over 0.8 s
    /// the back-and-forth jitter of the model's feet (and the markers') on
    /// the floor cancels, while a glide, which keeps its direction, keeps its
    /// speed.
    pub speed_window: f32,
    /// Farthest an anchor strays from its mean over the contact so far (m):
    /// 5 cm, which bounds how far the lock moves a foot from its unlocked
    /// place, and ends a contact whose foot travels.
    pub radius: f32,
    /// Shortest contact (s): 0.16 s (4 frames at 25 fps); a shorter touch is
    /// a brush of the floor, too short to hold and ease.
    pub min_duration: f32,
    /// Shortest time between two contacts of one part (s): 0.12 s, for the
    /// hold to move from one place to the next over a few frames rather than
    /// jump.
    pub min_gap: f32,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            low_in: 0.03,
            low_out: 0.05,
            slow_in: 0.25,
            slow_out: 0.38,
            speed_window: 0.8,
            radius: 0.05,
            min_duration: 0.16,
            min_gap: 0.12,
        }
    }
}

/// One contact: the frames (of the clip it was found in) during which a part
/// of a foot stands, and where its anchor is held.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// The frames.
    pub frames: Range<usize>,
    /// Where the anchor is held (m, world).
    pub place: Vec3,
}

/// The foot contacts of a clip: per side and part, the contacts in time
/// order, without overlaps; and the floor they stand on.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Contacts {
    /// Per side (left, right) and part (heel, toe), the contacts.
    pub feet: [[Vec<Contact>; 2]; 2],
    /// The floor's height under each frame (m).
    pub floor: Vec<f32>,
}

impl Contacts {
    /// One part's contacts.
    pub fn of(&self, side: Side, part: FootPart) -> &[Contact] {
        &self.feet[side.index()][part.index()]
    }

    /// Every contact with its side and part.
    pub fn iter(&self) -> impl Iterator<Item = (Side, FootPart, &Contact)> {
        Side::BOTH.into_iter().flat_map(move |side| {
            FootPart::BOTH.into_iter().flat_map(move |part| {
                self.of(side, part)
                    .iter()
                    .map(move |contact| (side, part, contact))
            })
        })
    }

    /// One part's contacts as (first, last) frames, both included.
    pub fn frame_ranges(&self, side: Side, part: FootPart) -> Vec<(usize, usize)> {
        self.of(side, part)
            .iter()
            .filter(|c| !c.frames.is_empty())
            .map(|c| (c.frames.start, c.frames.end - 1))
            .collect()
    }

    /// Frames in contact, summed over both feet and both parts.
    pub fn frames(&self) -> usize {
        self.iter().map(|(_, _, c)| c.frames.len()).sum()
    }

    /// The contacts within `frames` of the clip, in the frames of the clip
    /// cut to them (a contact across either end is cut there).
    pub fn window(&self, frames: Range<usize>) -> Contacts {
        let within = |c: &Contact| {
            let (a, b) = (
                c.frames.start.max(frames.start),
                c.frames.end.min(frames.end),
            );
            (a < b).then(|| Contact {
                frames: a - frames.start..b - frames.start,
                place: c.place,
            })
        };
        Contacts {
            feet: self.feet.each_ref().map(|side| {
                side.each_ref()
                    .map(|part| part.iter().filter_map(within).collect())
            }),
            floor: self
                .floor
                .get(frames.start.min(self.floor.len())..frames.end.min(self.floor.len()))
                .unwrap_or_default()
                .to_vec(),
        }
    }
}

/// The floor's height under each frame of a clip (m): every [`FLOOR_STEP_S`],
/// [`crate::measure::feet::floor`] of the armature's heel and toe joints
/// over the [`FLOOR_WINDOW_S`] around it, interpolated linearly in between.
pub fn floor(armature: &Armature, clip: &Clip) -> Vec<f32> {
    let n = clip.poses.len();
    // Per frame, the lowest of the armature's heel and toe joints, in the
    // measures' centimetres (the floor is a measure's quantile of them).
    let lowest_cm: Vec<f64> = clip
        .poses
        .iter()
        .map(|pose| {
            let joints = armature.marker_positions(&armature.pose_globals(pose));
            Side::BOTH
                .iter()
                .flat_map(|side| side.heel_and_toe())
                .map(|j| f64::from(joints[j].y * 100.0))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let step = ((FLOOR_STEP_S * clip.fps).round() as usize).max(1);
    let half = ((FLOOR_WINDOW_S * clip.fps / 2.0).round() as usize).max(1);
    let knots: Vec<(usize, f32)> = (0..n)
        .step_by(step)
        .chain((n > 0).then_some(n - 1))
        .map(|c| {
            let around = c.saturating_sub(half)..(c + half + 1).min(n);
            (
                c,
                (floor_of(&mut lowest_cm[around].to_vec()) / 100.0) as f32,
            )
        })
        .collect();
    (0..n)
        .map(|i| {
            let next = knots.partition_point(|&(c, _)| c < i).min(knots.len() - 1);
            let (c1, h1) = knots[next];
            match next.checked_sub(1).map(|k| knots[k]) {
                Some((c0, h0)) if c1 > c0 => h0 + (h1 - h0) * (i - c0) as f32 / (c1 - c0) as f32,
                _ => h1,
            }
        })
        .collect()
}

/// How high a bone's head is above the floor with the feet flat on it: its
/// height above the lowest joint in the rest pose (m).
pub fn flat_height(armature: &Armature, bone: Bone) -> f32 {
    let rest = armature.rest_globals();
    let floor = armature
        .marker_positions(&rest)
        .iter()
        .map(|m| m.y)
        .fold(f32::INFINITY, f32::min);
    rest[bone.index()].position.y - floor
}

/// One side's foot over a clip, unlocked: per frame, each part's anchor,
/// how far the lower of the foot's heel and toe joints lies below it, and
/// the leg's hip.
struct Foot {
    anchor: [Vec<Vec3>; 2],
    low: [Vec<f32>; 2],
    hip: Vec<Vec3>,
    /// The leg's reach without softening ([`super::ik::Chain::firm_reach`]).
    reach: f32,
}

impl Foot {
    fn new(armature: &Armature, side: Side, globals: &[[Transform; BONE_COUNT]]) -> Foot {
        let [up, leg, foot, toe] = side.leg();
        let [heel_joint, toe_joint] = side.heel_and_toe();
        let mut anchor = [Vec::new(), Vec::new()];
        let mut low = [Vec::new(), Vec::new()];
        let hip = globals.iter().map(|g| g[up.index()].position).collect();
        let reach = (armature.lengths[up.index()] + armature.lengths[leg.index()])
            * (1.0 - super::ik::SOFT_ZONE);
        for g in globals {
            let (f, t) = (g[foot.index()], g[toe.index()]);
            let heel = f.position + f.rotation * armature.markers[heel_joint].1;
            let tip = t.position + t.rotation * armature.markers[toe_joint].1;
            let lowest = heel.y.min(tip.y);
            for (part, at) in [f.position, t.position].into_iter().enumerate() {
                anchor[part].push(at);
                low[part].push(lowest - at.y);
            }
        }
        Foot {
            anchor,
            low,
            hip,
            reach,
        }
    }

    /// A part's anchor's mean over `frames`, raised so that the foot held
    /// there keeps its heel and toe on or above the floor in all but
    /// [`FLOOR_SLACK`] of them.
    fn own_place(&self, part: FootPart, frames: &Range<usize>, floor: &[f32]) -> Vec3 {
        let mean = self.anchor[part.index()][frames.clone()]
            .iter()
            .copied()
            .sum::<Vec3>()
            / frames.len() as f32;
        let mut deficits: Vec<f32> = frames
            .clone()
            .map(|i| floor[i] - (mean.y + self.low[part.index()][i]))
            .collect();
        let deficit = quantile(&mut deficits, 1.0 - FLOOR_SLACK).unwrap_or(0.0);
        mean + Vec3::Y * deficit.max(0.0)
    }

    /// Whether the leg reaches its ankle in frame `i` with `part`'s anchor
    /// held at `place` and the foot otherwise as unlocked, the hips lowered
    /// by at most [`HIP_DROP_LIMIT`].
    fn reaches(&self, part: FootPart, place: Vec3, i: usize) -> bool {
        let ankle = place - self.anchor[part.index()][i] + self.anchor[FootPart::Heel.index()][i];
        drop_to_reach(self.hip[i], ankle, self.reach).is_some_and(|d| d <= HIP_DROP_LIMIT)
    }

    /// Where `part`'s anchor goes for the foot to stand flat with the other
    /// part's anchor at `other`: the foot's length from it, along the foot's
    /// mean direction over `frames`.
    fn flat_place(&self, part: FootPart, other: Vec3, frames: &Range<usize>) -> Vec3 {
        let [ankle, ball] = &self.anchor;
        let along: Vec3 = frames.clone().map(|i| ball[i] - ankle[i]).sum();
        let foot = along.normalize_or_zero() * ball[frames.start].distance(ankle[frames.start]);
        if part == FootPart::Toe {
            other + foot
        } else {
            other - foot
        }
    }
}

/// Finds the contacts of a clip's feet on the floor under it ([`floor`]).
pub fn detect(armature: &Armature, clip: &Clip, thresholds: &Thresholds) -> Contacts {
    let floor = floor(armature, clip);
    let n = clip.poses.len();
    let globals: Vec<_> = (0..n)
        .map(|i| armature.pose_globals(&clip.poses[i]))
        .collect();
    let frames = |seconds: f32| (seconds * clip.fps).round() as usize;
    let half = frames(thresholds.speed_window / 2.0).max(1);
    let (min_frames, gap) = (
        frames(thresholds.min_duration).max(1),
        frames(thresholds.min_gap),
    );
    let mut feet: [[Vec<Contact>; 2]; 2] = Default::default();
    for side in Side::BOTH {
        let foot = Foot::new(armature, side, &globals);
        let ranges = FootPart::BOTH.map(|part| {
            let at = &foot.anchor[part.index()];
            let standing = flat_height(armature, part.anchor(side));
            let speed = |i: usize| {
                let (a, b) = (i.saturating_sub(half), (i + half).min(n - 1));
                if a == b {
                    0.0
                } else {
                    at[b].distance(at[a]) * clip.fps / (b - a) as f32
                }
            };
            let found = hysteresis(
                n,
                gap,
                |i| {
                    let (h, v) = (at[i].y - floor[i] - standing, speed(i));
                    (
                        h <= thresholds.low_in && v <= thresholds.slow_in,
                        h <= thresholds.low_out && v <= thresholds.slow_out,
                    )
                },
                |range| {
                    let last = range.end - 1;
                    let mean = at[range.clone()].iter().copied().sum::<Vec3>() / range.len() as f32;
                    at[last].distance(mean) <= thresholds.radius && foot.reaches(part, mean, last)
                },
            );
            found
                .into_iter()
                .filter(|r| r.len() >= min_frames)
                .collect::<Vec<_>>()
        });
        // A smoothstep over k frames covers at most 1.5 / k of its way in a
        // frame.
        let frames_for =
            |distance: f32| gap.max((1.5 * distance * clip.fps / REPLANT_SPEED).ceil() as usize);
        feet[side.index()] = place(
            &foot,
            ranges,
            &floor,
            thresholds.radius,
            frames_for,
            min_frames,
        );
    }
    Contacts { feet, floor }
}

/// Places one foot's contacts (heel ranges, toe ranges), in the order they
/// start (see the module's documentation). A contact held elsewhere than
/// the contacts before it starts late enough for the hold to move between
/// the two places at no more than [`REPLANT_SPEED`]: `frames_for` gives the
/// frames that takes for a distance.
fn place(
    foot: &Foot,
    ranges: [Vec<Range<usize>>; 2],
    floor: &[f32],
    radius: f32,
    frames_for: impl Fn(f32) -> usize,
    min_frames: usize,
) -> [Vec<Contact>; 2] {
    let mut order: Vec<(FootPart, Range<usize>)> = FootPart::BOTH
        .into_iter()
        .zip(ranges)
        .flat_map(|(part, rs)| rs.into_iter().map(move |r| (part, r)))
        .collect();
    order.sort_by_key(|(part, r)| (r.start, *part));
    let mut placed: [Vec<Contact>; 2] = [Vec::new(), Vec::new()];
    for (part, frames) in order {
        if let Some(contact) = place_one(
            foot,
            &placed,
            part,
            frames,
            floor,
            radius,
            &frames_for,
            min_frames,
        ) {
            placed[part.index()].push(contact);
        }
    }
    for contacts in &mut placed {
        contacts.sort_by_key(|c| c.frames.start);
    }
    placed
}

/// Places one contact of `part` over `frames` given the contacts placed
/// before it (see [`place`]), trimmed to the frames over which the leg
/// reaches the place; `None` if too little of it is left.
#[allow(clippy::too_many_arguments)]
fn place_one(
    foot: &Foot,
    placed: &[Vec<Contact>; 2],
    part: FootPart,
    mut frames: Range<usize>,
    floor: &[f32],
    radius: f32,
    frames_for: &impl Fn(f32) -> usize,
    min_frames: usize,
) -> Option<Contact> {
    let other = part.other();
    let overlap = placed[other.index()]
        .iter()
        .map(|c| {
            (
                frames.start.max(c.frames.start)..frames.end.min(c.frames.end),
                c,
            )
        })
        .filter(|(o, _)| !o.is_empty())
        .max_by_key(|(o, _)| o.len());
    let own = foot.own_place(part, &frames, floor);
    let mut flat = overlap.and_then(|(o, c)| {
        let flat = foot.flat_place(part, c.place, &o);
        (flat.distance(own) <= radius).then_some((flat, c.frames.end))
    });
    // The leg must reach a flat place all through; else the contact is held
    // at its own place.
    if let Some((at, _)) = flat
        && !frames.clone().all(|i| foot.reaches(part, at, i))
    {
        flat = None;
    }
    // It starts after the part's last contact by as long as the hold takes
    // to move from that one's place to this one's, and, unless it stands
    // flat with one, after the other part's contacts likewise.
    let mut start = frames.start;
    if let Some(last) = placed[part.index()].last() {
        let to = flat.map_or(own, |(f, _)| f);
        start = start.max(last.frames.end + frames_for(last.place.distance(to)));
    }
    if flat.is_none() {
        for c in placed[other.index()].iter().rev().take(4) {
            let moved = foot.flat_place(part, c.place, &c.frames).distance(own);
            start = start.max(c.frames.end + frames_for(moved));
        }
    }
    frames.start = start;
    if let Some((at, until)) = flat
        && frames.start < until
    {
        return (frames.len() >= min_frames).then_some(Contact { frames, place: at });
    }
    // Its own place, over the longest stretch of frames from which the leg
    // reaches it (a few rounds, as the place moves with the stretch).
    for _ in 0..3 {
        if frames.len() < min_frames {
            return None;
        }
        let place = foot.own_place(part, &frames, floor);
        let reach: Vec<bool> = frames
            .clone()
            .map(|i| foot.reaches(part, place, i))
            .collect();
        if reach.iter().all(|&r| r) {
            return Some(Contact { frames, place });
        }
        let (mut best, mut run) = (0..0, frames.start);
        for (i, &r) in (frames.start..).zip(reach.iter().chain([&false])) {
            if !r {
                if i - run > best.len() {
                    best = run..i;
                }
                run = i + 1;
            }
        }
        frames = best;
    }
    None
}

/// The ranges of frames over which a state holds that starts where `test`'s
/// first flag is true and lasts while its second flag is and `keeps` accepts
/// the range so far; a new range starts at least `gap` frames after the last
/// one ended.
fn hysteresis(
    n: usize,
    gap: usize,
    test: impl Fn(usize) -> (bool, bool),
    keeps: impl Fn(&Range<usize>) -> bool,
) -> Vec<Range<usize>> {
    let mut ranges: Vec<Range<usize>> = Vec::new();
    let mut start: Option<usize> = None;
    for i in 0..n {
        let (enter, stay) = test(i);
        match start {
            None => {
                let free = ranges.last().is_none_or(|r| i >= r.end + gap);
                if enter && free {
                    start = Some(i);
                }
            }
            Some(s) => {
                if !stay || !keeps(&(s..i + 1)) {
                    ranges.push(s..i);
                    start = None;
                }
            }
        }
    }
    if let Some(s) = start {
        ranges.push(s..n);
    }
    ranges
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::fixtures::{sliding, solved, standing};

    #[test]
    fn hysteresis_starts_strict_and_ends_lenient() {
        // Enter below 1, stay below 2.
        let values = [3.0, 1.5, 0.5, 1.5, 1.8, 2.5, 0.5, 0.5, 1.9];
        let ranges = hysteresis(
            values.len(),
            0,
            |i| (values[i] < 1.0, values[i] < 2.0),
            |_| true,
        );
        assert_eq!(ranges, vec![2..5, 6..9]);
        // A gap of two frames after the first range delays the second.
        let ranges = hysteresis(
            values.len(),
            2,
            |i| (values[i] < 1.0, values[i] < 2.0),
            |_| true,
        );
        assert_eq!(ranges, vec![2..5, 7..9]);
    }

    #[test]
    fn a_standing_foot_is_in_contact_and_a_lifted_one_is_not() {
        let (armature, clip) = solved(50, |_| standing(Vec3::ZERO, 12.0));
        let contacts = detect(&armature, &clip, &Thresholds::default());
        for part in FootPart::BOTH {
            assert!(contacts.of(Side::Left, part).is_empty(), "{part:?}");
            let right = contacts.of(Side::Right, part);
            assert_eq!(right.len(), 1, "{part:?}: {right:?}");
            assert!(right[0].frames.len() >= 45, "{part:?}: {right:?}");
            let anchor =
                armature.pose_globals(&clip.poses[25])[part.anchor(Side::Right).index()].position;
            assert!(right[0].place.distance(anchor) < 1e-3, "{part:?}");
        }
    }

    #[test]
    fn a_glide_is_no_contact_and_a_slow_slide_is_held_in_short_stretches() {
        // 0.6 m/s along the floor: a glide.
        let (armature, clip) = solved(50, |k| standing(Vec3::Z * 2.4 * k as f32, 0.0));
        assert_eq!(detect(&armature, &clip, &Thresholds::default()).frames(), 0);
        // 0.1 m/s: contacts, each within the radius of its place.
        let thresholds = Thresholds::default();
        let (armature, clip) = sliding();
        let contacts = detect(&armature, &clip, &thresholds);
        assert!(contacts.frames() > 2 * 75, "{contacts:?}");
        for (side, part, contact) in contacts.iter() {
            for i in contact.frames.clone() {
                let at = armature.pose_globals(&clip.poses[i])[part.anchor(side).index()].position;
                assert!(at.distance(contact.place) <= 2.0 * thresholds.radius + 0.01);
            }
        }
        // Consecutive contacts of a part leave the minimum gap.
        let gap = (thresholds.min_gap * clip.fps).round() as usize;
        for side in Side::BOTH {
            for part in FootPart::BOTH {
                for w in contacts.of(side, part).windows(2) {
                    assert!(w[1].frames.start >= w[0].frames.end + gap);
                }
            }
        }
    }

    #[test]
    fn the_floor_follows_a_rising_dance() {
        // The whole dancer rises 20 cm over 40 s.
        let (armature, clip) = solved(1000, |k| {
            let mut p = standing(Vec3::ZERO, 0.0);
            for q in &mut p {
                q.y += 0.02 * k as f32;
            }
            p
        });
        let floor = floor(&armature, &clip);
        let lowest = |i: usize| {
            armature
                .marker_positions(&armature.pose_globals(&clip.poses[i]))
                .iter()
                .map(|m| m.y)
                .fold(f32::INFINITY, f32::min)
        };
        for i in [0, 300, 600, 999] {
            assert!(
                (floor[i] - lowest(i)).abs() < 0.03,
                "frame {i}: {} vs {}",
                floor[i],
                lowest(i)
            );
        }
        assert!(floor[999] - floor[0] > 0.15);
    }
}
