//! dance2gltf: give it a song, get a dance.
//!
//! The crate is laid out as the pipeline it runs, one stage a module, data
//! flowing one way (a module imports only the ones listed before it):
//!
//! - [`skeleton`] and [`stats`]: the shared vocabulary at the bottom: the
//!   dancer's 21 joints and 23 points, our bones, sides and foot parts, a
//!   clip of bone rotations, the rig bone-name presets; one median and one
//!   quantile;
//! - [`output`]: writing result files all or nothing;
//! - [`character`]: other people's skinned humanoids (glTF, VRM) read
//!   and mapped onto our bones;
//! - [`audio`]: decode a song file and resample it to the analysis rate;
//! - [`features`]: spectral and rhythm features, beats and the temporal indexes;
//! - [`motion`]: the dance dataset, motion features and root motion;
//! - [`hearing`]: what the dancer hears: the metre, the bars, and the
//!   song's style (learned from the dataset's songs, with its probability
//!   and reason);
//! - [`capture`]: motion capture (BVH and its song) into the dataset's
//!   layout;
//! - [`measure`]: the field's dance measures as pure functions of joint
//!   positions (beat alignment, FID features, foot contact and skating,
//!   bone lengths, timing);
//! - [`model`]: the paper's LSTM-autoencoder, its weights, inference and
//!   (cargo feature `train`) training;
//! - [`choreo`]: dances composed of captured bars, guided by the model;
//! - [`retarget`]: world joint positions to an animated armature (solver,
//!   rest pose, foot contacts and lock, skinned mannequin);
//! - [`export`]: the armature's animation to glTF 2.0 and BVH files;
//! - [`pipeline`]: the stages in order, song file to dance, for the front
//!   ends;
//! - [`batch`]: many songs to a folder of dances, resumable;
//! - `evaluation` (cargo feature `eval`, which `cli` turns on): both engines
//!   run on the validation songs and scored next to the real dances, the
//!   ablation, the foot-lock study, the Markdown report and its plots;
//! - `cli` (cargo feature `cli`, on by default): the `dance2gltf` command
//!   line;
//! - `python` (cargo feature `python`): the `dance2gltf` Python module, which
//!   the Blender add-on in `blender_addon/` bundles.

#![warn(missing_docs)]

pub mod audio;
pub mod batch;
pub mod capture;
pub mod character;
pub mod choreo;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "eval")]
pub mod evaluation;
pub mod export;
pub mod features;
pub mod hearing;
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
