//! Motion data: the dataset's capture, the paper's motion features and the
//! root motion they leave out.
//!
//! - [`dataset`]: finding and loading the sequences;
//! - [`joints`]: the 23 points, their names and the stick figure's bones.

pub mod dataset;
pub mod joints;

pub use dataset::{
    DatasetError, Sequence, Style, dataset_dir, load_all, load_sequence, sequence_names,
};
