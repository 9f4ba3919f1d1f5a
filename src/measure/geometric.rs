//! The geometric features of AIST++ (Müller et al.'s boolean relational
//! features of a pose, 32 of them), on our 21 joints: per frame, whether a
//! joint lies in front of a plane, moves fast along a direction, or whether
//! two limbs make an angle in a range; a clip's feature vector is the share
//! of its frames where each holds.
//!
//! Adaptation to our skeleton: the SMPL joints the features name map to ours
//! as root = pelvis (midpoint of the two waist joints), hip = waist side,
//! chest = the waist joint (the sternum marker), belly = midpoint of pelvis
//! and chest, neck = midpoint of the shoulders, toes = toe; wrists, elbows,
//! shoulders, knees and ankles are themselves. Thresholds are multiples of
//! body lengths ([`Scale`]: humerus, shoulder width, hip width), as in
//! AIST++; velocity thresholds are those multiples per second, with true
//! velocities at 25 fps (AIST++ takes a 1/120 s frame time on 60 fps data).
//! The floor is the motion's lowest foot height ([`super::feet::floor`]).

use glam::DVec3;

use crate::features::FPS;
use crate::skeleton::joint::{
    ANKLE_LEFT, ANKLE_RIGHT, ELBOW_LEFT, ELBOW_RIGHT, KNEE_LEFT, KNEE_RIGHT, SHOULDER_LEFT,
    SHOULDER_RIGHT, TOE_LEFT, TOE_RIGHT, WAIST, WAIST_LEFT, WAIST_RIGHT, WRIST_LEFT, WRIST_RIGHT,
};

use crate::skeleton::Joints;

/// Number of geometric features.
pub const GEOMETRIC_DIMS: usize = 32;

/// The body lengths thresholds scale with (cm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    /// Humerus: shoulder to elbow.
    pub humerus: f64,
    /// Shoulder to shoulder.
    pub shoulders: f64,
    /// Hip to hip (the two waist joints).
    pub hips: f64,
}

impl Scale {
    /// The median lengths over the frames of a set of motions (all zero
    /// without frames).
    pub fn measure<'a>(motions: impl IntoIterator<Item = &'a [Joints]>) -> Scale {
        let (mut hl, mut sw, mut hw) = (Vec::new(), Vec::new(), Vec::new());
        for pose in motions.into_iter().flatten() {
            let p = |j: usize| v(pose[j]);
            hl.push(
                0.5 * (p(SHOULDER_LEFT).distance(p(ELBOW_LEFT))
                    + p(SHOULDER_RIGHT).distance(p(ELBOW_RIGHT))),
            );
            sw.push(p(SHOULDER_LEFT).distance(p(SHOULDER_RIGHT)));
            hw.push(p(WAIST_LEFT).distance(p(WAIST_RIGHT)));
        }
        let med = |mut x: Vec<f64>| crate::stats::median(&mut x).unwrap_or(0.0);
        Scale {
            humerus: med(hl),
            shoulders: med(sw),
            hips: med(hw),
        }
    }
}

fn v(p: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))
}

/// A point of the body the features name.
#[derive(Clone, Copy, Debug)]
enum At {
    Joint(usize),
    Root,
    Neck,
    Belly,
    /// The floor point under the origin.
    Floor,
    /// The origin, for directions.
    Zero,
    /// One unit up (+Y), for directions.
    Up,
    /// One unit down, for directions.
    Down,
}

use At::{Belly, Down, Floor, Joint, Neck, Root, Up, Zero};

const RSH: At = Joint(SHOULDER_RIGHT);
const LSH: At = Joint(SHOULDER_LEFT);
const REL: At = Joint(ELBOW_RIGHT);
const LEL: At = Joint(ELBOW_LEFT);
const RWR: At = Joint(WRIST_RIGHT);
const LWR: At = Joint(WRIST_LEFT);
const RHIP: At = Joint(WAIST_RIGHT);
const LHIP: At = Joint(WAIST_LEFT);
const RKN: At = Joint(KNEE_RIGHT);
const LKN: At = Joint(KNEE_LEFT);
const RAN: At = Joint(ANKLE_RIGHT);
const LAN: At = Joint(ANKLE_LEFT);
const RTO: At = Joint(TOE_RIGHT);
const LTO: At = Joint(TOE_LEFT);
const CHEST: At = Joint(WAIST);

/// The length a threshold is a multiple of.
#[derive(Clone, Copy, Debug)]
enum Unit {
    Humerus,
    Shoulders,
    Hips,
}

/// One relational feature.
#[derive(Clone, Copy, Debug)]
enum Relation {
    /// `d` is more than `k` units in front of the plane through `a`, `b`,
    /// `c` (normal `(b − a) × (c − a)`).
    Plane(At, At, At, At, f64, Unit),
    /// `d` is more than `k` units in front of the plane through `c` with
    /// normal `b − a`.
    NPlane(At, At, At, At, f64, Unit),
    /// The velocity of `d` relative to `c`, along `b − a`, exceeds `k`
    /// units per second.
    Move(At, At, At, At, f64, Unit),
    /// The velocity of `d` relative to `a`, along the normal of the plane
    /// through `a`, `b`, `c`, exceeds `k` units per second.
    NMove(At, At, At, At, f64, Unit),
    /// The angle between `b − a` and `d − c` lies in `[lo, hi]` degrees.
    Angle(At, At, At, At, f64, f64),
    /// The speed of a point exceeds `k` units per second.
    Fast(At, f64, Unit),
}

