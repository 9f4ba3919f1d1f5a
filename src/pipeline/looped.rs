//! A dance that loops ([`crate::choreo::cycle`]) as the pipeline carries it
//! to the files: the dance is retargeted and its feet locked three times
//! round, so that the foot contacts run across the seams, and the middle
//! round is what the files hold, its last frame its first again (players
//! loop from the last key to the first). The music of the same bars goes
//! with it.

use std::io::Cursor;
use std::ops::Range;

use crate::audio::SAMPLE_RATE;
use crate::export::ExportError;
use crate::retarget::Contacts;
use crate::retarget::onto::NodeClip;
use crate::skeleton::{Clip, short_way};

/// A dance's loop: which bars of the song it dances, its music, and the
/// dance three times round that characters are retargeted from.
#[derive(Debug, Clone)]
pub struct Loop {
    /// Bars in the loop.
    pub bars: usize,
    /// The first of them, counted from 1 among the song's bars.
    pub first_bar: usize,
    /// Where the loop's music starts in the song (s): its first downbeat.
    pub start: f64,
    /// How long its bars last (s): the animation's length and the music's.
    pub seconds: f64,
    /// Each bar's downbeat, seconds from the loop's start (the first is 0).
    pub downbeats: Vec<f64>,
    /// The song's samples over the loop's bars, at [`SAMPLE_RATE`].
    pub music: Vec<f32>,
    /// The dance three times round and its first frame once more, the feet
    /// locked over all of it.
    pub(super) rounds: Clip,
    /// The contacts the feet were locked to over [`Loop::rounds`].
    pub(super) contacts: Option<Contacts>,
    /// Frames a round.
    pub(super) frames: usize,
}

impl Loop {
    /// The frames of the middle round and the one after it.
    fn middle(&self) -> Range<usize> {
        self.frames..2 * self.frames + 1
    }

    /// The frame rate at which a round of [`Loop::frames`] lasts
    /// [`Loop::seconds`].
    fn fps(&self) -> f32 {
        (self.frames as f64 / self.seconds) as f32
    }

    /// The loop of a clip of the dance three times round (ours, or one
    /// retargeted from it): the middle round, ending on its first frame.
    pub fn clip(&self, rounds: &Clip) -> Clip {
        let mut clip = Clip {
            fps: self.fps(),
            poses: closed(&rounds.poses, &self.middle()),
        };
        clip.make_continuous();
        clip
    }

    /// [`Loop::clip`] of a character's clip.
    pub fn node_clip(&self, rounds: &NodeClip) -> NodeClip {
        let range = self.middle();
        NodeClip {
            fps: self.fps(),
            frames: range.len(),
            rotations: rounds
                .rotations
                .iter()
                .map(|(node, keys)| {
                    let mut keys = closed(keys, &range);
                    short_way(&mut keys);
                    (*node, keys)
                })
                .collect(),
            translations: rounds
                .translations
                .iter()
                .map(|(node, keys)| (*node, closed(keys, &range)))
                .collect(),
            leg_ratio: rounds.leg_ratio,
        }
    }

    /// The contacts of [`Loop::clip`].
    pub fn contacts(&self) -> Option<Contacts> {
        self.contacts.as_ref().map(|c| c.window(self.middle()))
    }

    /// The dance three times round, as it was retargeted.
    pub fn rounds(&self) -> (&Clip, Option<&Contacts>) {
        (&self.rounds, self.contacts.as_ref())
    }

    /// The loop's music as a 16-bit mono WAV file.
    pub fn wav(&self) -> Result<Vec<u8>, ExportError> {
        self.encode_wav()
            .map_err(|e| ExportError::Gltf(format!("the loop's music: {e}")))
    }

    fn encode_wav(&self) -> Result<Vec<u8>, hound::Error> {
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: SAMPLE_RATE,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let mut bytes = Cursor::new(Vec::new());
        let mut writer = hound::WavWriter::new(&mut bytes, spec)?;
        for &s in &self.music {
            writer.write_sample((s.clamp(-1.0, 1.0) * f32::from(i16::MAX)).round() as i16)?;
        }
        writer.finalize()?;
        Ok(bytes.into_inner())
    }
}

/// The keys of `range`, the last made the first again.
fn closed<T: Clone>(keys: &[T], range: &Range<usize>) -> Vec<T> {
    let mut keys = keys[range.clone()].to_vec();
    if let Some(first) = keys.first().cloned() {
        let last = keys.len() - 1;
        keys[last] = first;
    }
    keys
}
