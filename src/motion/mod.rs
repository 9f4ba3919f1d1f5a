//! Motion data: the dataset's capture, the paper's motion features and the
//! root motion they leave out.
//!
//! - [`dataset`]: finding and loading the sequences;
//! - [`style`]: dance styles, named by the data;
//! - [`facing`]: turning every frame to face the audience;
//! - [`spur`]: the paper's spur removal;
//! - [`root`]: root-motion channels and their integration back to a path;
//! - [`target`]: the model's per-frame target and the way back to the room;
//! - [`stats`]: normalisation statistics of the training split;
//! - [`split`]: the training/validation split.

pub mod dataset;
pub mod facing;
pub mod root;
pub mod span;
pub mod split;
pub mod spur;
pub mod stats;
pub mod style;
pub mod target;

pub use dataset::{DatasetError, Sequence, dataset_dir, load_all, load_sequence, sequence_names};
pub use split::Part;
pub use stats::Stats;
pub use style::{Style, StyleNameError};
pub use target::MotionFeatures;
