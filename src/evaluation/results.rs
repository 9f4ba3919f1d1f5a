//! What an evaluation found: per song, per method and for the whole set,
//! the types the report, the plots and `--json` read.

use serde::Serialize;

use super::quality::MotionQuality;
use super::real_or_generated::Detection;
use crate::stats::median;

/// How a method danced one song.
#[derive(Clone, Debug, Serialize)]
pub struct MethodSong {
    /// The paper's Eq. 10 per frame against the real dance (cm).
    pub eq10_cm: f64,
    /// Its measures.
    pub quality: MotionQuality,
    /// For a choreography, the runs of bars taken in their captured order
    /// from one source dance ([`choreo::runs`]); empty for the model.
    pub runs: Vec<usize>,
    /// How many of the other songs' dances (by the same method) this one
    /// beats in the matching experiment.
    pub matching_wins: usize,
}

/// One validation song.
#[derive(Clone, Debug, Serialize)]
pub struct SongQuality {
    /// Sequence name.
    pub name: String,
    /// Style name.
    pub style: String,
    /// Frames compared (the real dance's, 25 fps).
    pub frames: usize,
    /// Music beats per minute over those frames.
    pub music_beats_per_min: f64,
    /// Eq. 10 per frame of the training mean pose held still (cm).
    pub mean_pose_cm: f64,
    /// Eq. 10 per frame of the real dance half the song later (cm).
    pub out_of_step_cm: f64,
    /// The real dance's measures.
    pub real: MotionQuality,
    /// Other songs of its style in the matching experiment.
    pub matching_others: usize,
    /// How many of them the real dance beats.
    pub real_matching_wins: usize,
    /// Each method's dance, in the order of [`Evaluation::methods`].
    pub methods: Vec<MethodSong>,
}

/// The lengths of the runs of bars of one source dance in their captured
/// order, over all songs of a choreography.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Composition {
    /// The median run (bars).
    pub median: f64,
    /// The longest run (bars).
    pub max: usize,
    /// Bars danced.
    pub bars: usize,
}

impl Composition {
    /// The composition of runs (all zero for none).
    pub fn of(runs: &[usize]) -> Composition {
        let mut r: Vec<f64> = runs.iter().map(|&x| x as f64).collect();
        Composition {
            median: median(&mut r).unwrap_or(0.0),
            max: runs.iter().copied().max().unwrap_or(0),
            bars: runs.iter().sum(),
        }
    }
}

/// A set of dances to the validation songs, summarised: a method's, or the
/// real ones.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The method's name, or "real".
    pub name: String,
    /// Eq. 10 per frame over all songs' frames (cm; 0 for the real dances).
    pub eq10_cm: f64,
    /// Means over the songs.
    pub quality: MotionQuality,
    /// FID_k: Fréchet distance of the kinetic features to the training
    /// dances (`None` with fewer than two clips).
    pub fid_k: Option<f64>,
    /// FID_g: the same for the geometric features.
    pub fid_g: Option<f64>,
    /// Div_k: mean pairwise distance of the normalised kinetic features.
    pub div_k: Option<f64>,
    /// Div_g: the same for the geometric features.
    pub div_g: Option<f64>,
    /// Share of the matching experiment's pairs the own dance wins.
    pub matching_share: f64,
    /// Kinematic beats per minute of the own dances over the matching
    /// pairs' common lengths (BAS grows with the number of kinematic
    /// beats).
    pub matching_own_beats_per_min: f64,
    /// The same for the other songs' dances.
    pub matching_other_beats_per_min: f64,
    /// Speed around the music beats
    /// ([`crate::measure::beats::beat_profile`]), from
    /// −[`super::evaluate::PROFILE_RADIUS`] to
    /// +[`super::evaluate::PROFILE_RADIUS`] frames, mean over songs.
    pub beat_profile: Vec<f64>,
    /// For a choreography, how it composes.
    pub composition: Option<Composition>,
    /// The real-or-generated test of the method's dances against the real
    /// ones; for the real dances, the control of random halves.
    pub detection: Option<Detection>,
}

/// What the feature distributions were measured on.
#[derive(Clone, Debug, Serialize)]
pub struct Distribution {
    /// Clip length (s).
    pub clip_seconds: f64,
    /// Clips of the reference set (the real training dances).
    pub reference_clips: usize,
    /// Clips of each set of validation dances.
    pub clips: usize,
    /// The body lengths the geometric thresholds scale with (cm), measured
    /// on the reference set.
    pub scale_cm: [f64; 3],
    /// Div_k and Div_g of the reference set itself.
    pub reference_div: [f64; 2],
}

/// The speed envelopes of one song for the plots (not in the JSON).
#[derive(Clone, Debug)]
pub struct Curve {
    /// Sequence name.
    pub name: String,
    /// Bailando's smoothed mean joint speed of the real dance (cm/s).
    pub real: Vec<f64>,
    /// The same for each method's dance.
    pub methods: Vec<Vec<f64>>,
    /// Music beats (frames of the dance).
    pub beats: Vec<usize>,
}

/// The whole evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// Which model danced (and guided the choreographies).
    pub model: String,
    /// The seed of every generated dance.
    pub seed: u64,
    /// Per validation song.
    pub songs: Vec<SongQuality>,
    /// Each method, summarised, in the order they were given.
    pub methods: Vec<Summary>,
    /// The real dances, summarised.
    pub real: Summary,
    /// The mean pose's Eq. 10 over all songs' frames (cm).
    pub mean_pose_cm: f64,
    /// The real dances' Eq. 10 half the song later, over all songs' frames
    /// (cm).
    pub out_of_step_cm: f64,
    /// Frames from the beat of [`Summary::beat_profile`].
    pub profile_offsets: Vec<isize>,
    /// What FID and diversity were measured on.
    pub distribution: Distribution,
    /// Pairs in the matching experiment.
    pub matching_pairs: usize,
    /// Speed curves for the plots.
    #[serde(skip)]
    pub curves: Vec<Curve>,
    /// The contact sheets' dances (not in the JSON).
    #[serde(skip)]
    pub sheets: Vec<Sheet>,
}

/// One song's contact sheet: the exported armature's bone heads of a
/// method's dance and of the real one (not in the JSON).
#[derive(Clone, Debug)]
pub struct Sheet {
    /// Sequence name.
    pub name: String,
    /// The method shown.
    pub method: String,
    /// Its dance's bone heads (m), per frame.
    pub generated: Vec<crate::measure::tells::Heads>,
    /// The real dance's.
    pub real: Vec<crate::measure::tells::Heads>,
}

impl Evaluation {
    /// The summary of the method called `name`.
    pub fn method(&self, name: &str) -> Option<&Summary> {
        self.methods.iter().find(|m| m.name == name)
    }
}
