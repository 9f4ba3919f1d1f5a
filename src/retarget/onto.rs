//! A dance put on a character: our armature's animation carried onto
//! another rig's nodes.
//!
//! Per frame, each mapped node is turned in the world so that its segment
//! (from its head to the head of the next mapped bone, or to its main child)
//! points where our bone's segment points, with the twist our bone has
//! turned since its rest pose; the rest poses may differ (T-pose or A-pose,
//! any local axes, any scale or units, facing +Z or -Z): the turn is taken
//! from each rig's own rest pose, in the character's axes
//! ([`Humanoid::axes`]). The node that carries the hips and legs moves as our
//! hips do, scaled by the ratio of the legs' lengths. Unmapped nodes keep
//! their rest transforms; a mapped bone that does not hang under its body
//! parent (an IK rig's foot) is placed where the body parent carries it.
//! While the dance's heel stands, the character's ankle is held still
//! (two-bone IK on its own thigh and shin, eased on before the contact and
//! off after it), so its feet do not slide on proportions other than ours:
//! where the copied pose put it when the contact began, or as far from
//! there towards where the dance puts it from the hip (our ankle's offset
//! from our hip, scaled) as keeps it within the leg's reach through the
//! contact ([`hold_points`]).

use glam::{Mat4, Quat, Vec3};

use super::Armature;
use super::Contacts;
use super::armature::Transform;
use super::ik::Chain;
use crate::character::rig::rotation_of;
use crate::character::{Humanoid, Rig};
use crate::skeleton::{BONE_COUNT, Bone, Clip, FootPart, Side};

/// A character's animation: per frame, the local rotation of every
/// animated node and the local translation of the moved ones.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeClip {
    /// Frames per second.
    pub fps: f32,
    /// Frames.
    pub frames: usize,
    /// The nodes turned, with their local rotation per frame.
    pub rotations: Vec<(usize, Vec<Quat>)>,
    /// The nodes moved, with their local translation per frame.
    pub translations: Vec<(usize, Vec<Vec3>)>,
    /// Character leg length over ours: the hips' path scale.
    pub leg_ratio: f32,
}

/// The next mapped bone down our chain from `bone` (its segment's end):
/// the first mapped bone among its main line of children.
fn segment_end(humanoid: &Humanoid, bone: Bone) -> Option<Bone> {
    use Bone::*;
    let line: &[Bone] = match bone {
        Hips => &[Spine, Spine1, Spine2, Neck, Head],
        Spine => &[Spine1, Spine2, Neck, Head],
        Spine1 => &[Spine2, Neck, Head],
        Spine2 => &[Neck, Head],
        Neck => &[Head],
        LeftShoulder => &[LeftArm],
        LeftArm => &[LeftForeArm],
        LeftForeArm => &[LeftHand],
        RightShoulder => &[RightArm],
        RightArm => &[RightForeArm],
        RightForeArm => &[RightHand],
        LeftUpLeg => &[LeftLeg],
        LeftLeg => &[LeftFoot],
        LeftFoot => &[LeftToeBase],
        RightUpLeg => &[RightLeg],
        RightLeg => &[RightFoot],
        RightFoot => &[RightToeBase],
        _ => &[],
    };
    line.iter()
        .copied()
        .find(|b| humanoid.bones[b.index()].is_some())
}

/// A node's main child: the one with the most nodes below it (`sizes`).
fn main_child(rig: &Rig, sizes: &[usize], node: usize) -> Option<usize> {
    rig.children[node]
        .iter()
        .copied()
        .filter(|&c| rig.position(c).distance(rig.position(node)) > 1e-6)
        .max_by_key(|&c| sizes[c])
}

/// Per node, the nodes at and below it (without recursion: a file may nest
/// its nodes deeply).
fn subtree_sizes(rig: &Rig) -> Vec<usize> {
    let mut sizes = vec![1usize; rig.nodes.len()];
    for &n in rig.order.iter().rev() {
        if let Some(p) = rig.nodes[n].parent {
            sizes[p] += sizes[n];
        }
    }
    sizes
}

