//! The evaluation (cargo feature `eval`, which the command line turns on):
//! the engines run on the dataset's validation songs and measured
//! ([`crate::measure`]) next to the real dances, and the report.
//!
//! - [`evaluate`]: the whole evaluation of a model on the validation split
//!   (with the paper's Eq. 10 from [`crate::model::eval`] and its matching
//!   experiment);
//! - [`ablation`]: the methods `dance2gltf eval --ablation` compares;
//! - [`foot_lock`]: foot locking measured on the exported armature's bones
//!   (contact drift, skating, depth below the floor, knee speed);
//! - [`markdown`] and [`plot`]: the report and its PNG figures, which
//!   [`report`] renders together;
//! - [`seeds`]: evaluations at several seeds side by side.

pub mod ablation;
pub mod evaluate;
pub mod foot_lock;
pub mod markdown;
pub mod plot;
pub mod quality;
pub mod real_or_generated;
pub mod report;
pub mod results;
pub mod seeds;

pub use evaluate::{EvalError, evaluate};
pub use results::Evaluation;
