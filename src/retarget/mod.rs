//! Retargeting: world joint positions per frame in, an animated armature out.
//!
//! - [`armature`]: the humanoid skeleton (Mixamo bone names), its T-pose rest
//!   pose fitted to a motion's median proportions, and forward kinematics;
//! - [`solver`]: per frame, the root translation and every bone's rotation;
//! - [`mannequin`]: a skinned low-poly body bound to the armature.
//!
//! The input is plain joint positions ([`Motion`]), so the dataset's dances
//! and generated ones go through the same stage.

pub mod armature;
pub mod mannequin;
pub mod solver;

use glam::Vec3;

pub use armature::{Armature, BONE_COUNT, Bone};
pub use solver::{Clip, Pose, solve};

/// Number of points per frame of a [`Motion`]: the dataset's 21 joints plus the
/// two hand-direction points.
pub const POINT_COUNT: usize = 23;

/// Number of body joints (points 0..=20) the armature reproduces.
pub const JOINT_COUNT: usize = 21;

/// Indices of the points of one frame, in the dataset's order.
pub mod joint {
    /// Left side of the head.
    pub const HEAD_LEFT: usize = 0;
    /// Right side of the head.
    pub const HEAD_RIGHT: usize = 1;
    /// Mid-torso (between T10 and the sternum).
    pub const WAIST: usize = 2;
    /// Left shoulder.
    pub const SHOULDER_LEFT: usize = 3;
    /// Left elbow.
    pub const ELBOW_LEFT: usize = 4;
    /// Left wrist.
    pub const WRIST_LEFT: usize = 5;
    /// Left hand.
    pub const HAND_LEFT: usize = 6;
    /// Left side of the pelvis.
    pub const HIP_LEFT: usize = 7;
    /// Left knee.
    pub const KNEE_LEFT: usize = 8;
    /// Left ankle.
    pub const ANKLE_LEFT: usize = 9;
    /// Left heel.
    pub const HEEL_LEFT: usize = 10;
    /// Left toe.
    pub const TOE_LEFT: usize = 11;
    /// Right shoulder.
    pub const SHOULDER_RIGHT: usize = 12;
    /// Right elbow.
    pub const ELBOW_RIGHT: usize = 13;
    /// Right wrist.
    pub const WRIST_RIGHT: usize = 14;
    /// Right hand.
    pub const HAND_RIGHT: usize = 15;
    /// Right side of the pelvis.
    pub const HIP_RIGHT: usize = 16;
    /// Right knee.
    pub const KNEE_RIGHT: usize = 17;
    /// Right ankle.
    pub const ANKLE_RIGHT: usize = 18;
    /// Right heel.
    pub const HEEL_RIGHT: usize = 19;
    /// Right toe.
    pub const TOE_RIGHT: usize = 20;
    /// Hand-direction point near the right hand.
    pub const HAND_DIR_RIGHT: usize = 21;
    /// Hand-direction point near the left hand.
    pub const HAND_DIR_LEFT: usize = 22;
}

/// A dance as joint positions: per frame the 23 points in the dataset's order,
/// in centimetres, +Y up, at `fps` frames per second.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Points per frame.
    pub frames: Vec<[Vec3; POINT_COUNT]>,
    /// Frames per second.
    pub fps: f32,
}

impl Motion {
    /// Checks that the motion has frames, a positive frame rate and finite body
    /// joints (the hand-direction points may be missing, as NaN).
    pub fn validate(&self) -> Result<(), RetargetError> {
        if self.frames.is_empty() {
            return Err(RetargetError::Empty);
        }
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(RetargetError::FrameRate(self.fps));
        }
        for (frame, points) in self.frames.iter().enumerate() {
            if let Some(point) = points[..JOINT_COUNT].iter().position(|p| !p.is_finite()) {
                return Err(RetargetError::NotFinite { frame, point });
            }
        }
        Ok(())
    }

    /// Builds a motion from plain arrays (as the dataset loader gives them).
    pub fn from_arrays(frames: &[[[f32; 3]; POINT_COUNT]], fps: f32) -> Motion {
        let frames = frames
            .iter()
            .map(|f| std::array::from_fn(|i| Vec3::from_array(f[i])))
            .collect();
        Motion { frames, fps }
    }

    /// Rotates the motion about +Y and shifts it on the floor so that in its
    /// first frame the dancer's pelvis is above the origin and faces +Z.
    pub fn facing_plus_z(&self) -> Motion {
        let Some(first) = self.frames.first() else {
            return self.clone();
        };
        let centre = (first[joint::HIP_LEFT] + first[joint::HIP_RIGHT]) * 0.5;
        let left = first[joint::HIP_LEFT] - first[joint::HIP_RIGHT];
        // Forward = left x up, flattened on the floor.
        let facing = left.cross(Vec3::Y).with_y(0.0);
        let yaw = if facing.length_squared() > 1e-12 {
            facing.x.atan2(facing.z)
        } else {
            0.0
        };
        let turn = glam::Quat::from_rotation_y(-yaw);
        let shift = Vec3::new(centre.x, 0.0, centre.z);
        let frames = self
            .frames
            .iter()
            .map(|f| std::array::from_fn(|i| turn * (f[i] - shift)))
            .collect();
        Motion {
            frames,
            fps: self.fps,
        }
    }
}

/// What can go wrong while retargeting.
#[derive(Debug, thiserror::Error)]
pub enum RetargetError {
    /// The motion has no frames.
    #[error("the motion has no frames")]
    Empty,
    /// The frame rate is not a positive number.
    #[error("invalid frame rate {0}")]
    FrameRate(f32),
    /// A point is not a finite number.
    #[error("frame {frame}, point {point}: not a finite position")]
    NotFinite {
        /// Frame index.
        frame: usize,
        /// Point index.
        point: usize,
    },
    /// A bone has no usable length in any frame.
    #[error("bone {0} has zero length in every frame")]
    Degenerate(&'static str),
}
