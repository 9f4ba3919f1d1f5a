//! dance2gltf: give it a song, get a dance.
//!
//! The crate is laid out as the pipeline it runs, one stage a module, data
//! flowing one way:
//!
//! - [`audio`]: decode a song file and resample it to the analysis rate;
//! - [`features`]: spectral and rhythm features, beats and the temporal indexes;
//! - [`motion`]: the dance dataset, motion features and root motion;
//! - [`choreo`]: dances composed of captured bars, guided by the model;
//! - [`quality`]: the field's dance-quality metrics (beat alignment, FID,
//!   foot contact) and the evaluation report of a model;
//! - [`retarget`]: world joint positions to an animated armature (solver,
//!   rest pose, skinned mannequin);
//! - [`export`]: the armature's animation to glTF 2.0 and BVH files;
//! - [`output`]: writing result files all or nothing;
//! - [`pipeline`]: the stages in order, song file to dance, for the front
//!   ends;
//! - [`batch`]: many songs to a folder of dances, resumable;
//! - [`capture`]: motion capture (BVH and its song) into the dataset's
//!   layout;
//! - `cli` (cargo feature `cli`, on by default): the `dance2gltf` command
//!   line;
//! - `python` (cargo feature `python`): the `dance2gltf` Python module, which
//!   the Blender add-on in `blender_addon/` bundles.

#![warn(missing_docs)]

pub mod audio;
pub mod batch;
pub mod capture;
pub mod choreo;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "eval")]
pub mod evaluation;
pub mod export;
pub mod features;
pub mod measure;
pub mod model;
pub mod motion;
pub mod output;
pub mod pipeline;
#[cfg(feature = "python")]
pub mod python;
pub mod retarget;
pub mod skeleton;
pub mod stats;
