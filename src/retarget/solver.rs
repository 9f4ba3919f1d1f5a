//! The solver: per frame, the root translation and each bone's rotation that
//! bring the armature onto the input joints.
//!
//! A bone's rotation is its swing (its +Y aimed, from where the solved parents
//! put its head, at the input point its child should reach) and a twist about
//! that direction taken from a second axis: the hip line for the pelvis, the
//! shoulder line for the chest, the head markers for the neck, the bend
//! plane's normal for arms and legs, and the hand-direction points (21, 22)
//! for hands. A foot's rotation is measured whole from its heel, ankle and
//! toe (the toe bone then bends towards the toe). Where a second axis is
//! unreliable (a limb almost straight, so its bend plane is mostly noise) it
//! is blended with the previous frame's axis, which keeps the twist steady;
//! bones with no second axis of their own take the smallest swing from their
//! parent.

use glam::{Quat, Vec3};

use super::armature::{Landmarks, Transform, foot_frame, frame_from};
use super::{Armature, BONE_COUNT, Bone, JOINT_COUNT, Motion, POINT_COUNT, RetargetError, joint};

/// Weight of the previous frame's twist axis for limbs and hands; the bend
/// axis has weight sin²(bend angle), so this takes over below 30 degrees.
const LIMB_INERTIA: f32 = 0.25;

/// Solves of each frame: the first with the root on the hips' midpoint, each
/// further one with the root moved by the mean offset of the joints.
const PASSES: usize = 4;

/// How far an elbow or knee moves from its captured place towards where the
/// wrist or ankle would be reached exactly.
const REACH: f32 = 0.3;

/// One frame of animation: the root's position and each bone's rotation
/// relative to its parent (the root's: relative to the world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position of the root (the hips' midpoint), metres.
    pub root: Vec3,
    /// Local rotation of each bone, indexed like [`Bone::ALL`].
    pub rotations: [Quat; BONE_COUNT],
}

/// An animation of the armature: poses at a fixed frame rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// Frames per second.
    pub fps: f32,
    /// One pose per frame.
    pub poses: Vec<Pose>,
}

impl Clip {
    /// Duration in seconds from the first frame to the last.
    pub fn duration(&self) -> f32 {
        self.poses.len().saturating_sub(1) as f32 / self.fps
    }

    /// Makes every bone's quaternion have a non-negative dot product with the
    /// previous frame's (q and -q are the same rotation; LINEAR
    /// interpolation between keys needs the short way round).
    pub fn make_continuous(&mut self) {
        for i in 1..self.poses.len() {
            let prev = self.poses[i - 1].rotations;
            for (q, p) in self.poses[i].rotations.iter_mut().zip(prev) {
                if q.dot(p) < 0.0 {
                    *q = -*q;
                }
            }
        }
    }

    /// World transforms of every bone at frame `i`.
    pub fn globals(&self, armature: &Armature, i: usize) -> [Transform; BONE_COUNT] {
        let pose = &self.poses[i];
        armature.globals(pose.root, &pose.rotations)
    }
}

/// Where a bone's orientation comes from in a frame. `tail` is the input
/// point the bone should reach: the bone's +Y aims at it from where the
/// solved parents put the bone's head, so that length mismatches do not add up
/// along a chain.
enum Rule {
    /// A full frame: +Y towards `tail`, local X from `x` made perpendicular to
    /// it, blended with the previous frame's X with weight `inertia`; the
    /// bone's rotation is that frame turned by `turn` about its own +Y.
    Frame {
        tail: Vec3,
        x: Vec3,
        inertia: f32,
        turn: Quat,
    },
    /// +Y towards `tail` by the smallest rotation from where the parent
    /// carries it.
    Swing { tail: Vec3 },
    /// A world rotation measured directly from the input.
    Fixed(Quat),
    /// No motion of its own relative to the parent.
    Follow,
}

/// Unit normal of the plane of a three-joint chain scaled by the square of
/// the sine of its bend angle, so that almost straight chains, whose plane is
/// mostly noise, give a very short vector.
fn bend(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let (u, f) = (b - a, c - b);
    let n = u.length() * f.length();
    if n > 0.0 {
        let normal = u.cross(f) / n;
        normal * normal.length()
    } else {
        Vec3::ZERO
    }
}

/// Unit vector, or zero.
fn unit(v: Vec3) -> Vec3 {
    v.normalize_or_zero()
}

/// The second axis towards a hand-direction point, if it was captured.
fn hand_axis(p: &[Vec3; POINT_COUNT], hand: usize, dir: usize) -> Option<Vec3> {
    p[dir].is_finite().then(|| unit(p[dir] - p[hand]))
}

