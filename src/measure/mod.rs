//! Measures of a dance: the field's metrics and our own, as pure functions
//! of world joint positions ([`crate::skeleton::Joints`]: the 21 joints in
//! cm, +Y up, 25 fps).
//!
//! One module a family of measures:
//!
//! - [`beats`]: kinematic beats and beat alignment (Bailando's and FACT's
//!   scores);
//! - [`fid`]: the AIST++ kinetic features, the Fréchet distance and
//!   diversity;
//! - [`geometric`]: the AIST++ geometric (relational) features;
//! - [`feet`]: the floor, planted feet, foot skating (ours and Lodge's) and
//!   EDGE's physical foot contact score;
//! - [`body`]: bone-length variation and jerk;
//! - [`timing`]: bar lock, the dance's events in the music's bars;
//! - [`period`]: the dancers' own bar, read from the motion alone;
//! - [`tells`]: what a viewer tells a dance by, per clip of the exported
//!   armature (the real-or-generated test's features).
//!
//! The stages use them (the unit library measures its bars, the foot
//! contacts stand on [`feet::floor`]); the evaluation
//! (`crate::evaluation`, cargo feature `eval`) runs the engines on the
//! validation songs and reports them.

pub mod beats;
pub mod body;
pub mod feet;
pub mod fid;
pub mod geometric;
pub mod period;
pub mod tells;
pub mod timing;
