//! A unit: one bar of a captured dance, the piece a choreography is
//! composed of, with what the search compares it by.

use crate::measure::beats::kinematic_beats;
use crate::measure::feet::sliding;
use crate::model::config::ACOUSTIC_DIMS;
use crate::motion::Style;
use crate::motion::root::Start;
use crate::motion::target::world_joints;
use crate::motion::target::{DIMS, POSE_DIMS, Target};

/// Whether each foot (left, right) is planted in a frame: its lower point,
/// heel or toe, near the floor ([`crate::measure::feet::planted`]).
pub type Feet = [bool; 2];

/// One bar of a captured dance.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// The style danced.
    pub style: Style,
    /// Which dance of the library's [`super::Library::sources`] it comes from.
    pub source: usize,
    /// Its bar number in that dance: the unit of bar `n + 1` of the same
    /// source is its captured successor.
    pub bar: usize,
    /// The target frames (pose features and root channels, as
    /// [`crate::motion::target`]) from the bar's downbeat to the next bar's,
    /// both included: the last frame is where the dance went on to, so a
    /// unit of `n` frames of its own has `n + 1`.
    pub frames: Vec<Target>,
    /// The bar's beats, from its downbeat to the next bar's, in frames from
    /// `frames[0]` (fractional: the downbeat lies within half a frame of
    /// frame 0, the next one within half a frame of the last frame).
    pub beats: Vec<f32>,
    /// Which feet are planted, per frame.
    pub feet: Vec<Feet>,
    /// The music of each beat: the model's 16 acoustic features
    /// (normalised over the song, as the model reads them) averaged over the
    /// beat, beats × [`ACOUSTIC_DIMS`].
    pub music: Vec<f32>,
    /// The autoencoder's code `Z'` at each beat's first frame, beats × code
    /// dimensions.
    pub code: Vec<f32>,
}

impl Unit {
    /// Beats in the bar.
    pub fn beats_per_bar(&self) -> usize {
        self.beats.len().saturating_sub(1)
    }

    /// The bar's length in frames, downbeat to downbeat.
    pub fn length(&self) -> f32 {
        self.beats.last().copied().unwrap_or(0.0) - self.beats.first().copied().unwrap_or(0.0)
    }

    /// The unit danced as its mirror image: left and right exchanged, the
    /// travel and the turns mirrored ([`crate::motion::target::mirrored`]),
    /// the same beats and music.
    pub fn mirrored(&self) -> Unit {
        Unit {
            frames: self
                .frames
                .iter()
                .map(crate::motion::target::mirrored)
                .collect(),
            feet: self
                .feet
                .iter()
                .map(|&[left, right]| [right, left])
                .collect(),
            ..self.clone()
        }
    }

    /// The unit's turn (rad) and travel on the floor (cm, from the facing
    /// at its downbeat) from its downbeat to the next
    /// ([`crate::motion::root::travel`]).
    pub fn travel(&self) -> (f64, glam::DVec3) {
        let steps: Vec<_> = self
            .frames
            .iter()
            .skip(1)
            .map(crate::motion::target::root_motion)
            .collect();
        crate::motion::root::travel(&steps)
    }

    /// The music of beat `k`.
    pub fn beat_music(&self, k: usize) -> &[f32] {
        &self.music[k * ACOUSTIC_DIMS..(k + 1) * ACOUSTIC_DIMS]
    }

    /// The frame at fractional time `u` (frames from `frames[0]`), linearly
    /// interpolated, clamped to the unit.
    pub fn frame_at(&self, u: f64) -> Target {
        interpolate(&self.frames, u)
    }

    /// Which feet are planted at fractional time `u` (the nearest frame's).
    pub fn feet_at(&self, u: f64) -> Feet {
        let last = self.feet.len().saturating_sub(1);
        let i = (u.round().max(0.0) as usize).min(last);
        self.feet.get(i).copied().unwrap_or([false; 2])
    }

    /// The unit's planted foot-frames ([`Unit::feet`]) and how many of
    /// them slide ([`crate::measure::feet::sliding`]).
    pub fn skating(&self) -> (f64, f64) {
        let poses = world_joints(&self.frames, Start::default());
        let s = sliding(&poses, &self.feet);
        let foot_frames = 2.0 * self.frames.len().saturating_sub(1) as f64;
        let planted = s.planted_share * foot_frames;
        (planted, s.skating_ratio * planted)
    }

