//! A song as the network reads it: per frame the 16 acoustic features,
//! normalised over the song (as the paper normalises every sequence), and the
//! control signal (the three temporal indexes and the style one-hot).

use super::config::{ACOUSTIC_DIMS, CONTROL_DIMS, STYLE_DIMS};
use crate::features::{Analysis, Width};

/// Column of the control signal that is 1 on the first frame of each beat
/// (the second temporal index), which the masking layer keeps.
pub const BEAT_ONSET: usize = 1;

/// The per-frame network input of one song in one style.
#[derive(Clone, Debug)]
pub struct SongInput {
    /// Number of frames (25 fps).
    pub frames: usize,
    /// Frames × [`ACOUSTIC_DIMS`], each column with mean 0 and standard
    /// deviation 1 over the song (a constant column is only centred).
    pub acoustic: Vec<f32>,
    /// Frames × [`CONTROL_DIMS`]: the temporal indexes, then the style
    /// one-hot.
    pub control: Vec<f32>,
}

impl SongInput {
    /// The input for a song's analysis danced in the style a model keeps in
    /// one-hot position `slot` ([`super::Header::slot`]; 0 to
    /// [`STYLE_DIMS`] - 1).
    pub fn new(analysis: &Analysis, slot: usize) -> SongInput {
        let (acoustic, _) = analysis.acoustic(Width::Paper);
        let frames = acoustic.rows();
        let mut values = acoustic.as_slice().to_vec();
        normalise_columns(&mut values, ACOUSTIC_DIMS);
        let mut control = Vec::with_capacity(frames * CONTROL_DIMS);
        for t in 0..frames {
            control.extend_from_slice(analysis.temporal.row(t));
            control.extend((0..STYLE_DIMS).map(|s| f32::from(u8::from(s == slot))));
        }
        SongInput {
            frames,
            acoustic: values,
            control,
        }
    }

    /// The acoustic features of frame `t`.
    pub fn acoustic_row(&self, t: usize) -> &[f32] {
        &self.acoustic[t * ACOUSTIC_DIMS..(t + 1) * ACOUSTIC_DIMS]
    }

    /// The control signal of frame `t`.
    pub fn control_row(&self, t: usize) -> &[f32] {
        &self.control[t * CONTROL_DIMS..(t + 1) * CONTROL_DIMS]
    }

    /// The same input with its first frame repeated `n` more times in
    /// front, so that a network can run `n` frames before the song starts.
    pub fn with_lead_in(&self, n: usize) -> SongInput {
        if self.frames == 0 {
            return self.clone();
        }
        let lead = |values: &[f32], dims: usize| {
            let mut out = Vec::with_capacity(values.len() + n * dims);
            for _ in 0..n {
                out.extend_from_slice(&values[..dims]);
            }
            out.extend_from_slice(values);
            out
        };
        SongInput {
            frames: self.frames + n,
            acoustic: lead(&self.acoustic, ACOUSTIC_DIMS),
            control: lead(&self.control, CONTROL_DIMS),
        }
    }
}

/// Normalises each column of a row-major matrix to mean 0 and standard
/// deviation 1; a column that does not vary is only centred.
fn normalise_columns(values: &mut [f32], cols: usize) {
    let rows = values.len() / cols;
    if rows == 0 {
        return;
    }
    for c in 0..cols {
        let column = || values.iter().skip(c).step_by(cols).map(|&v| f64::from(v));
        let mean = column().sum::<f64>() / rows as f64;
        let var = column().map(|v| (v - mean).powi(2)).sum::<f64>() / rows as f64;
        let std = if var.sqrt() > 1e-8 { var.sqrt() } else { 1.0 };
        for v in values.iter_mut().skip(c).step_by(cols) {
            *v = ((f64::from(*v) - mean) / std) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_get_mean_zero_and_unit_spread() {
        let mut m = vec![1.0, 5.0, 3.0, 5.0, 5.0, 5.0];
        normalise_columns(&mut m, 2);
        let col0: Vec<f32> = m.iter().step_by(2).copied().collect();
        assert!(col0.iter().sum::<f32>().abs() < 1e-6);
        let var = col0.iter().map(|v| v * v).sum::<f32>() / 3.0;
        assert!((var - 1.0).abs() < 1e-5, "{var}");
        assert!(m.iter().skip(1).step_by(2).all(|&v| v == 0.0));
    }

    #[test]
    fn a_lead_in_repeats_the_first_frame() {
        let song = SongInput {
            frames: 2,
            acoustic: (0..2 * ACOUSTIC_DIMS).map(|v| v as f32).collect(),
            control: (0..2 * CONTROL_DIMS).map(|v| -(v as f32)).collect(),
        };
        let led = song.with_lead_in(3);
        assert_eq!(led.frames, 5);
        for t in 0..4 {
            assert_eq!(led.acoustic_row(t), song.acoustic_row(0));
            assert_eq!(led.control_row(t), song.control_row(0));
        }
        assert_eq!(led.acoustic_row(4), song.acoustic_row(1));
        assert_eq!(led.control_row(4), song.control_row(1));
    }
}