fn rule(bone: Bone, p: &[Vec3; POINT_COUNT], l: &Landmarks, armature: &Armature) -> Rule {
    use Bone::*;
    use joint::*;
    let hips = unit(p[WAIST_LEFT] - p[WAIST_RIGHT]);
    let shoulders = unit(p[SHOULDER_LEFT] - p[SHOULDER_RIGHT]);
    let firm = |tail, x| Rule::Frame {
        tail,
        x,
        inertia: 0.0,
        turn: Quat::IDENTITY,
    };
    let steady = |tail, x| Rule::Frame {
        tail,
        x,
        inertia: LIMB_INERTIA,
        turn: Quat::IDENTITY,
    };
    let hand = |tail: Vec3, x: Option<Vec3>, side: usize| match x {
        Some(x) => Rule::Frame {
            tail,
            x,
            inertia: LIMB_INERTIA,
            turn: armature.hand_turn[side],
        },
        None => Rule::Swing { tail },
    };
    let foot = |side: usize, toe: usize| match foot_frame(p, side) {
        Some(m) => Rule::Fixed((Quat::from_mat3(&m) * armature.foot_pitch[side]).normalize()),
        None => Rule::Swing { tail: p[toe] },
    };
    match bone {
        LeftFoot => foot(0, TOE_LEFT),
        RightFoot => foot(1, TOE_RIGHT),
        Hips => firm(p[WAIST], hips),
        Spine => firm(l.neck_base, hips + shoulders),
        Spine1 => firm(l.neck_base, shoulders),
        Neck => firm(l.head_mid, p[HEAD_LEFT] - p[HEAD_RIGHT]),
        Spine2 | Head => Rule::Follow,
        LeftToeBase => Rule::Swing { tail: p[TOE_LEFT] },
        RightToeBase => Rule::Swing { tail: p[TOE_RIGHT] },
        LeftShoulder => Rule::Swing {
            tail: p[SHOULDER_LEFT],
        },
        RightShoulder => Rule::Swing {
            tail: p[SHOULDER_RIGHT],
        },
        LeftArm => steady(
            p[ELBOW_LEFT],
            bend(p[SHOULDER_LEFT], p[ELBOW_LEFT], p[WRIST_LEFT]),
        ),
        LeftForeArm => steady(
            p[WRIST_LEFT],
            bend(p[SHOULDER_LEFT], p[ELBOW_LEFT], p[WRIST_LEFT]),
        ),
        LeftHand => hand(p[HAND_LEFT], hand_axis(p, HAND_LEFT, HAND_DIRECTION_B), 0),
        RightArm => steady(
            p[ELBOW_RIGHT],
            bend(p[SHOULDER_RIGHT], p[ELBOW_RIGHT], p[WRIST_RIGHT]),
        ),
        RightForeArm => steady(
            p[WRIST_RIGHT],
            bend(p[SHOULDER_RIGHT], p[ELBOW_RIGHT], p[WRIST_RIGHT]),
        ),
        RightHand => hand(p[HAND_RIGHT], hand_axis(p, HAND_RIGHT, HAND_DIRECTION_A), 1),
        LeftUpLeg => steady(
            p[KNEE_LEFT],
            bend(p[WAIST_LEFT], p[KNEE_LEFT], p[ANKLE_LEFT]),
        ),
        LeftLeg => steady(
            p[ANKLE_LEFT],
            bend(p[WAIST_LEFT], p[KNEE_LEFT], p[ANKLE_LEFT]),
        ),
        RightUpLeg => steady(
            p[KNEE_RIGHT],
            bend(p[WAIST_RIGHT], p[KNEE_RIGHT], p[ANKLE_RIGHT]),
        ),
        RightLeg => steady(
            p[ANKLE_RIGHT],
            bend(p[WAIST_RIGHT], p[KNEE_RIGHT], p[ANKLE_RIGHT]),
        ),
    }
}

/// Solves a motion (centimetres) for an armature fitted to it: one pose per
/// input frame, at the motion's frame rate, with continuous quaternions.
///
/// Each frame is solved twice: first with the root on the hips' midpoint,
/// then with the root moved by the mean offset of the 21 joints from their
/// solved places, which spreads the error of bones whose captured length
/// strays from the armature's instead of leaving it all at the chains' ends.
pub fn solve(armature: &Armature, motion: &Motion) -> Result<Clip, RetargetError> {
    motion.validate()?;
    let mut poses = Vec::with_capacity(motion.frames.len());
    // Each bone's world rotation in the previous frame (for the twist's inertia).
    let mut previous: Option<[Quat; BONE_COUNT]> = None;
    let offsets = armature.offsets.map(|o| o / armature.scale);
    for points in &motion.frames {
        let landmarks = Landmarks::of(points);
        let mut root = landmarks.hip_mid;
        for _ in 1..PASSES {
            let (world, _) = solve_frame(armature, &offsets, points, &landmarks, root, previous);
            let solved = armature
                .marker_positions(&armature.globals(root * armature.scale, &to_local(&world)));
            root += (0..JOINT_COUNT)
                .map(|j| points[j] - solved[j] / armature.scale)
                .sum::<Vec3>()
                / JOINT_COUNT as f32;
        }
        let (world, local) = solve_frame(armature, &offsets, points, &landmarks, root, previous);
        previous = Some(world);
        poses.push(Pose {
            root: root * armature.scale,
            rotations: local,
        });
    }
    let mut clip = Clip {
        fps: motion.fps,
        poses,
    };
    clip.make_continuous();
    Ok(clip)
}

