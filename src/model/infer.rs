//! Dancing a whole song: the song is cut into windows of the model's length
//! overlapping by a quarter, all windows run as one batch, and each overlap
//! is cross-faded linearly from the earlier window to the later one. A
//! quarter rather than a half keeps the work low, which is what makes a
//! 200 s song take a fraction of a second.
//!
//! Each window starts from a random state (the seed's), and the network
//! needs some frames to settle from it: its first frames jump. So every
//! window first runs over the [`lead_in`] frames before it (before the
//! song's first frame, over that frame repeated), whose output is dropped.
//! Without it the cross-fades carry those jumps, and the joints move
//! faster across a seam than anywhere else. With it the work is
//! (len + lead-in) / (len − overlap) = 1.67 network steps a frame.

use std::path::Path;

use rand::SeedableRng;
use rand::rngs::StdRng;

use crate::features::Analysis;
use crate::motion::Style;
use crate::motion::target::{DIMS, Target};

use super::network::{Network, Window};
use super::song::SongInput;
use super::weights::{Header, ModelError, ModelFile};

/// A trained model ready to dance one style.
#[derive(Debug)]
pub struct Dancer {
    model: ModelFile,
    style: Style,
    /// The style's one-hot position in the model.
    slot: usize,
}

impl Dancer {
    /// A dancer of `style` from a model; the model must have been trained on
    /// that style.
    pub fn new(model: ModelFile, style: Style) -> Result<Dancer, ModelError> {
        let Some(slot) = model.header.slot(style) else {
            return Err(ModelError::NoModel(format!(
                "{} (the model knows {})",
                style.name(),
                model.header.styles.join(", ")
            )));
        };
        Ok(Dancer { model, style, slot })
    }

    /// A dancer of `style` from a model file.
    pub fn load(path: &Path, style: Style) -> Result<Dancer, ModelError> {
        Dancer::new(ModelFile::load(path)?, style)
    }

    /// The pretrained dancer of `style` built into the binary.
    pub fn embedded(style: Style) -> Result<Dancer, ModelError> {
        Dancer::new(super::weights::embedded(style)?, style)
    }

    /// The model the dancer uses.
    pub fn model(&self) -> &ModelFile {
        &self.model
    }

    /// The style it dances.
    pub fn style(&self) -> Style {
        self.style
    }

    /// The network's input for a song's analysis danced in the dancer's
    /// style.
    pub fn input(&self, analysis: &Analysis) -> SongInput {
        SongInput::new(analysis, self.slot)
    }

    /// A dance for a song's analysis: one target frame (67 values, cm and
    /// radians as in [`crate::motion::target`]) per music frame. The seed
    /// picks the random initial state of each window, so different seeds
    /// give different dances to the same song.
    pub fn dance(&self, analysis: &Analysis, seed: u64) -> Vec<Target> {
        self.dance_input(&self.input(analysis), seed)
    }

    /// The autoencoder's code `Z'` of every frame of a song (frames × code
    /// dimensions, before masking), or `None` for a model without an
    /// autoencoder.
    pub fn code(&self, analysis: &Analysis) -> Option<Vec<f32>> {
        code(
            &self.model.network,
            &self.model.header,
            &self.input(analysis),
        )
    }

    /// [`Dancer::dance`] for a prepared network input.
    pub fn dance_input(&self, input: &SongInput, seed: u64) -> Vec<Target> {
        dance(&self.model.network, &self.model.header, input, seed)
    }
}

/// Dances a prepared song input with a network and its header (window and
/// statistics): the work of [`Dancer::dance_input`], for a network that is
/// not wrapped in a [`Dancer`] (such as one being trained).
pub fn dance(network: &Network, header: &Header, input: &SongInput, seed: u64) -> Vec<Target> {
    let values = windowed(header, input, DIMS, seed, &|window, rng| {
        network.motion(window, Some(rng))
    });
    values
        .chunks_exact(DIMS)
        .map(|chunk| {
            let mut row = [0.0f32; DIMS];
            row.copy_from_slice(chunk);
            header.stats.denormalise(&mut row);
            row
        })
        .collect()
}

/// The autoencoder's code `Z'` (before masking) of every frame of a song,
/// frames × `header.config.code` values, computed in the same overlapping
/// windows as [`dance`]; `None` for a plain LSTM, which has no code.
pub fn code(network: &Network, header: &Header, input: &SongInput) -> Option<Vec<f32>> {
    if !header.config.variant.has_autoencoder() {
        return None;
    }
    let dims = header.config.code;
    Some(windowed(header, input, dims, 0, &|window, _| {
        network.code(window).unwrap_or_default()
    }))
}