/// The length of a rig's legs: hip to knee to ankle, both sides averaged.
fn leg_length(at: impl Fn(Bone) -> Option<Vec3>) -> Option<f32> {
    let mut sum = 0.0;
    for side in Side::BOTH {
        let [thigh, shin, foot, _] = side.leg();
        let (h, k) = (at(thigh)?, at(shin)?);
        sum += h.distance(k) + at(foot).map_or(h.distance(k), |a| k.distance(a));
    }
    Some(sum / 2.0)
}

/// How the dance's bones are carried onto the character's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Follow {
    /// Each bone points where the dance's bone points, whatever the two
    /// rests (a dance of ours: the character does what our dancer does).
    Directions,
    /// Where the two rests hold a bone within [`SAME_REST_DEG`] of each
    /// other, the bone keeps the character's own rest shape and takes the
    /// dance's turn since its rest, as VRM players turn a VRM Animation's
    /// bones: both rests are T-poses, and a body's own knees a little bent
    /// or shoulders a little raised are not part of the dance. Bones held
    /// otherwise at rest (an A-pose character's arms) point as
    /// [`Follow::Directions`] points them.
    Turns,
}

/// Within how many degrees two rests hold a bone alike ([`Follow::Turns`]).
pub const SAME_REST_DEG: f32 = 10.0;

/// Per mapped bone: the character's rest segment direction and ours (both
/// in the character's world), or `None` where the segment is degenerate.
struct Segment {
    bone: Bone,
    node: usize,
    end: Option<Bone>,
    /// Whether the bone keeps the character's rest shape and turns as ours
    /// turns from our rest ([`OWN_SHAPE`], [`Follow::Turns`]), rather than
    /// points where ours points.
    keeps_shape: bool,
    /// The character's rest world rotation, swung so its segment points
    /// along ours at rest (unswung where the bone keeps its shape).
    aligned: Quat,
    /// Our rest world rotation in the character's axes.
    our_rest: Quat,
    /// Our rest segment direction, character's axes.
    our_dir: Vec3,
}

/// The bones that keep the character's own rest shape and turn as ours
/// turn from our rest, rather than point where ours point: a foot's pitch
/// from ankle to toe is its own, so its sole rests on its floor as it does
/// at rest (and a VRM Animation's feet turn as VRM players turn them).
const OWN_SHAPE: [Bone; 4] = [
    Bone::LeftFoot,
    Bone::RightFoot,
    Bone::LeftToeBase,
    Bone::RightToeBase,
];

/// A character's leg that can be held: its thigh, shin and foot nodes, the
/// indices of the thigh's and shin's segments, the knee's hinge axis.
struct Leg {
    side: Side,
    nodes: [usize; 3],
    segments: [usize; 2],
    hinge: Vec3,
    /// The ankle's rest height along the character's up: where it stands
    /// with its sole on its floor.
    standing: f32,
    /// How far the ankle gets from the hip exactly ([`Chain::firm_reach`]).
    firm_reach: f32,
}

/// Where a leg's ankle could be held from a frame on: the leg's hip, and
/// the ankle where the copied pose puts it and where the dance puts it from
/// the hip (our ankle's offset from our hip, scaled), both at the height
/// the ankle stands at.
#[derive(Debug, Clone, Copy)]
struct Reach {
    hip: Vec3,
    copied: Vec3,
    danced: Vec3,
}

/// Per side and frame, the point a contact that starts there holds its
/// ankle at (`None` where none starts): of the points from where the copied
/// pose puts the ankle to where the dance puts it, the nearest the copied
/// pose that stays within the leg's firm reach of its hip all through the
/// contact; the dance's own point where none does.
///
/// The copied pose keeps the character's knee bent as ours is, but on legs
/// of other proportions (a short thigh on a long shin) a bent knee carries
/// the ankle farther from the hip than ours does: held there, the ankle can
/// fall out of reach as the hips travel over it. From the dance's point it
/// is within reach wherever ours is, at the cost of a knee bent otherwise.
fn hold_points(
    legs: &[Leg],
    planted: &[Vec<bool>; 2],
    track: &[[Option<Reach>; 2]],
) -> [Vec<Option<Vec3>>; 2] {
    // The points tried, evenly spaced from the copied pose's to the
    // dance's: a tenth of the way at a time.
    const STEPS: usize = 10;
    let mut points = [vec![None; track.len()], vec![None; track.len()]];
    for leg in legs {
        let s = leg.side.index();
        let on = &planted[s];
        let mut first = 0;
        while first < on.len() {
            if !on[first] {
                first += 1;
                continue;
            }
            let last = (first..on.len())
                .take_while(|&f| on[f])
                .last()
                .unwrap_or(first);
            if let Some(start) = track[first][s] {
                let reaches = |p: Vec3| {
                    track[first..=last]
                        .iter()
                        .filter_map(|r| r[s])
                        .all(|r| r.hip.distance(p) <= leg.firm_reach)
                };
                let point = (0..=STEPS)
                    .map(|k| start.copied.lerp(start.danced, k as f32 / STEPS as f32))
                    .find(|&p| reaches(p))
                    .unwrap_or(start.danced);
                points[s][first] = Some(point);
            }
            first = last + 1;
        }
    }
    points
}

