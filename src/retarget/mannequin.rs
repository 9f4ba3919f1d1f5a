//! A low-poly mannequin skinned to the armature, so that a dance is visible in
//! any viewer: one capsule per bone plus one across the pelvis, in the rest
//! pose, each vertex weighted to its bone and, near the bone's head, partly to
//! the parent so that joints bend smoothly.

use std::f32::consts::{FRAC_PI_2, TAU};

use glam::Vec3;

use super::Armature;
use crate::skeleton::Bone;

/// Points around each ring of a capsule.
const SEGMENTS: usize = 10;
/// Rings on each half-sphere end of a capsule.
const CAP_RINGS: usize = 3;
/// Fraction of a bone, from its head, whose vertices share weight with the
/// parent bone.
const BLEND: f32 = 0.25;

/// A triangle mesh with normals and four joint influences per vertex; joint
/// numbers are indices of [`Bone::ALL`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions in the rest pose, metres.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Up to four bones influencing each vertex.
    pub joints: Vec<[u8; 4]>,
    /// Their weights, summing to 1.
    pub weights: Vec<[f32; 4]>,
    /// Counter-clockwise triangles, three vertex indices each.
    pub indices: Vec<u16>,
}

/// Radius of a bone's capsule, metres (for a 1.62 m dancer).
fn radius(bone: Bone) -> f32 {
    use Bone::*;
    match bone {
        Hips => 0.095,
        Spine => 0.10,
        Spine1 => 0.105,
        Spine2 => 0.11,
        Neck => 0.045,
        Head => 0.085,
        LeftShoulder | RightShoulder => 0.045,
        LeftArm | RightArm => 0.042,
        LeftForeArm | RightForeArm => 0.035,
        LeftHand | RightHand => 0.03,
        LeftUpLeg | RightUpLeg => 0.065,
        LeftLeg | RightLeg => 0.048,
        LeftFoot | RightFoot => 0.038,
        LeftToeBase | RightToeBase => 0.03,
    }
}

impl Mesh {
    /// The mannequin for an armature, in the armature's rest pose.
    pub fn mannequin(armature: &Armature) -> Mesh {
        let rest = armature.rest_globals();
        let mut mesh = Mesh::default();
        for bone in Bone::ALL {
            let g = rest[bone.index()];
            let tail = g.position + g.rotation * armature.tail(bone);
            mesh.capsule(
                armature,
                bone,
                g.position,
                tail,
                g.rotation * Vec3::Z,
                radius(bone),
            );
        }
        let left = rest[Bone::LeftUpLeg.index()].position;
        let right = rest[Bone::RightUpLeg.index()].position;
        mesh.capsule(
            armature,
            Bone::Hips,
            right,
            left,
            Vec3::Z,
            radius(Bone::Hips) * 0.85,
        );
        mesh
    }

    /// Appends a capsule from `a` to `b` of radius `r` bound to `bone`;
    /// `side` is any direction not along the axis.
    fn capsule(&mut self, armature: &Armature, bone: Bone, a: Vec3, b: Vec3, side: Vec3, r: f32) {
        let axis = (b - a).normalize_or(Vec3::Y);
        let e1 = side
            .reject_from_normalized(axis)
            .normalize_or(axis.any_orthonormal_vector());
        let e2 = axis.cross(e1);
        let head = armature_head(armature, bone);
        let base = self.positions.len();
        let vertex = |mesh: &mut Mesh, centre: Vec3, n: Vec3| {
            let p = centre + n * r;
            mesh.positions.push(p.to_array());
            mesh.normals.push(n.to_array());
            mesh.skin(armature, bone, head, p);
        };
        vertex(self, a, -axis);
        let ring_angles = (1..=CAP_RINGS)
            .map(|i| (a, -FRAC_PI_2 + FRAC_PI_2 * i as f32 / CAP_RINGS as f32))
            .chain((0..CAP_RINGS).map(|i| (b, FRAC_PI_2 * i as f32 / CAP_RINGS as f32)));
        let mut rings = 0;
        for (centre, lat) in ring_angles {
            for s in 0..SEGMENTS {
                let lon = TAU * s as f32 / SEGMENTS as f32;
                let n = (e1 * lon.cos() + e2 * lon.sin()) * lat.cos() + axis * lat.sin();
                vertex(self, centre, n.normalize());
            }
            rings += 1;
        }
        vertex(self, b, axis);
        let ring = |j: usize, s: usize| (base + 1 + j * SEGMENTS + s % SEGMENTS) as u16;
        let (pole_a, pole_b) = (base as u16, (base + 1 + rings * SEGMENTS) as u16);
        for s in 0..SEGMENTS {
            self.indices.extend([pole_a, ring(0, s + 1), ring(0, s)]);
            for j in 0..rings - 1 {
                self.indices
                    .extend([ring(j, s), ring(j, s + 1), ring(j + 1, s + 1)]);
                self.indices
                    .extend([ring(j, s), ring(j + 1, s + 1), ring(j + 1, s)]);
            }
            self.indices
                .extend([ring(rings - 1, s), ring(rings - 1, s + 1), pole_b]);
        }
    }

    /// Weights of a new vertex at `p` on `bone`'s capsule.
    fn skin(&mut self, armature: &Armature, bone: Bone, head: (Vec3, Vec3), p: Vec3) {
        let length = armature.lengths[bone.index()].max(f32::EPSILON);
        let t = ((p - head.0).dot(head.1) / length).clamp(0.0, 1.0);
        let share = 0.5 * (1.0 - t / BLEND).max(0.0);
        match bone.parent() {
            Some(parent) if share > 0.0 => {
                self.joints
                    .push([bone.index() as u8, parent.index() as u8, 0, 0]);
                self.weights.push([1.0 - share, share, 0.0, 0.0]);
            }
            _ => {
                self.joints.push([bone.index() as u8, 0, 0, 0]);
                self.weights.push([1.0, 0.0, 0.0, 0.0]);
            }
        }
    }
}

/// A bone's head and direction in the rest pose.
fn armature_head(armature: &Armature, bone: Bone) -> (Vec3, Vec3) {
    let g = armature.rest_globals()[bone.index()];
    (g.position, g.rotation * Vec3::Y)
}