/// For the first bone of an arm or a leg, the input point its chain ends at
/// (wrist, ankle) and the chain's second bone.
fn two_bone(bone: Bone) -> Option<(usize, Bone)> {
    use joint::*;
    Some(match bone {
        Bone::LeftArm => (WRIST_LEFT, Bone::LeftForeArm),
        Bone::RightArm => (WRIST_RIGHT, Bone::RightForeArm),
        Bone::LeftUpLeg => (ANKLE_LEFT, Bone::LeftLeg),
        Bone::RightUpLeg => (ANKLE_RIGHT, Bone::RightLeg),
        _ => return None,
    })
}

/// Where the middle joint (elbow, knee) of a two-bone chain from `start`
/// with bone lengths `l1`, `l2` is aimed: part of the way ([`REACH`]) from
/// the captured middle joint `mid` to the place, bent towards `mid`, from
/// which the chain's end lands on `end` (or, out of reach, the chain points
/// straight at it).
fn reach(start: Vec3, mid: Vec3, end: Vec3, l1: f32, l2: f32) -> Vec3 {
    let to_end = end - start;
    let d = to_end.length();
    if d <= (l1 - l2).abs() || d < 1e-6 {
        return mid;
    }
    let u = to_end / d;
    let reached = if d >= l1 + l2 {
        start + u * l1
    } else {
        let Some(v) = (mid - start).reject_from_normalized(u).try_normalize() else {
            return mid;
        };
        let cos = ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d)).clamp(-1.0, 1.0);
        start + (u * cos + v * (1.0 - cos * cos).sqrt()) * l1
    };
    mid.lerp(reached, REACH)
}

/// Local rotations from world ones.
fn to_local(world: &[Quat; BONE_COUNT]) -> [Quat; BONE_COUNT] {
    std::array::from_fn(|i| match Bone::ALL[i].parent() {
        Some(p) => (world[p.index()].inverse() * world[i]).normalize(),
        None => world[i],
    })
}

/// Solves one frame with the root at `root` (centimetres): every bone's
/// world and local rotation.
fn solve_frame(
    armature: &Armature,
    offsets: &[Vec3; BONE_COUNT],
    points: &[Vec3; POINT_COUNT],
    landmarks: &Landmarks,
    root: Vec3,
    previous: Option<[Quat; BONE_COUNT]>,
) -> ([Quat; BONE_COUNT], [Quat; BONE_COUNT]) {
    let mut world = [Quat::IDENTITY; BONE_COUNT];
    // Solved head positions, in input centimetres.
    let mut head = [root; BONE_COUNT];
    for bone in Bone::ALL {
        let i = bone.index();
        let parent = bone.parent().map_or(Quat::IDENTITY, |p| world[p.index()]);
        if let Some(p) = bone.parent() {
            head[i] = head[p.index()] + parent * offsets[i];
        }
        // Where the parent alone would carry the bone.
        let carried = parent * armature.rest_local[i];
        let swing = |y: Vec3| {
            let from = carried * Vec3::Y;
            match y.try_normalize() {
                Some(y) => (Quat::from_rotation_arc(from, y) * carried).normalize(),
                None => carried,
            }
        };
        world[i] = match rule(bone, points, landmarks, armature) {
            Rule::Follow => carried,
            Rule::Fixed(q) => q,
            Rule::Swing { tail } => swing(tail - head[i]),
            Rule::Frame {
                tail,
                x,
                inertia,
                turn,
            } => {
                let tail = match two_bone(bone) {
                    Some((end, child)) => reach(
                        head[i],
                        tail,
                        points[end],
                        armature.lengths[i] / armature.scale,
                        armature.lengths[child.index()] / armature.scale,
                    ),
                    None => tail,
                };
                let y = tail - head[i];
                let before = previous.map_or(carried, |w| w[i]) * turn.inverse() * Vec3::X;
                match frame_from(y, x.reject_from_normalized(unit(y)) + before * inertia) {
                    Some(m) => (Quat::from_mat3(&m) * turn).normalize(),
                    None => swing(y),
                }
            }
        };
    }
    (world, to_local(&world))
}

/// Per frame, the distance in input centimetres from each of the 21 body
/// joints to where the solved armature puts it.
pub fn joint_errors(
    armature: &Armature,
    clip: &Clip,
    motion: &Motion,
) -> Vec<[f32; super::JOINT_COUNT]> {
    (0..clip.poses.len().min(motion.frames.len()))
        .map(|i| {
            let solved = armature.marker_positions(&clip.globals(armature, i));
            std::array::from_fn(|j| {
                solved[j].distance(motion.frames[i][j] * armature.scale) / armature.scale
            })
        })
        .collect()
}
