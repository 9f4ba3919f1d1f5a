//! Dance quality: the field's metrics for a generated dance next to the real
//! one, on the dataset's validation songs.
//!
//! One module a metric family, each on world joint positions (cm, +Y up,
//! 25 fps, the 21 joints of [`crate::motion::joints`]):
//!
//! - [`beats`]: beat alignment (Bailando's and FACT's scores);
//! - [`fid`]: the AIST++ kinetic features, the Fréchet distance and
//!   diversity;
//! - [`geometric`]: the AIST++ geometric (relational) features;
//! - [`feet`]: EDGE's physical foot contact score and foot skating;
//! - [`foot_lock`]: foot locking measured on the exported armature's bones
//!   (contact drift, skating, depth below the floor, knee speed);
//! - [`body`]: bone-length variation and jerk;
//! - [`timing`]: bar lock, the dance's events in the music's bars;
//! - [`evaluate`]: the whole evaluation of a model on the validation split
//!   (with the paper's Eq. 10 from [`crate::model::eval`] and its matching
//!   experiment);
//! - [`markdown`] and [`plot`]: the report and its PNG figures.

pub mod beats;
pub mod body;
pub mod evaluate;
pub mod feet;
pub mod fid;
pub mod foot_lock;
pub mod geometric;
pub mod markdown;
pub mod plot;
pub mod timing;

pub use evaluate::{EvalError, Evaluation, evaluate};

/// One frame of world joint positions: the 21 joints in cm.
pub type Pose = [[f32; 3]; crate::motion::joints::JOINTS];
