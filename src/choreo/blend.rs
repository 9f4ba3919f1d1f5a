//! Joining units without a jump: inertialization.
//!
//! At a join the new unit starts where its own capture was, not where the
//! previous unit left off. Rather than cross-fading two running motions,
//! the difference between them at the join, in value and in velocity, is
//! added to the new unit and made to die out over the blend ([`Offset`]):
//! the motion passes through the join with the previous unit's position
//! and velocity and has settled onto the new unit when the blend ends. This
//! is inertialization (D. Bollo, GDC 2016 and 2018).
//!
//! The offset dies out in steps, one a beat: over a blend of `k` beats of
//! `B` frames the value part falls by `1/k` in each beat along
//! `s(u) = 10u³ − 15u⁴ + 6u⁵`, `u` the fraction of the beat gone (no
//! velocity and no acceleration where a beat starts and ends). So the
//! correction moves between the beats and rests on them: the dance's pauses
//! on the beats stay where the capture had them, which is what keeps a
//! composed dance on the beat. The velocity part dies out over
//! [`VELOCITY_FRAMES`] as `V v (1 − v)³`, `v = τ / V` (velocity 1 at the
//! join, none at the end); it is kept short, as over a long blend a
//! velocity difference would carry the joints far (its peak is a tenth of
//! its length times the difference).
//!
//! [`blend_frames`] sets `T`: at least one beat, and long enough that the
//! correction adds at most [`ADDED_SPEED_CM`] a frame to the joints.

use crate::motion::target::{DIMS, Target};

/// The most the value part of a blend may add to the joints' speed (cm a
/// frame, root mean square over the joints): 0.8 cm a frame is 20 cm/s, a
/// fifth of a cha-cha's and two fifths of a waltz's mean joint speed.
pub const ADDED_SPEED_CM: f64 = 0.8;

/// Frames over which a velocity difference at a join dies out: it carries
/// the joints at most `0.105 V` times the difference away, under half a
/// frame's difference.
pub const VELOCITY_FRAMES: f64 = 4.0;

/// The peak speed of the value part in a beat of `B` frames is `15 / (8 B)`
/// times the share of the offset that beat removes: over `k` beats, `15 /
/// (8 k B)` times the offset.
const PEAK_SPEED: f64 = 15.0 / 8.0;

/// The blend length (frames) for an offset of `rms_cm` (root mean square
/// over the joints) at a join whose first beat is `beat` frames long: whole
/// beats, at least one, and enough that the correction adds at most
/// [`ADDED_SPEED_CM`] to the joints' speed.
pub fn blend_frames(rms_cm: f64, beat: f64) -> f64 {
    let beat = beat.max(1.0);
    let needed = PEAK_SPEED * rms_cm / ADDED_SPEED_CM;
    (needed / beat).ceil().max(1.0) * beat
}

/// The difference between two motions at a join, dying out over a blend.
#[derive(Clone, Debug, PartialEq)]
pub struct Offset {
    /// The difference in value at the join, per channel.
    pub value: Target,
    /// The difference in velocity (per frame), per channel.
    pub velocity: Target,
    /// The blend's length (frames), per channel.
    pub frames: Target,
    /// The length of the blend's steps (frames): a beat.
    pub beat: f64,
    /// Frames over which the velocity difference dies out
    /// ([`VELOCITY_FRAMES`] at a join).
    pub velocity_frames: f64,
}

impl Offset {
    /// The offset that carries motion `to` on from `from` at a join, over a
    /// blend of `frames` per channel in steps of `beat` frames: `from` and
    /// its velocity there, less `to`'s.
    pub fn between(
        from: (&Target, &Target),
        to: (&Target, &Target),
        frames: &Target,
        beat: f64,
    ) -> Offset {
        Offset {
            value: std::array::from_fn(|d| from.0[d] - to.0[d]),
            velocity: std::array::from_fn(|d| from.1[d] - to.1[d]),
            frames: frames.map(|f| f.max(1.0)),
            beat: beat.max(1.0),
            velocity_frames: VELOCITY_FRAMES,
        }
    }