use Relation::{Angle, Fast, Move, NMove, NPlane, Plane};
use Unit::{Hips, Humerus, Shoulders};

/// The 32 features, in AIST++'s order.
const RELATIONS: [Relation; GEOMETRIC_DIMS] = [
    NMove(Neck, RHIP, LHIP, RWR, 1.8, Humerus),
    NMove(Neck, LHIP, RHIP, LWR, 1.8, Humerus),
    NPlane(CHEST, Neck, Neck, RWR, 0.2, Humerus),
    NPlane(CHEST, Neck, Neck, LWR, 0.2, Humerus),
    Move(Belly, CHEST, CHEST, RWR, 1.8, Humerus),
    Move(Belly, CHEST, CHEST, LWR, 1.8, Humerus),
    Angle(REL, RSH, REL, RWR, 0.0, 110.0),
    Angle(LEL, LSH, LEL, LWR, 0.0, 110.0),
    NPlane(LSH, RSH, LWR, RWR, 2.5, Shoulders),
    Move(LWR, RWR, RWR, LWR, 1.4, Humerus),
    Move(RWR, Root, LWR, Root, 1.4, Humerus),
    Move(LWR, Root, RWR, Root, 1.4, Humerus),
    Fast(RWR, 2.5, Humerus),
    Fast(LWR, 2.5, Humerus),
    Plane(Root, LHIP, LTO, RAN, 0.38, Humerus),
    Plane(Root, RHIP, RTO, LAN, 0.38, Humerus),
    NPlane(Zero, Up, Floor, RAN, 1.2, Humerus),
    NPlane(Zero, Up, Floor, LAN, 1.2, Humerus),
    NPlane(LHIP, RHIP, LAN, RAN, 2.1, Hips),
    Angle(RKN, RHIP, RKN, RAN, 0.0, 110.0),
    Angle(LKN, LHIP, LKN, LAN, 0.0, 110.0),
    Fast(RAN, 2.5, Humerus),
    Fast(LAN, 2.5, Humerus),
    Angle(Neck, Root, RSH, REL, 25.0, 180.0),
    Angle(Neck, Root, LSH, LEL, 25.0, 180.0),
    Angle(Neck, Root, RHIP, RKN, 50.0, 180.0),
    Angle(Neck, Root, LHIP, LKN, 50.0, 180.0),
    Plane(RAN, Neck, LAN, Root, 0.5, Humerus),
    Angle(Neck, Root, Zero, Up, 70.0, 110.0),
    NPlane(Zero, Down, Floor, RWR, -1.2, Humerus),
    NPlane(Zero, Down, Floor, LWR, -1.2, Humerus),
    Fast(Root, 2.3, Humerus),
];

/// Positions of a frame's named points.
struct Frame<'a> {
    pose: &'a Joints,
    floor: f64,
}

impl Frame<'_> {
    fn at(&self, at: At) -> DVec3 {
        let p = |j: usize| v(self.pose[j]);
        match at {
            Joint(j) => p(j),
            Root => 0.5 * (p(WAIST_LEFT) + p(WAIST_RIGHT)),
            Neck => 0.5 * (p(SHOULDER_LEFT) + p(SHOULDER_RIGHT)),
            Belly => 0.5 * (0.5 * (p(WAIST_LEFT) + p(WAIST_RIGHT)) + p(WAIST)),
            Floor => DVec3::new(0.0, self.floor, 0.0),
            Zero => DVec3::ZERO,
            Up => DVec3::Y,
            Down => -DVec3::Y,
        }
    }
}

fn unit_length(scale: &Scale, unit: Unit) -> f64 {
    match unit {
        Humerus => scale.humerus,
        Shoulders => scale.shoulders,
        Hips => scale.hips,
    }
}

/// Whether a relation holds at a frame, `before` being the previous frame
/// (for velocities).
fn holds(r: Relation, now: &Frame, before: &Frame, scale: &Scale) -> bool {
    let x = |a: At| now.at(a);
    let vel = |a: At| (now.at(a) - before.at(a)) * FPS;
    let normal = |a: At, b: At, c: At| (x(b) - x(a)).cross(x(c) - x(a)).normalize_or_zero();
    match r {
        Plane(a, b, c, d, k, u) => normal(a, b, c).dot(x(d) - x(a)) > k * unit_length(scale, u),
        NPlane(a, b, c, d, k, u) => {
            (x(b) - x(a)).normalize_or_zero().dot(x(d) - x(c)) > k * unit_length(scale, u)
        }
        Move(a, b, c, d, k, u) => {
            (x(b) - x(a)).normalize_or_zero().dot(vel(d) - vel(c)) > k * unit_length(scale, u)
        }
        NMove(a, b, c, d, k, u) => normal(a, b, c).dot(vel(d) - vel(a)) > k * unit_length(scale, u),
        Angle(a, b, c, d, lo, hi) => {
            let (p, q) = (x(b) - x(a), x(d) - x(c));
            if p.length() == 0.0 || q.length() == 0.0 {
                return false;
            }
            let deg = p.angle_between(q).to_degrees();
            (lo..=hi).contains(&deg)
        }
        Fast(a, k, u) => vel(a).length() > k * unit_length(scale, u),
    }
}

