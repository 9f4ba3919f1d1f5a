//! Frame-rate conversion of a clip: the root position is interpolated
//! linearly and every rotation by slerp, at the new rate's instants.

use crate::skeleton::{Clip, Pose};

use super::ExportError;

/// Frame rates the command line offers: the dataset's native 25 and the usual
/// film, video and game rates.
pub const FRAME_RATES: [u32; 4] = [24, 25, 30, 60];

/// The clip sampled at `fps` frames per second, from its first frame to its
/// last (never past it). The same rate returns a copy.
pub fn resample(clip: &Clip, fps: f32) -> Result<Clip, ExportError> {
    super::check(clip)?;
    if !(fps.is_finite() && fps > 0.0) {
        return Err(ExportError::FrameRate(fps));
    }
    if fps == clip.fps {
        return Ok(clip.clone());
    }
    let last = clip.poses.len() - 1;
    // Frames at k / fps for every k with k / fps <= duration (f64 against rounding).
    let steps = ((last as f64) * fps as f64 / clip.fps as f64 + 1e-9).floor() as usize;
    let poses = (0..=steps)
        .map(|k| {
            let u = k as f64 * clip.fps as f64 / fps as f64;
            let i = (u.floor() as usize).min(last);
            let t = (u - i as f64) as f32;
            let a = &clip.poses[i];
            let b = &clip.poses[(i + 1).min(last)];
            Pose {
                root: a.root.lerp(b.root, t),
                rotations: std::array::from_fn(|j| {
                    a.rotations[j].slerp(b.rotations[j], t).normalize()
                }),
            }
        })
        .collect();
    let mut out = Clip { fps, poses };
    out.make_continuous();
    Ok(out)
}
