//! Dancing a whole song: the song is cut into windows of the model's length
//! overlapping by half, all windows run as one batch, and the overlaps are
//! blended with Hann weights (which sum to a constant at half overlap).

use std::path::Path;

use rand::SeedableRng;
use rand::rngs::StdRng;

use crate::features::Analysis;
use crate::motion::Style;
use crate::motion::target::{DIMS, Target};

use burn::tensor::Device;

use super::networks::{Network, Steps};
use super::song::SongInput;
use super::weights::{Header, ModelError, ModelFile};

/// A trained model ready to dance one style.
#[derive(Debug)]
pub struct Dancer {
    model: ModelFile,
    style: Style,
    device: Device,
}

impl Dancer {
    /// A dancer of `style` from a model; the model must have been trained on
    /// that style.
    pub fn new(model: ModelFile, style: Style) -> Result<Dancer, ModelError> {
        if !model.header.dances(style) {
            return Err(ModelError::NoModel(format!(
                "{} (the model knows {})",
                style.name(),
                model.header.styles.join(", ")
            )));
        }
        Ok(Dancer {
            model,
            style,
            device: super::device(),
        })
    }

    /// A dancer of `style` from a model file.
    pub fn load(path: &Path, style: Style) -> Result<Dancer, ModelError> {
        Dancer::new(ModelFile::load(path, &super::device())?, style)
    }

    /// The pretrained dancer of `style` built into the binary.
    pub fn embedded(style: Style) -> Result<Dancer, ModelError> {
        Dancer::new(super::weights::embedded(style, &super::device())?, style)
    }

    /// The model the dancer uses.
    pub fn model(&self) -> &ModelFile {
        &self.model
    }

    /// The style it dances.
    pub fn style(&self) -> Style {
        self.style
    }

    /// A dance for a song's analysis: one target frame (67 values, cm and
    /// radians as in [`crate::motion::target`]) per music frame. The seed
    /// picks the random initial state of each window, so different seeds
    /// give different dances to the same song.
    pub fn dance(&self, analysis: &Analysis, seed: u64) -> Vec<Target> {
        self.dance_input(&SongInput::new(analysis, self.style), seed)
    }

    /// [`Dancer::dance`] for a prepared network input.
    pub fn dance_input(&self, input: &SongInput, seed: u64) -> Vec<Target> {
        dance(&self.model.network, &self.model.header, input, seed, &self.device)
    }
}

/// Dances a prepared song input with a network and its header (window and
/// statistics): the work of [`Dancer::dance_input`], for a network that is
/// not wrapped in a [`Dancer`] (such as one being trained).
pub fn dance(
    network: &Network,
    header: &Header,
    input: &SongInput,
    seed: u64,
    device: &Device,
) -> Vec<Target> {
    let frames = input.frames;
    if frames == 0 {
        return Vec::new();
    }
    let len = header.config.window.min(frames);
    let starts = window_starts(frames, len);
    let windows: Vec<(&SongInput, usize)> = starts.iter().map(|&s| (input, s)).collect();
    let steps = Steps::gather(&windows, len, device);
    let mut rng = StdRng::seed_from_u64(seed);
    let output = network.forward(&steps, Some(&mut rng));
    let data = output.motion.into_data();
    let values = data.as_slice::<f32>().unwrap_or(&[]);
    let mut sum = vec![0.0f64; frames * DIMS];
    let mut weight = vec![0.0f64; frames];
    for (w, &start) in starts.iter().enumerate() {
        for t in 0..len {
            let hann = (std::f64::consts::PI * (t as f64 + 0.5) / len as f64).sin().powi(2);
            weight[start + t] += hann;
            let Some(row) = values.get((w * len + t) * DIMS..(w * len + t + 1) * DIMS) else {
                continue;
            };
            for (s, &v) in sum[(start + t) * DIMS..].iter_mut().zip(row) {
                *s += hann * f64::from(v);
            }
        }
    }
    (0..frames)
        .map(|t| {
            let mut row = [0.0f32; DIMS];
            for (r, &s) in row.iter_mut().zip(&sum[t * DIMS..(t + 1) * DIMS]) {
                *r = (s / weight[t]) as f32;
            }
            header.stats.denormalise(&mut row);
            row
        })
        .collect()
}

/// Starts of the windows of `len` frames covering `frames` frames, half
/// overlapping, the last one ending at the last frame.
pub fn window_starts(frames: usize, len: usize) -> Vec<usize> {
    if frames <= len {
        return vec![0];
    }
    let hop = (len / 2).max(1);
    let last = frames - len;
    let mut starts: Vec<usize> = (0..last).step_by(hop).collect();
    starts.push(last);
    starts
}

#[cfg(test)]
mod tests {
    use super::window_starts;

    #[test]
    fn windows_cover_the_song_and_overlap_by_half() {
        assert_eq!(window_starts(50, 100), [0]);
        assert_eq!(window_starts(100, 100), [0]);
        assert_eq!(window_starts(250, 100), [0, 50, 100, 150]);
        assert_eq!(window_starts(260, 100), [0, 50, 100, 150, 160]);
    }
}
