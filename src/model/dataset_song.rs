//! A dataset dance made ready for the model: its song's network input and
//! the real dance's target frames aligned to it. Training, its validation,
//! the unit library and the evaluation all start from this one preparation,
//! so they read the same frames of the same dance.

use crate::features::{Analysis, SongError, analyze_file};
use crate::motion::root::Start;
use crate::motion::target::Target;
use crate::motion::{MotionFeatures, Sequence, Style, spur};

use super::song::SongInput;

/// A dataset sequence prepared for the model.
#[derive(Clone, Debug)]
pub struct DatasetSong {
    /// Sequence name, like `DANCE_C_6`.
    pub name: String,
    /// Its style.
    pub style: Style,
    /// Network input for the whole song.
    pub input: SongInput,
    /// Music frame of the dance's first frame.
    pub start: usize,
    /// Where the dancer stands and faces at the dance's first frame.
    pub room: Start,
    /// The real dance, in cm and radians (spurs removed), cut to the frames
    /// the song has.
    pub targets: Vec<Target>,
}

impl DatasetSong {
    /// Analyses the sequence's song (about half a second) and prepares it;
    /// `slot` is the style's one-hot position in the model
    /// ([`super::Header::slot`]).
    pub fn prepare(seq: &Sequence, slot: usize) -> Result<DatasetSong, SongError> {
        let (_, analysis) = analyze_file(&seq.audio)?;
        Ok(DatasetSong::of(seq, &analysis, slot))
    }

    /// Prepares the sequence from its song's analysis, for callers that
    /// read more of the analysis (its bars, its tempo).
    pub fn of(seq: &Sequence, analysis: &Analysis, slot: usize) -> DatasetSong {
        let input = SongInput::new(analysis, slot);
        let features = MotionFeatures::new(seq, Some(spur::THRESHOLD_CM));
        let mut targets = features.targets();
        targets.truncate(input.frames.saturating_sub(seq.start_position));
        DatasetSong {
            name: seq.name.clone(),
            style: seq.style,
            input,
            start: seq.start_position,
            room: features.start,
            targets,
        }
    }
}
