//! dance2gltf: give it a song, get a dance.
//!
//! The crate is laid out as the pipeline it runs, one stage a module, data
//! flowing one way:
//!
//! - [`audio`]: decode a song file and resample it to the analysis rate;
//! - [`features`]: spectral and rhythm features, beats and the temporal indexes;
//! - [`motion`]: the dance dataset, motion features and root motion;
//! - [`output`]: writing result files all or nothing;
//! - [`cli`]: the `dance2gltf` command line.

pub mod audio;
pub mod cli;
pub mod features;
pub mod model;
pub mod motion;
pub mod output;