/// Where a foot's ankle is held.
#[derive(Debug, Clone, Copy)]
enum AnkleHold {
    /// Where the dance puts it.
    Free,
    /// At this point, while the heel stands.
    At(Vec3),
    /// Let go at this point, `k` frames ago.
    Releasing(Vec3, usize),
}

/// What holding the feet needs: the legs, per side whether the heel
/// stands at each frame and where each contact holds its ankle
/// ([`hold_points`]).
struct Feet<'a> {
    legs: &'a [Leg],
    planted: &'a [Vec<bool>; 2],
    points: &'a [Vec<Option<Vec3>>; 2],
    /// Frames over which a foot eases onto its hold before a contact, and
    /// back to the copied pose after it: the foot lock's easing
    /// ([`super::lock::EASE_S`]) at the dance's frame rate.
    ease: usize,
}

/// Holds each planted ankle of the character at its contact's point
/// ([`hold_points`]; two-bone IK on the character's own leg); eases a foot
/// onto that point over the [`Feet::ease`] frames before the contact and
/// back to the copied pose over as many after it: turns the thighs' and
/// shins' entries of `want`. Whether any leg was turned.
fn hold_feet(
    feet: &Feet,
    frame: usize,
    world: &[Mat4],
    held: &mut [AnkleHold; 2],
    want: &mut [Quat],
) -> bool {
    let mut turned = false;
    for leg in feet.legs {
        let s = leg.side.index();
        let at = |n: usize| world[n].w_axis.truncate();
        let [hip, knee, ankle] = leg.nodes.map(at);
        let point = |f: usize| feet.points[s].get(f).copied().flatten();
        held[s] = match (held[s], feet.planted[s][frame]) {
            (AnkleHold::At(p), true) => AnkleHold::At(p),
            (_, true) => AnkleHold::At(point(frame).unwrap_or(ankle)),
            (AnkleHold::At(p), false) => AnkleHold::Releasing(p, 1),
            (AnkleHold::Releasing(p, k), false) if k < feet.ease => AnkleHold::Releasing(p, k + 1),
            _ => AnkleHold::Free,
        };
        let coming = (1..=feet.ease).find_map(|j| point(frame + j).map(|p| (j, p)));
        let ease = |k: usize, of: usize| k as f32 / of as f32;
        let target = match (held[s], coming) {
            (AnkleHold::Free, None) => continue,
            (AnkleHold::Free, Some((j, p))) => {
                ankle.lerp(p, ease(feet.ease + 1 - j, feet.ease + 1))
            }
            (AnkleHold::At(p), _) => p,
            (AnkleHold::Releasing(p, k), _) => p.lerp(ankle, ease(k, feet.ease)),
        };
        if target.distance(ankle) < 1e-6 {
            continue;
        }
        let chain = Chain {
            hip,
            knee,
            ankle,
            hinge: leg.hinge,
        };
        let turns = chain.reach_for(target);
        let [thigh, shin] = leg.segments;
        want[thigh] = (turns.thigh * want[thigh]).normalize();
        want[shin] = (turns.shin * want[shin]).normalize();
        turned = true;
    }
    turned
}

