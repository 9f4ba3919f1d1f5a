//! The armature's animation: a pose of bone rotations per frame, at a frame
//! rate.

use glam::{Quat, Vec3};

use super::BONE_COUNT;
#[cfg(doc)]
use super::Bone;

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

/// Makes each quaternion key the short way round from the one before (q and
/// -q are the same rotation; LINEAR interpolation between keys needs the
/// short way).
pub fn short_way(keys: &mut [Quat]) {
    for k in 1..keys.len() {
        if keys[k].dot(keys[k - 1]) < 0.0 {
            keys[k] = -keys[k];
        }
    }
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
}