/// What a network gives for a batch of windows (batch-major `[batch, steps,
/// dims]` values), its random state drawn from the generator.
type WindowRun<'a> = dyn Fn(&Window, &mut StdRng) -> Vec<f32> + Sync + 'a;

/// Runs `run` over a song's windows (each led in, see [`lead_in`]), in
/// [`CHUNKS`] batches on as many threads, and cross-fades the overlaps:
/// frames × `dims` values.
fn windowed(
    header: &Header,
    input: &SongInput,
    dims: usize,
    seed: u64,
    run: &WindowRun<'_>,
) -> Vec<f32> {
    let frames = input.frames;
    if frames == 0 {
        return Vec::new();
    }
    let len = header.config.window.min(frames);
    let starts = window_starts(frames, len);
    let lead = lead_in(len);
    // In the led-in input, the window at `s` with its lead-in starts at `s`.
    let led = input.with_lead_in(lead);
    let windows: Vec<(&SongInput, usize)> = starts.iter().map(|&s| (&led, s)).collect();
    // Each batch's random states come from (seed, batch), so the result does
    // not depend on the machine's cores.
    let per_chunk = windows.len().div_ceil(CHUNKS);
    let values: Vec<f32> = std::thread::scope(|scope| {
        let handles: Vec<_> = windows
            .chunks(per_chunk)
            .enumerate()
            .map(|(i, chunk)| {
                scope.spawn(move || {
                    let window = Window::gather(chunk, lead + len);
                    let mut rng = StdRng::seed_from_u64(seed.wrapping_add(i as u64));
                    run(&window, &mut rng)
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    });
    let mut sum = vec![0.0f64; frames * dims];
    let mut weight = vec![0.0f64; frames];
    for (w, &start) in starts.iter().enumerate() {
        for t in 0..len {
            let fade = fade(t, len);
            weight[start + t] += fade;
            let at = w * (lead + len) + lead + t;
            let Some(row) = values.get(at * dims..(at + 1) * dims) else {
                continue;
            };
            for (s, &v) in sum[(start + t) * dims..].iter_mut().zip(row) {
                *s += fade * f64::from(v);
            }
        }
    }
    sum.chunks_exact(dims.max(1))
        .zip(&weight)
        .flat_map(|(row, &w)| row.iter().map(move |&s| (s / w) as f32))
        .collect()
}

/// Number of batches (and threads) a song's windows are split into.
const CHUNKS: usize = 2;

/// Frames a window shares with the next: a quarter of its length.
fn overlap(len: usize) -> usize {
    (len / 4).max(1)
}

/// Frames a window runs before its first kept frame: a quarter of its
/// length.
pub fn lead_in(len: usize) -> usize {
    len / 4
}

/// Weight of frame `t` of a window of `len` frames: rising linearly over
/// the first [`overlap`] frames, falling over the last, 1 between.
fn fade(t: usize, len: usize) -> f64 {
    let ramp = overlap(len) as f64;
    let from_edge = (t.min(len - 1 - t) as f64 + 0.5) / ramp;
    from_edge.min(1.0)
}

/// Starts of the windows of `len` frames covering `frames` frames, each
/// overlapping the next by a quarter, the last one ending at the last frame.
pub fn window_starts(frames: usize, len: usize) -> Vec<usize> {
    if frames <= len {
        return vec![0];
    }
    let hop = (len - overlap(len)).max(1);
    let last = frames - len;
    let mut starts: Vec<usize> = (0..last).step_by(hop).collect();
    starts.push(last);
    starts
}

#[cfg(test)]
mod tests {
    use super::{fade, window_starts};

    #[test]
    fn windows_cover_the_song_and_overlap_by_a_quarter() {
        assert_eq!(window_starts(50, 100), [0]);
        assert_eq!(window_starts(100, 100), [0]);
        assert_eq!(window_starts(250, 100), [0, 75, 150]);
        assert_eq!(window_starts(260, 100), [0, 75, 150, 160]);
    }

    #[test]
    fn the_fade_ramps_over_the_overlap_and_is_symmetric() {
        let w: Vec<f64> = (0..100).map(|t| fade(t, 100)).collect();
        assert!(w[0] > 0.0 && w[0] < 0.05);
        assert!(w[..25].windows(2).all(|p| p[0] < p[1]));
        assert!(w[25..75].iter().all(|&v| v == 1.0));
        assert!((0..100).all(|t| w[t] == w[99 - t]));
        // In an overlap, the two windows' weights add up to 1.
        assert!((0..25).all(|t| (w[75 + t] + w[t] - 1.0).abs() < 1e-12));
    }
}
