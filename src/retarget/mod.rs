//! Retargeting: world joint positions per frame in, an animated armature out.
//!
//! - [`armature`]: the humanoid skeleton (Mixamo bone names), its T-pose rest
//!   pose fitted to a motion's median proportions, and forward kinematics;
//! - [`solver`]: per frame, the root translation and every bone's rotation;
//! - [`contact`]: when each foot's heel and toe stand on the floor;
//! - [`lock`]: the feet held in place over their contacts, the legs reaching
//!   by [`ik`] (analytic two-bone IK);
//! - [`mannequin`]: a skinned low-poly body bound to the armature;
//! - [`onto`]: the armature's animation carried onto a character's rig;
//! - [`played`]: a VRM Animation read back as a dance of the armature.
//!
//! The input is plain joint positions ([`Motion`]), so the dataset's dances
//! and generated ones go through the same stage.

pub mod armature;
pub mod contact;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod ik;
pub mod lock;
pub mod mannequin;
pub mod onto;
pub mod played;
pub mod solver;
pub mod travel;

use glam::Vec3;

pub use armature::Armature;
pub use contact::Contacts;
pub use solver::solve;

use crate::skeleton::Clip;

/// Finds a clip's foot contacts ([`contact::detect`] with the default
/// thresholds) and locks its feet to them ([`lock::lock`]): the locked clip
/// and the contacts, in the clip's frames.
pub fn plant_feet(armature: &Armature, clip: &Clip) -> (Clip, Contacts) {
    let contacts = contact::detect(armature, clip, &contact::Thresholds::default());
    (lock::lock(armature, clip, &contacts), contacts)
}

use crate::skeleton::joint::{self, JOINTS, Joints, POINTS, Points};

/// A dance as joint positions: per frame the 23 points in the dataset's order,
/// in centimetres, +Y up, at `fps` frames per second.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Points per frame.
    pub frames: Vec<[Vec3; POINTS]>,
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
            if let Some(point) = points[..JOINTS].iter().position(|p| !p.is_finite()) {
                return Err(RetargetError::NotFinite { frame, point });
            }
        }
        Ok(())
    }

    /// Builds a motion from plain arrays (as the dataset loader gives them).
    pub fn from_arrays(frames: &[Points], fps: f32) -> Motion {
        let frames = frames
            .iter()
            .map(|f| std::array::from_fn(|i| Vec3::from_array(f[i])))
            .collect();
        Motion { frames, fps }
    }

    /// Builds a motion from the dataset's points. The dataset's axes, taken
    /// with its left and right labels, are left-handed (heel to toe points
    /// along left x up, not along up x left); negating X makes them the
    /// right-handed axes of glTF and BVH without swapping any labels.
    pub fn from_dataset(frames: &[Points], fps: f32) -> Motion {
        let mut motion = Motion::from_arrays(frames, fps);
        for f in &mut motion.frames {
            for p in f.iter_mut() {
                p.x = -p.x;
            }
        }
        motion
    }

    /// Builds a motion from the 21 body joints alone, in the dataset's axes
    /// (as a generated dance has them), the two hand-direction points
    /// unknown (NaN), which the solver allows.
    pub fn from_body_joints(frames: &[Joints], fps: f32) -> Motion {
        let frames: Vec<Points> = frames
            .iter()
            .map(|joints| std::array::from_fn(|i| joints.get(i).copied().unwrap_or([f32::NAN; 3])))
            .collect();
        Motion::from_dataset(&frames, fps)
    }

    /// Rotates the motion about +Y and shifts it on the floor so that in its
    /// first frame the dancer's pelvis is above the origin and faces +Z.
    pub fn facing_plus_z(&self) -> Motion {
        self.placed(&self.facing())
    }

    /// The turn and shift that bring the first frame's pelvis above the
    /// origin, facing +Z (none for a motion without frames).
    pub fn facing(&self) -> Facing {
        let Some(first) = self.frames.first() else {
            return Facing::default();
        };
        let centre = (first[joint::WAIST_LEFT] + first[joint::WAIST_RIGHT]) * 0.5;
        let left = first[joint::WAIST_LEFT] - first[joint::WAIST_RIGHT];
        // Forward = left x up, flattened on the floor.
        let facing = left.cross(Vec3::Y).with_y(0.0);
        let yaw = if facing.length_squared() > 1e-12 {
            facing.x.atan2(facing.z)
        } else {
            0.0
        };
        Facing {
            turn: glam::Quat::from_rotation_y(-yaw),
            shift: Vec3::new(centre.x, 0.0, centre.z),
        }
    }

    /// The motion shifted and turned by `facing` (as another motion's
    /// [`Motion::facing`] found it, so that two motions that begin alike
    /// stay in one room).
    pub fn placed(&self, facing: &Facing) -> Motion {
        let frames = self
            .frames
            .iter()
            .map(|f| std::array::from_fn(|i| facing.turn * (f[i] - facing.shift)))
            .collect();
        Motion {
            frames,
            fps: self.fps,
        }
    }
}

/// A turn about +Y after a shift on the floor: where [`Motion::facing_plus_z`]
/// puts a motion.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Facing {
    /// The turn, after the shift.
    pub turn: glam::Quat,
    /// Subtracted from every point first.
    pub shift: Vec3,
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
    /// The wanted standing height is not a positive number of metres.
    #[error("invalid standing height {0} m")]
    Height(f32),
    /// A bone has no usable length in any frame.
    #[error("bone {0} has zero length in every frame")]
    Degenerate(&'static str),
}