/// Our segment's direction from `bone` in a pose (`globals`), in the
/// character's axes: to the head of `end`, or along the bone without one.
fn our_dir(globals: &[Transform; BONE_COUNT], axes: Quat, bone: Bone, end: Option<Bone>) -> Vec3 {
    let g = globals[bone.index()];
    let d = match end {
        Some(e) => globals[e.index()].position - g.position,
        None => g.rotation * Vec3::Y,
    };
    axes * d.normalize_or(Vec3::Y)
}

/// The character's mapped nodes as segments: each one's rest swung to point
/// along ours at rest (the hips keep their own, and the bones that keep
/// their shape, [`OWN_SHAPE`] and those `follow` keeps).
fn segments(
    rig: &Rig,
    humanoid: &Humanoid,
    rest: &[Transform; BONE_COUNT],
    axes: Quat,
    follow: Follow,
) -> Vec<Segment> {
    let node_of = |b: Bone| humanoid.bones[b.index()];
    let sizes = subtree_sizes(rig);
    Bone::ALL
        .into_iter()
        .filter_map(|bone| {
            let node = node_of(bone)?;
            let end = segment_end(humanoid, bone);
            let their_end = end
                .and_then(node_of)
                .or_else(|| main_child(rig, &sizes, node))
                .map(|n| rig.position(n));
            let our = our_dir(rest, axes, bone, end);
            let their = their_end
                .and_then(|p| (p - rig.position(node)).try_normalize())
                .unwrap_or(our);
            let keeps_shape = OWN_SHAPE.contains(&bone)
                || (follow == Follow::Turns
                    && their.angle_between(our) <= SAME_REST_DEG.to_radians());
            // The hips keep their own rest orientation (the axes already say
            // which way the body faces).
            let swing = if bone == Bone::Hips || keeps_shape {
                Quat::IDENTITY
            } else {
                Quat::from_rotation_arc(their, our)
            };
            Some(Segment {
                bone,
                node,
                end,
                keeps_shape,
                aligned: swing * rig.rotation(node),
                our_rest: axes * rest[bone.index()].rotation,
                our_dir: our,
            })
        })
        .collect()
}

/// The character's leg length over ours (its height over ours where a leg
/// is not mapped): the scale of the hips' path.
fn leg_ratio(rig: &Rig, humanoid: &Humanoid, rest: &[Transform; BONE_COUNT]) -> f32 {
    let theirs = leg_length(|b| humanoid.bones[b.index()].map(|n| rig.position(n)));
    let ours = leg_length(|b| Some(rest[b.index()].position));
    match (theirs, ours) {
        (Some(t), Some(o)) if o > 0.0 => t / o,
        _ => humanoid.height / super::armature::DANCER_HEIGHT,
    }
}

/// Per detached node ([`Humanoid::detached`]), its body parent's node and
/// its rest transform relative to it.
fn detached_rest(rig: &Rig, humanoid: &Humanoid) -> Vec<(usize, usize, Mat4)> {
    let node_of = |b: Bone| humanoid.bones[b.index()];
    humanoid
        .detached
        .iter()
        .filter_map(|&b| {
            let node = node_of(b)?;
            let mut up = b.parent();
            while let Some(p) = up {
                if let Some(pn) = node_of(p) {
                    return Some((node, pn, rig.world[pn].inverse() * rig.world[node]));
                }
                up = p.parent();
            }
            None
        })
        .collect()
}

/// The legs whose thigh, shin and foot are all mapped, with the segments
/// of their thigh and shin.
fn legs(rig: &Rig, humanoid: &Humanoid, segments: &[Segment]) -> Vec<Leg> {
    let node_of = |b: Bone| humanoid.bones[b.index()];
    let mapped_of_node = |n: usize| segments.iter().position(|s| s.node == n);
    Side::BOTH
        .into_iter()
        .filter_map(|side| {
            let [thigh, shin, foot, _] = side.leg().map(node_of);
            let k = |n: Option<usize>| n.and_then(mapped_of_node);
            Some(Leg {
                side,
                nodes: [thigh?, shin?, foot?],
                segments: [k(thigh)?, k(shin)?],
                hinge: humanoid.axes.x_axis,
                standing: rig.position(foot?).dot(humanoid.axes.y_axis),
                firm_reach: Chain {
                    hip: rig.position(thigh?),
                    knee: rig.position(shin?),
                    ankle: rig.position(foot?),
                    hinge: humanoid.axes.x_axis,
                }
                .firm_reach(),
            })
        })
        .collect()
}

