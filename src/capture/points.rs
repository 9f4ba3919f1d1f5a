//! The dataset's 23 points from a BVH's bones, frame by frame, placed the
//! way our own armature places its markers (`retarget::Armature::fit`):
//!
//! | point | where |
//! |---|---|
//! | waist (2) | the Spine bone's head |
//! | shoulder, elbow, wrist | the upper arm's, forearm's and hand's heads |
//! | hand | the hand's tail |
//! | waist-left/right (7, 16) | the thighs' heads |
//! | knee, ankle | the shin's and foot's heads |
//! | toe | the toe bone's tail |
//! | heel | fixed in the foot: in the rest pose, behind, under and inside the ankle in the frame of the foot and the hip line ([`HEEL`]) |
//! | head-left/right (0, 1) | fixed in the head: in the rest pose, at the Head bone's head, half the head bone's length to either side |
//! | hand directions (21 right, 22 left) | fixed in the hand, at the dataset's median place in the frame of the elbow-wrist-hand plane ([`HAND_DIRECTION_RIGHT`], [`HAND_DIRECTION_LEFT`]) |
//!
//! A bone's tail is its End Site, its only child, or its middle-finger
//! child (see `skeleton::tail`). The centre is a weighted mean of the 21
//! joints ([`CENTRE_WEIGHTS`]).

use glam::{DMat3, DVec3};

use super::bvh::Bvh;
use super::names::Mapping;
use super::skeleton::{self, Tail, World};
use super::units::Convention;
use crate::skeleton::Bone;
use crate::skeleton::Side;
use crate::skeleton::joint::{self as joint, JOINTS, POINTS};

/// Where the heel marker sits from the ankle, in ankle-to-toe-tip lengths,
/// in the foot's frame: along the foot (ankle to toe tip; negative is
/// behind) and along the foot's up (the hip line, left, crossed with the
/// foot, in the dataset's axes; negative is below). The medians over every
/// frame of the dataset's 40 dances, both feet. The dataset's heel marker
/// also sits 0.38 lengths inside the ankle marker (which is on the outside
/// of the ankle); our armature keeps its heel in the foot's middle plane
/// (`Armature::fit`), and so does the importer. Measured in the rest pose's
/// foot and carried with the foot bone, so a standing foot's heel lands
/// near its toe's height.
pub const HEEL: [f64; 2] = [-0.042, -0.554];

/// Point 21 relative to the right wrist in the frame (x, y, z) of the hand:
/// y from wrist to hand, x normal to the elbow-wrist-hand plane
/// ((wrist − elbow) × y), z = x × y; in hand lengths. The dataset's
/// medians (in its axes), over frames where that plane is clear: 1.72,
/// −0.24, 6.12 cm for a 12.6 cm hand.
pub const HAND_DIRECTION_RIGHT: [f64; 3] = [0.136, -0.019, 0.484];

/// Point 22 relative to the left wrist, as [`HAND_DIRECTION_RIGHT`]: the
/// dataset's medians −1.27, 18.27, −3.32 cm for a 15.5 cm hand.
pub const HAND_DIRECTION_LEFT: [f64; 3] = [-0.082, 1.176, -0.214];

/// Weights of the 21 joints in the centre of mass, symmetric left/right:
/// head markers, waist, then one side's shoulder, elbow, wrist, hand, hip,
/// knee, ankle, heel, toe. The least-squares fit of the dataset's `center`
/// to its joints (sides averaged), which puts it within a mean 0.36 cm
/// (95th percentile 0.70 cm) of the dataset's own over all its frames; the
/// plain joint mean is 6.0 cm off (the dataset's centre sits 6 cm above it).
pub const CENTRE_WEIGHTS: [f64; 11] = [
    0.0559, 0.0976, 0.0475, 0.037, 0.0495, 0.0474, 0.0508, 0.0469, 0.0711, 0.0288, 0.0163,
];