    /// The unit's times (frames from `frames[0]`) to lay onto the song's
    /// beats: its downbeats, where it joins the units before and after it,
    /// and each beat between them moved to the dancer's nearest pause
    /// within `reach` beats of it, where the unit has one. A pause is
    /// a kinematic beat, a local minimum of the smoothed mean joint speed
    /// ([`crate::measure::beats::kinematic_beats`], whose step `t` from
    /// frame `t` to `t + 1` counts as frame `t`, as the beat alignment score
    /// counts it). A dancer's pauses then fall on the new song's beats, as
    /// they fell near their own song's; with `reach` 0 the beats are the
    /// music's.
    pub fn anchors(&self, reach: f64) -> Vec<f32> {
        let mut anchors = self.beats.clone();
        if reach <= 0.0 || anchors.len() < 3 {
            return anchors;
        }
        let poses = world_joints(&self.frames, Start::default());
        let pauses = kinematic_beats(&poses);
        let n = anchors.len();
        for k in 1..n - 1 {
            let beat = f64::from(self.beats[k]);
            let span = reach * f64::from(self.beats[k + 1] - self.beats[k - 1]) / 2.0;
            let lo = f64::from(anchors[k - 1]);
            let nearest = pauses
                .iter()
                .map(|&p| p as f64)
                .filter(|&p| (p - beat).abs() <= span && p > lo)
                .min_by(|a, b| (a - beat).abs().total_cmp(&(b - beat).abs()));
            if let Some(p) = nearest {
                anchors[k] = p as f32;
            }
        }
        anchors
    }

    /// The share of the bar's beats (its downbeat and the beats after it)
    /// that the dancer marks with a pause within `reach` beats of the beat.
    pub fn marked(&self, reach: f64) -> f64 {
        let per_bar = self.beats_per_bar();
        if per_bar == 0 {
            return 0.0;
        }
        let poses = world_joints(&self.frames, Start::default());
        let pauses = kinematic_beats(&poses);
        let beat = f64::from(self.length()) / per_bar as f64;
        let marked = self.beats[..per_bar]
            .iter()
            .filter(|&&b| {
                pauses
                    .iter()
                    .any(|&p| (p as f64 - f64::from(b)).abs() <= reach * beat)
            })
            .count();
        marked as f64 / per_bar as f64
    }

    /// The pose features sampled `per_beat` times a beat, evenly between
    /// consecutive beats: `beats_per_bar * per_beat` rows of
    /// [`POSE_DIMS`] values, row-major. What the search compares with the
    /// model's dance of a bar sampled the same way.
    pub fn pose_samples(&self, per_beat: usize) -> Vec<f32> {
        sample_poses(|u| self.frame_at(u), &self.beats, per_beat)
    }
}

/// The frame at fractional time `u` of a run of frames, linearly
/// interpolated and clamped to the run (zeros for none).
pub fn interpolate(frames: &[Target], u: f64) -> Target {
    let Some(last) = frames.len().checked_sub(1) else {
        return [0.0; DIMS];
    };
    let u = u.clamp(0.0, last as f64);
    let i = (u.floor() as usize).min(last);
    let j = (i + 1).min(last);
    let w = (u - i as f64) as f32;
    std::array::from_fn(|d| frames[i][d] + w * (frames[j][d] - frames[i][d]))
}

/// The pose features of `frame_at` sampled `per_beat` times between each
/// pair of consecutive `beats`, row-major.
pub fn sample_poses(frame_at: impl Fn(f64) -> Target, beats: &[f32], per_beat: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(beats.len().saturating_sub(1) * per_beat * POSE_DIMS);
    for w in beats.windows(2) {
        for s in 0..per_beat {
            let u = f64::from(w[0]) + f64::from(w[1] - w[0]) * s as f64 / per_beat as f64;
            out.extend_from_slice(&frame_at(u)[..POSE_DIMS]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize) -> Vec<Target> {
        (0..n).map(|t| [t as f32; DIMS]).collect()
    }

    #[test]
    fn frames_interpolate_between_and_clamp_outside() {
        let f = ramp(5);
        assert_eq!(interpolate(&f, 1.25)[3], 1.25);
        assert_eq!(interpolate(&f, -2.0)[0], 0.0);
        assert_eq!(interpolate(&f, 9.0)[0], 4.0);
        assert_eq!(interpolate(&[], 1.0)[0], 0.0);
    }

    #[test]
    fn poses_are_sampled_evenly_between_beats() {
        let f = ramp(13);
        // Beats at 0, 4 and 12: two samples a beat at 0, 2, 4, 8.
        let s = sample_poses(|u| interpolate(&f, u), &[0.0, 4.0, 12.0], 2);
        assert_eq!(s.len(), 4 * POSE_DIMS);
        let firsts: Vec<f32> = s.chunks(POSE_DIMS).map(|r| r[0]).collect();
        assert_eq!(firsts, [0.0, 2.0, 4.0, 8.0]);
    }
}