/// Per side and frame, whether the dance's heel stands.
fn planted(contacts: Option<&Contacts>, frames: usize) -> [Vec<bool>; 2] {
    Side::BOTH.map(|side| {
        let mut on = vec![false; frames];
        if let Some(c) = contacts {
            for (first, last) in c.frame_ranges(side, FootPart::Heel) {
                on.iter_mut()
                    .take(last + 1)
                    .skip(first)
                    .for_each(|p| *p = true);
            }
        }
        on
    })
}

/// Puts `clip`, danced on `armature`, on a character's rig, its bones
/// carried as `follow` says; with the dance's `contacts`, each ankle is held
/// on the character's own leg while its heel stands.
pub fn retarget(
    armature: &Armature,
    clip: &Clip,
    contacts: Option<&Contacts>,
    rig: &Rig,
    humanoid: &Humanoid,
    follow: Follow,
) -> NodeClip {
    let axes = Quat::from_mat3(&humanoid.axes).normalize();
    let rest = armature.rest_globals();
    let node_of = |b: Bone| humanoid.bones[b.index()];
    let segments = segments(rig, humanoid, &rest, axes, follow);
    let mapped_of_node = |n: usize| segments.iter().position(|s| s.node == n);
    let leg_ratio = leg_ratio(rig, humanoid, &rest);
    let mover = humanoid.mover;
    let mover_rest = rig.position(mover);
    let root_rest = rest[Bone::Hips.index()].position;
    let detached: Vec<usize> = humanoid
        .detached
        .iter()
        .filter_map(|&b| node_of(b))
        .collect();
    let detached_rel = detached_rest(rig, humanoid);

    let n = rig.nodes.len();
    let frames = clip.poses.len();
    let rotations: Vec<(usize, Vec<Quat>)> = segments
        .iter()
        .map(|s| (s.node, Vec::with_capacity(frames)))
        .collect();
    let mut moved: Vec<usize> = vec![mover];
    moved.extend(detached.iter().copied().filter(|&d| d != mover));
    let translations: Vec<(usize, Vec<Vec3>)> = moved
        .iter()
        .map(|&m| (m, Vec::with_capacity(frames)))
        .collect();
    let legs = legs(rig, humanoid, &segments);
    let planted = planted(contacts, frames);
    // Dances every frame: with the contacts' points, holding the feet;
    // without, copying the pose and noting where each leg could hold its
    // ankle from each frame.
    let dance = |points: Option<&[Vec<Option<Vec3>>; 2]>| {
        let mut rotations = rotations.clone();
        let mut translations = translations.clone();
        let mut track: Vec<[Option<Reach>; 2]> = Vec::with_capacity(frames);
        let mut held: [AnkleHold; 2] = [AnkleHold::Free, AnkleHold::Free];
        for (frame, pose) in clip.poses.iter().enumerate() {
            let globals = armature.pose_globals(pose);
            // The world rotation each mapped node should have.
            let mut want: Vec<Quat> = segments
                .iter()
                .map(|s| {
                    let now = axes * globals[s.bone.index()].rotation;
                    let turn = now * s.our_rest.inverse();
                    let q = turn * s.aligned;
                    if s.keeps_shape {
                        return q.normalize();
                    }
                    let target = our_dir(&globals, axes, s.bone, s.end);
                    (Quat::from_rotation_arc(turn * s.our_dir, target) * q).normalize()
                })
                .collect();
            let hips_at = mover_rest + axes * (pose.root - root_rest) * leg_ratio;
            let fk = |want: &[Quat]| {
                let mut world = rig.world.clone();
                let mut local_rot = vec![Quat::IDENTITY; n];
                let mut local_t = vec![Vec3::ZERO; n];
                let mut done = vec![false; n];
                // Parents first; a detached node waits for its body parent.
                let mut pending: Vec<usize> = rig
                    .order
                    .iter()
                    .copied()
                    .filter(|&i| rig.nodes[i].parent.is_none())
                    .collect();
                let mut waiting: Vec<usize> = Vec::new();
                let place = |i: usize,
                             world: &mut Vec<Mat4>,
                             local_rot: &mut Vec<Quat>,
                             local_t: &mut Vec<Vec3>| {
                    let node = &rig.nodes[i];
                    let parent = node.parent.map_or(Mat4::IDENTITY, |p| world[p]);
                    let parent_rot = rotation_of(&parent);
                    let mut rot = node.rest.rotation;
                    let mut t = node.rest.translation;
                    if let Some(k) = mapped_of_node(i) {
                        rot = (parent_rot.inverse() * want[k]).normalize();
                    }
                    let target = if i == mover {
                        Some(hips_at)
                    } else {
                        detached_rel
                            .iter()
                            .find(|(d, _, _)| *d == i)
                            .map(|(_, p, rel)| (world[*p] * *rel).w_axis.truncate())
                    };
                    if let Some(p) = target {
                        t = parent.inverse().transform_point3(p);
                    }
                    local_rot[i] = rot;
                    local_t[i] = t;
                    world[i] =
                        parent * Mat4::from_scale_rotation_translation(node.rest.scale, rot, t);
                };
                while let Some(i) = pending.pop() {
                    if detached.contains(&i)
                        && detached_rel.iter().any(|(d, p, _)| *d == i && !done[*p])
                    {
                        waiting.push(i);
                    } else {
                        place(i, &mut world, &mut local_rot, &mut local_t);
                        done[i] = true;
                        pending.extend(rig.children[i].iter().copied());
                    }
                    if pending.is_empty() {
                        // Detached nodes whose body parent is now placed.
                        let ready: Vec<usize> = waiting
                            .iter()
                            .copied()
                            .filter(|&w| detached_rel.iter().any(|(d, p, _)| *d == w && done[*p]))
                            .collect();
                        waiting.retain(|w| !ready.contains(w));
                        pending.extend(ready);
                    }
                }
                (world, local_rot, local_t)
            };
            let (_, local_rot, local_t) = {
                let (world, local_rot, local_t) = fk(&want);
                // The height each ankle stands at: its standing height, raised
                // or lowered as far as ours is from our rest (scaled), so that
                // a held foot stands on the character's floor at its soles,
                // not where our proportions put it.
                let heights = Side::BOTH.map(|side| {
                    let leg = legs.iter().find(|l| l.side == side);
                    let foot = side.leg()[2].index();
                    leg.map_or(0.0, |l| {
                        l.standing + (globals[foot].position.y - rest[foot].position.y) * leg_ratio
                    })
                });
                match points {
                    None => {
                        let up = humanoid.axes.y_axis;
                        let at_height = |p: Vec3, s: usize| p + up * (heights[s] - p.dot(up));
                        track.push(Side::BOTH.map(|side| {
                            let leg = legs.iter().find(|l| l.side == side)?;
                            let [hip, _, ankle] = leg.nodes.map(|n| world[n].w_axis.truncate());
                            let [thigh, _, foot, _] =
                                side.leg().map(|b| globals[b.index()].position);
                            let s = side.index();
                            Some(Reach {
                                hip,
                                copied: at_height(ankle, s),
                                danced: at_height(hip + axes * (foot - thigh) * leg_ratio, s),
                            })
                        }));
                        (world, local_rot, local_t)
                    }
                    Some(points) => {
                        let feet = Feet {
                            legs: &legs,
                            planted: &planted,
                            points,
                            ease: ((super::lock::EASE_S * clip.fps).round() as usize).max(1),
                        };
                        match hold_feet(&feet, frame, &world, &mut held, &mut want) {
                            true => fk(&want),
                            false => (world, local_rot, local_t),
                        }
                    }
                }
            };
            for (node, keys) in &mut rotations {
                keys.push(local_rot[*node]);
            }
            for (node, keys) in &mut translations {
                keys.push(local_t[*node]);
            }
        }
        (rotations, translations, track)
    };
    let (mut rotations, mut translations, track) = dance(None);
    if legs.iter().any(|l| planted[l.side.index()].contains(&true)) {
        let points = hold_points(&legs, &planted, &track);
        (rotations, translations, _) = dance(Some(&points));
    }
    for (_, keys) in &mut rotations {
        crate::skeleton::short_way(keys);
    }
    NodeClip {
        fps: clip.fps,
        frames,
        rotations,
        translations,
        leg_ratio,
    }
}
