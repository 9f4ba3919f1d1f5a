//! Foot locking: during each contact ([`super::contact`]) the part's anchor
//! keeps its place in the world ([`Contact::place`]), the legs reaching it by
//! two-bone IK ([`super::ik`]).
//!
//! - **Easing.** Before a contact and after it the anchor moves between
//!   where the unlocked pose has it and the held place with a smoothstep
//!   weight, over [`EASE_S`], or longer (up to [`EASE_LONGEST_S`]) where the
//!   anchor would otherwise move faster than [`CATCH_UP`] on top of its own
//!   motion; so nothing pops. Between two contacts of a part too close for
//!   that, the hold moves from the one's place to the other's.
//! - **Heel and toe.** Each anchor moves by its own hold's correction as
//!   much as its part is held, and by the other part's as much as that one
//!   is and its own is not: with the heel held the whole foot shifts with
//!   the ankle, with the toe held (the heel lifting) it shifts with the ball
//!   and pivots about it, with both held it spans the two places (the
//!   contacts are placed so that it can). The foot keeps its unlocked
//!   orientation, turned only to span its two anchors and, while held, less
//!   its frame-to-frame jitter (averaged over [`EASE_S`]). It is placed from
//!   the ankle while the heel is in contact, from the ball while only the
//!   toe is, and in between by how much each part is held.
//! - **Floor.** A heel that the lock would put below the floor
//!   ([`Contacts::floor`]) is raised by turning the foot about whichever
//!   anchor leads, a toe by bending the toe bone up about the ball; what is
//!   still below lifts the foot.
//! - **Legs.** Each leg reaches its ankle's place by [`Chain::reach_for`],
//!   the knee bending in its unlocked plane; the foot keeps the world
//!   orientation found above and the toe its local one.
//! - **Hips.** Where a held ankle is farther from the hip than the leg
//!   reaches without softening, the hips come down by as much as needed, at
//!   most [`HIP_DROP_LIMIT`], eased over [`EASE_S`] on either side; a free
//!   leg then bends to keep its foot where it was.

use glam::{Quat, Vec3, Vec4};

use super::Armature;
use super::armature::Transform;
use super::contact::{Contact, Contacts, HIP_DROP_LIMIT};
use super::ik::{Chain, arc, drop_to_reach, lift_about};
use crate::skeleton::{BONE_COUNT, Bone, Clip, FootPart, Pose, Side};

/// Seconds over which a contact's hold eases in before it and out after it
/// (at least).
pub const EASE_S: f32 = 0.2;

/// Fastest an anchor moves (m/s) towards or away from its hold on top of
/// its own motion while the hold eases in or out: well under the 0.25 m/s
/// at which a planted foot counts as skating, so that easing a foot to its
/// place does not make it skate.
pub const CATCH_UP: f32 = 0.1;

/// The longest easing, seconds.
pub const EASE_LONGEST_S: f32 = 0.5;