/// The geometric features of a clip: for each of the 32 relations, the
/// share of its frames (from the second on) where it holds; zeros for a clip
/// of fewer than two frames. `floor` is the floor height (cm).
pub fn geometric_features(poses: &[Joints], scale: &Scale, floor: f64) -> Vec<f64> {
    let mut out = vec![0.0; GEOMETRIC_DIMS];
    if poses.len() < 2 {
        return out;
    }
    let mut counts = [0usize; GEOMETRIC_DIMS];
    for w in poses.windows(2) {
        let before = Frame { pose: &w[0], floor };
        let now = Frame { pose: &w[1], floor };
        for (c, &r) in counts.iter_mut().zip(&RELATIONS) {
            if holds(r, &now, &before, scale) {
                *c += 1;
            }
        }
    }
    let n = (poses.len() - 1) as f64;
    for (o, c) in out.iter_mut().zip(counts) {
        *o = c as f64 / n;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::joint::{HEAD_LEFT, HEAD_RIGHT, JOINTS};

    /// A standing figure facing +Z, arms hanging, in cm.
    fn standing() -> Joints {
        let mut p = [[0.0f32; 3]; JOINTS];
        let side = |p: &mut Joints, l: usize, r: usize, y: f32, x: f32| {
            p[l] = [x, y, 0.0];
            p[r] = [-x, y, 0.0];
        };
        side(&mut p, HEAD_LEFT, HEAD_RIGHT, 165.0, 8.0);
        p[WAIST] = [0.0, 130.0, 0.0];
        side(&mut p, SHOULDER_LEFT, SHOULDER_RIGHT, 145.0, 20.0);
        side(&mut p, ELBOW_LEFT, ELBOW_RIGHT, 115.0, 22.0);
        side(&mut p, WRIST_LEFT, WRIST_RIGHT, 90.0, 22.0);
        side(
            &mut p,
            crate::skeleton::joint::HAND_LEFT,
            crate::skeleton::joint::HAND_RIGHT,
            82.0,
            22.0,
        );
        side(&mut p, WAIST_LEFT, WAIST_RIGHT, 95.0, 12.0);
        side(&mut p, KNEE_LEFT, KNEE_RIGHT, 50.0, 12.0);
        side(&mut p, ANKLE_LEFT, ANKLE_RIGHT, 8.0, 12.0);
        side(
            &mut p,
            crate::skeleton::joint::HEEL_LEFT,
            crate::skeleton::joint::HEEL_RIGHT,
            2.0,
            12.0,
        );
        p[TOE_LEFT] = [12.0, 2.0, 15.0];
        p[TOE_RIGHT] = [-12.0, 2.0, 15.0];
        p
    }

    #[test]
    fn a_still_standing_figure_has_only_its_static_relations() {
        let poses = vec![standing(); 10];
        let scale = Scale::measure([poses.as_slice()]);
        assert!((scale.humerus - (30.0f64.powi(2) + 4.0).sqrt()).abs() < 1e-6);
        let f = geometric_features(&poses, &scale, 2.0);
        assert_eq!(f.len(), GEOMETRIC_DIMS);
        assert!(f.iter().all(|&x| x == 0.0 || x == 1.0), "{f:?}");
        // Nearly straight elbows and knees (about 180° between the bones'
        // directions away from the joint) are outside 0-110°.
        assert_eq!(f[6], 0.0);
        assert_eq!(f[19], 0.0);
        // Nothing moves: every velocity relation is false.
        for i in [0, 1, 4, 5, 9, 10, 11, 12, 13, 21, 22, 31] {
            assert_eq!(f[i], 0.0, "feature {i}");
        }
        // Wrists hang at 88 cm over the floor, above 1.2 humerus (36 cm):
        // "wrist low" is false; ankles at 6 cm are not "raised".
        assert_eq!((f[16], f[17], f[29], f[30]), (0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn a_fast_right_wrist_and_a_raised_foot_are_seen() {
        let mut poses = vec![standing(); 5];
        for (t, p) in poses.iter_mut().enumerate() {
            // 10 cm a frame is 250 cm/s, above 2.5 humerus (75 cm) a second.
            p[WRIST_RIGHT][0] -= 10.0 * t as f32;
            p[ANKLE_LEFT][1] = 60.0;
        }
        let scale = Scale::measure([poses.as_slice()]);
        let f = geometric_features(&poses, &scale, 2.0);
        assert_eq!(f[12], 1.0);
        assert_eq!(f[13], 0.0);
        assert_eq!(f[17], 1.0);
        assert_eq!(f[16], 0.0);
    }
}
