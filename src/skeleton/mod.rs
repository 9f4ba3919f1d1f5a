//! The skeleton's vocabulary, which every stage speaks: the dataset's 23
//! points and 21 joints, the armature's bones, the sides of the body and the
//! parts of a foot, the animation clip, and the bone-name presets of other
//! people's rigs.
//!
//! - [`joint`]: the 23 points, their names, the stick figure, and the frame
//!   types [`Joints`] and [`Points`] (centimetres, +Y up) that carry joint
//!   positions between stages;
//! - [`bone`]: the armature's 22 bones (Mixamo names) and their hierarchy;
//! - [`side`]: [`Side`] and [`FootPart`], with the bones and joints each
//!   names;
//! - [`clip`]: a [`Pose`] of bone rotations and a [`Clip`] of poses;
//! - [`names`]: bone-name presets ([`Preset`]: ours, Mixamo with any prefix,
//!   CMU, Rigify, VRM).
//!
//! It depends on nothing else of the crate, so that the stages above it
//! (capture, measures, retargeting, export, the front ends) share one word
//! for each thing.

pub mod bone;
pub mod clip;
pub mod joint;
pub mod names;
pub mod side;

pub use bone::{BONE_COUNT, Bone};
pub use clip::{Clip, Pose, short_way};
pub use joint::{JOINTS, Joints, POINTS, Points};
pub use names::Preset;
pub use side::{FootPart, Side};