/// The smoothstep of `u` in [0, 1].
fn smoothstep(u: f32) -> f32 {
    let u = u.clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

/// One part of one foot over a clip: per frame, how much it is held (0
/// free, 1 held), where, and whether one of its contacts covers the frame.
struct Hold {
    weight: Vec<f32>,
    at: Vec<Vec3>,
    held: Vec<bool>,
}

impl Hold {
    /// The hold of one part's contacts over a clip at `fps` whose unlocked
    /// anchor is at `anchor` (see the module's documentation on easing).
    /// Between two contacts too close for the one to ease out and the next
    /// to ease in, the hold moves from the one's place to the next's without
    /// letting go.
    fn new(anchor: &[Vec3], contacts: &[Contact], fps: f32) -> Hold {
        let n = anchor.len();
        let (shortest, longest) = (
            (EASE_S * fps).round() as usize,
            (EASE_LONGEST_S * fps).round() as usize,
        );
        // A smoothstep over k frames covers at most 1.5 / k of its way in a
        // frame.
        let frames_for = |edge: usize, place: Vec3| {
            let needed = 1.5 * anchor[edge].distance(place) * fps / CATCH_UP;
            (needed.ceil() as usize).clamp(shortest, longest.max(shortest))
        };
        let ease =
            |away: usize, over: usize| smoothstep((over + 1 - away) as f32 / (over + 1) as f32);
        let mut weight = vec![0.0f32; n];
        let mut at = vec![Vec3::ZERO; n];
        let mut held = vec![false; n];
        let contacts: Vec<&Contact> = contacts
            .iter()
            .filter(|c| !c.frames.is_empty() && c.frames.end <= n)
            .collect();
        for (k, c) in contacts.iter().enumerate() {
            let (range, place) = (&c.frames, c.place);
            for i in range.clone() {
                (weight[i], at[i], held[i]) = (1.0, place, true);
            }
            let ease_out = frames_for(range.end - 1, place);
            match contacts.get(k + 1) {
                Some(next)
                    if next.frames.start
                        < range.end + ease_out + frames_for(next.frames.start, next.place) =>
                {
                    let gap = next.frames.start - range.end;
                    for i in range.end..next.frames.start {
                        let s = smoothstep((i + 1 - range.end) as f32 / (gap + 1) as f32);
                        (weight[i], at[i]) = (1.0, place.lerp(next.place, s));
                    }
                }
                _ => {
                    for i in range.end..(range.end + ease_out).min(n) {
                        (weight[i], at[i]) = (ease(i + 1 - range.end, ease_out), place);
                    }
                }
            }
            let joined = k > 0 && {
                let last = &contacts[k - 1].frames;
                range.start
                    < last.end
                        + frames_for(last.end - 1, contacts[k - 1].place)
                        + frames_for(range.start, place)
            };
            if !joined {
                let ease_in = frames_for(range.start, place);
                for i in range.start.saturating_sub(ease_in)..range.start {
                    let w = ease(range.start - i, ease_in);
                    if w > weight[i] {
                        (weight[i], at[i]) = (w, place);
                    }
                }
            }
        }
        Hold { weight, at, held }
    }
}

/// Where a foot goes in a frame: its ankle, its world rotation and its toe's
/// rotation relative to it.
#[derive(Debug, Clone, Copy)]
struct FootPlacement {
    ankle: Vec3,
    foot: Quat,
    toe: Quat,
}

impl FootPlacement {
    /// The foot kept out of the floor at height `floor` (see the module's
    /// documentation): the heel by a turn about the point `by_heel` of the
    /// way from the ball to the ankle, the toe by bending the toe bone.
    fn on_floor(self, armature: &Armature, side: Side, by_heel: f32, floor: f32) -> FootPlacement {
        let [_, _, _, toe] = side.leg();
        let [heel_joint, toe_joint] = side.heel_and_toe();
        let ball_offset = armature.offsets[toe.index()];
        let heel_offset = armature.markers[heel_joint].1;
        let tip_offset = armature.markers[toe_joint].1;
        let mut p = self;
        let ball = p.ankle + p.foot * ball_offset;
        let centre = ball.lerp(p.ankle, by_heel);
        let turn = lift_about(
            p.ankle + p.foot * heel_offset,
            centre,
            p.foot * Vec3::X,
            floor,
        );
        p.foot = (turn * p.foot).normalize();
        p.ankle = centre + turn * (p.ankle - centre);
        let ball = p.ankle + p.foot * ball_offset;
        let toe_world = p.foot * p.toe;
        let bend = lift_about(
            ball + toe_world * tip_offset,
            ball,
            toe_world * Vec3::X,
            floor,
        );
        p.toe = (p.foot.inverse() * bend * toe_world).normalize();
        let heel = p.ankle + p.foot * heel_offset;
        let tip = ball + p.foot * p.toe * tip_offset;
        p.ankle.y += (floor - heel.y.min(tip.y)).max(0.0);
        p
    }
}

/// Locks a clip's feet to their contacts, found in that clip: the clip with
/// every contact's anchor held (see the module's documentation).
pub fn lock(armature: &Armature, clip: &Clip, contacts: &Contacts) -> Clip {
    let n = clip.poses.len();
    let globals: Vec<[Transform; BONE_COUNT]> = (0..n)
        .map(|i| armature.pose_globals(&clip.poses[i]))
        .collect();
    let feet = Side::BOTH.map(|side| place_foot(armature, clip.fps, &globals, contacts, side));
    let ease = ((EASE_S * clip.fps).round() as usize).max(1);
    let need: Vec<f32> = (0..n)
        .map(|i| {
            Side::BOTH
                .into_iter()
                .filter_map(|side| {
                    let ankle = feet[side.index()][i]?.ankle;
                    let leg = chain(side, &globals[i]);
                    Some(drop_to_reach(leg.hip, ankle, leg.firm_reach()).unwrap_or(HIP_DROP_LIMIT))
                })
                .fold(0.0, f32::max)
                .min(HIP_DROP_LIMIT)
        })
        .collect();
    let drop = ease_peaks(&need, ease);
    let poses = (0..n)
        .map(|i| {
            let placed = [feet[0][i], feet[1][i]];
            pose(&clip.poses[i], &globals[i], placed, drop[i])
        })
        .collect();
    let mut locked = Clip {
        fps: clip.fps,
        poses,
    };
    locked.make_continuous();
    locked
}

/// Per frame, where one side's foot goes while a hold acts on it (None
/// where it is free).
fn place_foot(
    armature: &Armature,
    fps: f32,
    globals: &[[Transform; BONE_COUNT]],
    contacts: &Contacts,
    side: Side,
) -> Vec<Option<FootPlacement>> {
    let [_, _, foot, toe] = side.leg();
    let track =
        |bone: Bone| -> Vec<Vec3> { globals.iter().map(|g| g[bone.index()].position).collect() };
    let heel = Hold::new(&track(foot), contacts.of(side, FootPart::Heel), fps);
    let tip = Hold::new(&track(toe), contacts.of(side, FootPart::Toe), fps);
    let rotations: Vec<Quat> = globals.iter().map(|g| g[foot.index()].rotation).collect();
    let steady = smoothed(&rotations, ((EASE_S * fps).round() as usize).max(1));
    (0..globals.len())
        .map(|i| {
            let (wh, wt) = (heel.weight[i], tip.weight[i]);
            if wh == 0.0 && wt == 0.0 {
                return None;
            }
            let r0 = rotations[i].slerp(steady[i], wh.max(wt)).normalize();
            let a0 = globals[i][foot.index()].position;
            let ball = r0 * armature.offsets[toe.index()];
            let b0 = a0 + ball;
            let to_heel = if wh > 0.0 {
                heel.at[i] - a0
            } else {
                Vec3::ZERO
            };
            let to_toe = if wt > 0.0 { tip.at[i] - b0 } else { Vec3::ZERO };
            let ankle_aim = a0 + to_heel * wh + to_toe * (wt * (1.0 - wh));
            let ball_aim = b0 + to_toe * wt + to_heel * (wh * (1.0 - wt));
            let turn = arc(ball, ball_aim - ankle_aim);
            let by_heel = match (heel.held[i], tip.held[i]) {
                (true, _) => 1.0,
                (false, true) => 0.0,
                (false, false) => {
                    let (h, t) = (wh * (1.0 - wt), wt * (1.0 - wh));
                    if h + t > 0.0 { h / (h + t) } else { 1.0 }
                }
            };
            let placed = FootPlacement {
                ankle: (ball_aim - turn * ball).lerp(ankle_aim, by_heel),
                foot: (turn * r0).normalize(),
                toe: (rotations[i].inverse() * globals[i][toe.index()].rotation).normalize(),
            };
            Some(placed.on_floor(armature, side, by_heel, contacts.floor[i]))
        })
        .collect()
}

/// A frame's pose with the hips `drop` lower and each placed foot reached
/// (a free foot kept where it was if the hips come down).
fn pose(
    unlocked: &Pose,
    g: &[Transform; BONE_COUNT],
    placed: [Option<FootPlacement>; 2],
    drop: f32,
) -> Pose {
    let mut pose = *unlocked;
    let lowered = drop > 0.0;
    if !lowered && placed.iter().all(Option::is_none) {
        return pose;
    }
    let down = Vec3::Y * drop;
    pose.root -= down;
    for side in Side::BOTH {
        let [up, leg, foot, toe] = side.leg();
        let target = match placed[side.index()] {
            Some(p) => p,
            None if lowered => FootPlacement {
                ankle: g[foot.index()].position,
                foot: g[foot.index()].rotation,
                toe: unlocked.rotations[toe.index()],
            },
            None => continue,
        };
        let mut chain = chain(side, g);
        chain.hip -= down;
        chain.knee -= down;
        chain.ankle -= down;
        let turns = chain.reach_for(target.ankle);
        let hips = g[Bone::Hips.index()].rotation;
        let thigh = (turns.thigh * g[up.index()].rotation).normalize();
        let shin = (turns.shin * g[leg.index()].rotation).normalize();
        pose.rotations[up.index()] = (hips.inverse() * thigh).normalize();
        pose.rotations[leg.index()] = (thigh.inverse() * shin).normalize();
        pose.rotations[foot.index()] = (shin.inverse() * target.foot).normalize();
        pose.rotations[toe.index()] = target.toe;
    }
    pose
}

/// The leg chain of one side in a frame's world transforms.
fn chain(side: Side, g: &[Transform; BONE_COUNT]) -> Chain {
    let [up, leg, foot, _] = side.leg();
    Chain {
        hip: g[up.index()].position,
        knee: g[leg.index()].position,
        ankle: g[foot.index()].position,
        hinge: g[up.index()].rotation * Vec3::X,
    }
}

/// Rotations averaged over `half` frames either side with triangular weights
/// (each made to agree in sign with the frame's own first).
fn smoothed(rotations: &[Quat], half: usize) -> Vec<Quat> {
    let n = rotations.len();
    (0..n)
        .map(|i| {
            let centre = rotations[i];
            let from = i.saturating_sub(half);
            let mut sum = Vec4::ZERO;
            for (k, &q) in rotations.iter().enumerate().take(i + half + 1).skip(from) {
                let q = if q.dot(centre) < 0.0 { -q } else { q };
                sum += Vec4::from(q) * (half + 1 - k.abs_diff(i)) as f32;
            }
            Quat::from_vec4(sum).normalize()
        })
        .collect()
}

/// A curve at least as high as `need` everywhere that rises to each of its
/// peaks and falls from it by a smoothstep over `ease` frames: at each frame
/// the largest of `need[k]` weighted by the smoothstep of its distance from
/// `k`.
fn ease_peaks(need: &[f32], ease: usize) -> Vec<f32> {
    let n = need.len();
    let mut out = need.to_vec();
    for (k, &v) in need.iter().enumerate() {
        if v <= 0.0 {
            continue;
        }
        for d in 1..=ease {
            let w = smoothstep((ease + 1 - d) as f32 / (ease + 1) as f32) * v;
            if k >= d {
                out[k - d] = out[k - d].max(w);
            }
            if k + d < n {
                out[k + d] = out[k + d].max(w);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::contact::{REPLANT_SPEED, Thresholds, detect};
    use crate::retarget::fixtures::{sliding, solved, standing};

    #[test]
    fn a_slowly_sliding_dancer_keeps_its_feet_where_they_stand() {
        let (armature, clip) = sliding();
        let contacts = detect(&armature, &clip, &Thresholds::default());
        assert!(contacts.frames() > 0);
        let locked = lock(&armature, &clip, &contacts);
        assert_eq!(locked.poses.len(), clip.poses.len());
        for (side, part, contact) in contacts.iter() {
            for i in contact.frames.clone() {
                let at =
                    armature.pose_globals(&locked.poses[i])[part.anchor(side).index()].position;
                assert!(
                    at.distance(contact.place) < 2e-3,
                    "{side:?} {part:?} frame {i}"
                );
            }
        }
        // The legs do the work: the hips and everything above them move as
        // they did (the knees are bent, so no hip drop is needed).
        for (a, b) in clip.poses.iter().zip(&locked.poses) {
            assert!(a.root.distance(b.root) < 1e-6);
            for bone in Bone::ALL {
                if !Side::BOTH.iter().any(|s| s.leg().contains(&bone)) {
                    assert_eq!(a.rotations[bone.index()], b.rotations[bone.index()]);
                }
            }
        }
    }

    #[test]
    fn nothing_pops_between_holds() {
        let (armature, clip) = sliding();
        let contacts = detect(&armature, &clip, &Thresholds::default());
        let locked = lock(&armature, &clip, &contacts);
        // The unlocked ankles move 4 mm a frame; the locked ones at most that
        // plus what a smoothstep from one hold to the next adds at the
        // replanting speed (the easings from and to the unlocked pose are
        // slower).
        const { assert!(CATCH_UP < REPLANT_SPEED) };
        let bound = 0.004 + 1.5 * REPLANT_SPEED / clip.fps + 1e-3;
        for side in Side::BOTH {
            let ankle = side.leg()[2].index();
            for i in 1..locked.poses.len() {
                let step = armature.pose_globals(&locked.poses[i])[ankle]
                    .position
                    .distance(armature.pose_globals(&locked.poses[i - 1])[ankle].position);
                assert!(step <= bound, "{side:?} frame {i}: {step}");
            }
        }
    }

    #[test]
    fn a_free_foot_is_left_alone() {
        let (armature, clip) = solved(50, |_| standing(Vec3::ZERO, 12.0));
        let contacts = detect(&armature, &clip, &Thresholds::default());
        let locked = lock(&armature, &clip, &contacts);
        for (a, b) in clip.poses.iter().zip(&locked.poses) {
            for bone in Side::Left.leg() {
                assert_eq!(a.rotations[bone.index()], b.rotations[bone.index()]);
            }
        }
    }

    #[test]
    fn eased_peaks_cover_the_need_and_fall_off_smoothly() {
        let mut need = vec![0.0; 21];
        need[10] = 1.0;
        let eased = ease_peaks(&need, 4);
        assert_eq!(eased[10], 1.0);
        assert!(eased[8] > eased[7] && eased[7] > 0.0 && eased[5] == 0.0);
        assert_eq!(eased[9], eased[11]);
        for w in eased.windows(2) {
            assert!((w[1] - w[0]).abs() <= 1.5 / 5.0 + 1e-6);
        }
    }

    #[test]
    fn smoothing_keeps_a_steady_turn_and_removes_a_flip() {
        let steady: Vec<Quat> = (0..9)
            .map(|k| Quat::from_rotation_y(0.05 * k as f32))
            .collect();
        let s = smoothed(&steady, 2);
        assert!(s[4].angle_between(steady[4]) < 1e-4);
        let mut jitter = vec![Quat::IDENTITY; 9];
        jitter[4] = Quat::from_rotation_x(0.6);
        let s = smoothed(&jitter, 2);
        assert!(s[4].angle_between(Quat::IDENTITY) < 0.6 * 3.0 / 9.0 + 1e-3);
    }
}