    /// The offset `tau` frames after the join, added to the new motion
    /// (zero before the join and, channel by channel, after the blend).
    pub fn at(&self, tau: f64) -> Target {
        if tau < 0.0 {
            return [0.0; DIMS];
        }
        std::array::from_fn(|d| {
            let frames = f64::from(self.frames[d]);
            if tau >= frames {
                return 0.0;
            }
            // In steps of a beat (the whole blend for one shorter than a
            // beat).
            let step = self.beat.min(frames);
            let steps = (frames / step).round().max(1.0);
            let done = (tau / step).floor();
            let u = tau / step - done;
            let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
            let value = (1.0 - (done + s) / steps).max(0.0);
            let span = self.velocity_frames.min(frames);
            let v = (tau / span).min(1.0);
            let velocity = span * v * (1.0 - v).powi(3);
            (f64::from(self.value[d]) * value + f64::from(self.velocity[d]) * velocity) as f32
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offset_starts_at_the_difference_and_dies_out_by_the_end() {
        let from = ([1.0f32; DIMS], [0.5f32; DIMS]);
        let to = ([0.0f32; DIMS], [0.0f32; DIMS]);
        let o = Offset::between((&from.0, &from.1), (&to.0, &to.1), &[12.0; DIMS], 12.0);
        assert!((o.at(0.0)[0] - 1.0).abs() < 1e-6);
        // Its velocity at the join is the velocity difference.
        let h = 1e-3;
        let v = (o.at(h)[0] - o.at(0.0)[0]) / h as f32;
        assert!((v - 0.5).abs() < 1e-2, "{v}");
        // Nothing is left at the end, and it arrives without a kink.
        assert!(o.at(12.0 - 1e-6)[0].abs() < 1e-5);
        assert!((o.at(12.0 - h)[0] - o.at(12.0 - 2.0 * h)[0]).abs() < 1e-5);
        assert_eq!(o.at(12.0)[0], 0.0);
        assert_eq!(o.at(-1.0)[0], 0.0);
    }

    #[test]
    fn a_value_offset_moves_fastest_half_way() {
        let (two, zero) = ([2.0; DIMS], [0.0; DIMS]);
        let o = Offset::between((&two, &zero), (&zero, &zero), &[10.0; DIMS], 10.0);
        let speed = |t: f64| (o.at(t + 0.01)[0] - o.at(t)[0]).abs() / 0.01;
        assert!(speed(4.99) > speed(2.0) && speed(4.99) > speed(8.0));
        assert!((speed(4.995) - PEAK_SPEED as f32 * 2.0 / 10.0).abs() < 1e-2);
    }

    #[test]
    fn a_blend_of_several_beats_rests_on_each_beat() {
        let (three, zero) = ([3.0; DIMS], [0.0; DIMS]);
        let o = Offset::between((&three, &zero), (&zero, &zero), &[30.0; DIMS], 10.0);
        let speed = |t: f64| (o.at(t + 0.01)[0] - o.at(t)[0]).abs() / 0.01;
        for beat in [10.0, 20.0] {
            assert!(speed(beat) < 1e-3, "moving at beat {beat}");
            assert!((o.at(beat)[0] - 3.0 * (1.0 - beat as f32 / 30.0)).abs() < 1e-4);
        }
        assert!(speed(15.0) > 0.4 * speed(5.0) && speed(15.0) < 1.1 * speed(5.0));
    }

    #[test]
    fn blends_are_whole_beats_long_enough_for_the_offset() {
        assert_eq!(blend_frames(0.5, 17.0), 17.0);
        // 30 cm at 0.8 cm a frame of added speed needs 70 frames: 6 beats of 12.
        assert_eq!(blend_frames(30.0, 12.0), 72.0);
        let t = blend_frames(10.0, 14.0);
        assert!(PEAK_SPEED * 10.0 / t <= ADDED_SPEED_CM);
    }
}