/// The centre of mass of one frame's 21 joints.
pub fn centre(points: &[DVec3; POINTS]) -> DVec3 {
    let w = |i: usize| -> f64 {
        use joint::*;
        match i {
            HEAD_LEFT | HEAD_RIGHT => CENTRE_WEIGHTS[0],
            WAIST => CENTRE_WEIGHTS[1],
            SHOULDER_LEFT..=TOE_LEFT => CENTRE_WEIGHTS[2 + i - SHOULDER_LEFT],
            _ => CENTRE_WEIGHTS[2 + i - SHOULDER_RIGHT],
        }
    };
    let total: f64 = (0..JOINTS).map(w).sum();
    (0..JOINTS).map(|i| points[i] * w(i)).sum::<DVec3>() / total
}

/// The joints and tails of the bones the points come from, and the rest
/// pose's fixed offsets, in the dataset's axes and centimetres.
pub struct Placement<'a> {
    bvh: &'a Bvh,
    conv: Convention,
    joints: [usize; crate::skeleton::BONE_COUNT],
    head_tail: Tail,
    hand_tail: [Tail; 2],
    toe_tail: [Tail; 2],
    /// Head-left marker minus the Head joint, rest pose.
    head_side: DVec3,
    /// Heel minus ankle per side, rest pose.
    heel: [DVec3; 2],
}

/// The bones of one side: arm, forearm, hand, thigh, shin, foot, toe.
fn side_bones(side: Side) -> [Bone; 7] {
    let ([arm, fore, hand], [up, leg, foot, toe]) = (side.arm(), side.leg());
    [arm, fore, hand, up, leg, foot, toe]
}

impl<'a> Placement<'a> {
    /// The placement for a mapped skeleton; `Err` names a bone (as the file
    /// does) that has no tail.
    pub fn new(
        bvh: &'a Bvh,
        mapping: &Mapping,
        conv: Convention,
        tails: impl Fn(Bone) -> Result<Tail, String>,
    ) -> Result<Placement<'a>, String> {
        let joints = std::array::from_fn(|i| mapping.joints[i].unwrap_or(0));
        let mut p = Placement {
            bvh,
            conv,
            joints,
            head_tail: tails(Bone::Head)?,
            hand_tail: [tails(Bone::LeftHand)?, tails(Bone::RightHand)?],
            toe_tail: [tails(Bone::LeftToeBase)?, tails(Bone::RightToeBase)?],
            head_side: DVec3::ZERO,
            heel: [DVec3::ZERO; 2],
        };
        let rest = skeleton::pose(bvh, None);
        let at = |b: Bone| conv.point(rest[p.joints[b.index()]].position);
        let left = (at(Bone::LeftUpLeg) - at(Bone::RightUpLeg)).normalize_or_zero();
        let head = at(Bone::Head);
        let top = conv.point(p.head_tail.position(p.joints[Bone::Head.index()], &rest));
        let along = (top - head).normalize_or_zero();
        p.head_side =
            (left - along * left.dot(along)).normalize_or_zero() * 0.5 * head.distance(top);
        for side in Side::BOTH {
            let [_, _, foot, toe] = side.leg();
            let ankle = at(foot);
            let tip = conv.point(p.toe_tail[side.index()].position(p.joints[toe.index()], &rest));
            let length = tip.distance(ankle);
            let along = (tip - ankle).normalize_or_zero();
            let lateral = left.reject_from(along).normalize_or_zero();
            let up = lateral.cross(along);
            p.heel[side.index()] = (along * HEEL[0] + up * HEEL[1]) * length;
        }
        Ok(p)
    }

    /// The 23 points of every frame, in the dataset's axes and centimetres
    /// (the hand directions fixed in the hand from the frame where the
    /// hand's plane is clearest).
    pub fn frames(&self) -> Vec<[DVec3; POINTS]> {
        let n = self.bvh.frames();
        let mut out = Vec::with_capacity(n);
        let mut hand_rot: Vec<[DMat3; 2]> = Vec::with_capacity(n);
        for f in 0..n {
            let world = skeleton::pose(self.bvh, Some(self.bvh.row(f)));
            out.push(self.points(&world));
            hand_rot.push(Side::BOTH.map(|side| {
                let j = self.joints[side.arm()[2].index()];
                self.conv.rotation(DMat3::from_quat(world[j].rotation))
            }));
        }
        self.hand_directions(&mut out, &hand_rot);
        out
    }

    /// Points 0 to 20 of one frame (21 and 22 left at zero).
    fn points(&self, world: &[World]) -> [DVec3; POINTS] {
        let conv = &self.conv;
        let j = |b: Bone| self.joints[b.index()];
        let at = |b: Bone| conv.point(world[j(b)].position);
        let rot = |b: Bone| conv.rotation(DMat3::from_quat(world[j(b)].rotation));
        let mut p = [DVec3::ZERO; POINTS];
        let head = at(Bone::Head);
        let side = rot(Bone::Head) * self.head_side;
        p[joint::HEAD_LEFT] = head + side;
        p[joint::HEAD_RIGHT] = head - side;
        p[joint::WAIST] = at(Bone::Spine);
        for side in Side::BOTH {
            let s = side.index();
            let [arm, fore, hand, up, leg, foot, toe] = side_bones(side);
            let base = [joint::SHOULDER_LEFT, joint::SHOULDER_RIGHT][s];
            p[base] = at(arm);
            p[base + 1] = at(fore);
            p[base + 2] = at(hand);
            p[base + 3] = conv.point(self.hand_tail[s].position(j(hand), world));
            p[base + 4] = at(up);
            p[base + 5] = at(leg);
            p[base + 6] = at(foot);
            p[base + 7] = at(foot) + rot(foot) * self.heel[s];
            p[base + 8] = conv.point(self.toe_tail[s].position(j(toe), world));
        }
        p
    }

    /// Fills points 21 (right) and 22 (left) of every frame.
    fn hand_directions(&self, frames: &mut [[DVec3; POINTS]], hand_rot: &[[DMat3; 2]]) {
        for side in Side::BOTH.map(Side::index) {
            let [elbow, wrist, hand] = [
                [joint::ELBOW_LEFT, joint::WRIST_LEFT, joint::HAND_LEFT],
                [joint::ELBOW_RIGHT, joint::WRIST_RIGHT, joint::HAND_RIGHT],
            ][side];
            let (target, offset) = [
                (joint::HAND_DIRECTION_B, HAND_DIRECTION_LEFT),
                (joint::HAND_DIRECTION_A, HAND_DIRECTION_RIGHT),
            ][side];
            // The plane's normal where the hand bends most off the forearm.
            let normal = |p: &[DVec3; POINTS]| (p[wrist] - p[elbow]).cross(p[hand] - p[wrist]);
            let sine = |p: &[DVec3; POINTS]| {
                let d = (p[wrist] - p[elbow]).length() * (p[hand] - p[wrist]).length();
                if d > 0.0 { normal(p).length() / d } else { 0.0 }
            };
            let anchor = (0..frames.len())
                .max_by(|&a, &b| sine(&frames[a]).total_cmp(&sine(&frames[b])))
                .unwrap_or(0);
            let Some(first) = frames.get(anchor) else {
                return;
            };
            let x0 = normal(first).try_normalize().unwrap_or_else(|| {
                (first[hand] - first[wrist])
                    .try_normalize()
                    .map_or(DVec3::X, |v| v.any_orthonormal_vector())
            });
            let x0 = hand_rot[anchor][side].transpose() * x0;
            for (p, r) in frames.iter_mut().zip(hand_rot) {
                let along = p[hand] - p[wrist];
                let len = along.length();
                let y = along.normalize_or_zero();
                let x = r[side] * x0;
                let x = (x - y * x.dot(y)).normalize_or_zero();
                let z = x.cross(y);
                p[target] = p[wrist] + (x * offset[0] + y * offset[1] + z * offset[2]) * len;
            }
        }
    }
}
