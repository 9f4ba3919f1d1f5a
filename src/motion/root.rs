//! Root motion: how the dancer travels and turns, the part of the motion that
//! the facing normalisation and the centring take out.
//!
//! Per frame `t` there are four channels ([`RootMotion`]): the centre's step
//! from frame `t-1` to `t` in the dancer's own frame at `t` (forward along
//! [`FORWARD`], sideways along +X, the dancer's right),
//! the centre's height, and the change of facing since `t-1`. Frame 0 has no
//! step and no turn. Integrating the channels from a [`Start`] gives back the
//! centre and the facing of every frame.

use std::f64::consts::{PI, TAU};

use glam::{DMat3, DVec3};

use super::facing::FORWARD;

/// Number of root-motion channels per frame.
pub const CHANNELS: usize = 4;
/// Names of the channels, in the order of [`RootMotion::to_array`].
pub const NAMES: [&str; CHANNELS] = ["forward", "sideways", "height", "yaw-rate"];

/// The root-motion channels of one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RootMotion {
    /// Step of the centre since the previous frame along the dancer's facing
    /// (cm per frame).
    pub forward: f32,
    /// Step of the centre since the previous frame towards the dancer's right
    /// (cm per frame).
    pub sideways: f32,
    /// Height of the centre: its Y (cm).
    pub height: f32,
    /// Turn about +Y since the previous frame (rad per frame, in (−π, π]).
    pub yaw_rate: f32,
}

impl RootMotion {
    /// The channels as `[forward, sideways, height, yaw_rate]`.
    pub fn to_array(self) -> [f32; CHANNELS] {
        [self.forward, self.sideways, self.height, self.yaw_rate]
    }

    /// The channels from `[forward, sideways, height, yaw_rate]`.
    pub fn from_array(a: [f32; CHANNELS]) -> Self {
        RootMotion {
            forward: a[0],
            sideways: a[1],
            height: a[2],
            yaw_rate: a[3],
        }
    }
}

/// Where and facing which way integration starts: the floor position of the
/// centre (x, z in cm) and the yaw (rad) of frame 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Start {
    /// X of the centre at frame 0 (cm).
    pub x: f64,
    /// Z of the centre at frame 0 (cm).
    pub z: f64,
    /// Yaw of frame 0 (rad), as [`facing::yaw`](super::facing::yaw) measures it.
    pub yaw: f64,
}

/// A world trajectory: the centre and the yaw of every frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// The centre of mass per frame (cm, +Y up).
    pub center: Vec<[f64; 3]>,
    /// The yaw per frame (rad, not wrapped: it keeps counting whole turns).
    pub yaw: Vec<f64>,
}

fn forward() -> DVec3 {
    DVec3::from(FORWARD.map(f64::from))
}

/// An angle brought into (−π, π].
pub fn wrap(angle: f64) -> f64 {
    let a = (angle + PI).rem_euclid(TAU) - PI;
    if a == -PI { PI } else { a }
}

/// The root-motion channels of a sequence from its centres (cm) and yaws (rad).
pub fn channels(center: &[[f32; 3]], yaw: &[f64]) -> Vec<RootMotion> {
    let pos = |i: usize| DVec3::from(center[i].map(f64::from));
    (0..center.len().min(yaw.len()))
        .map(|t| {
            let height = center[t][1];
            if t == 0 {
                return RootMotion {
                    height,
                    ..RootMotion::default()
                };
            }
            let step = pos(t) - pos(t - 1);
            let local = DMat3::from_rotation_y(-yaw[t]) * DVec3::new(step.x, 0.0, step.z);
            RootMotion {
                forward: local.dot(forward()) as f32,
                sideways: local.x as f32,
                height,
                yaw_rate: wrap(yaw[t] - yaw[t - 1]) as f32,
            }
        })
        .collect()
}

/// Integrates root-motion channels from `start` into the centre and yaw of
/// every frame; the inverse of [`channels`] (the yaw comes back unwrapped).
pub fn integrate(channels: &[RootMotion], start: Start) -> Trajectory {
    let mut out = Trajectory::default();
    let (mut x, mut z, mut yaw) = (start.x, start.z, start.yaw);
    for (t, c) in channels.iter().enumerate() {
        if t > 0 {
            yaw += f64::from(c.yaw_rate);
            let local = DVec3::X * f64::from(c.sideways) + forward() * f64::from(c.forward);
            let step = DMat3::from_rotation_y(yaw) * local;
            x += step.x;
            z += step.z;
        }
        out.center.push([x, f64::from(c.height), z]);
        out.yaw.push(yaw);
    }
    out
}

/// The turn (rad) every frame takes a share of when [`close`] takes the
/// turns out: a frame that does not turn takes a little.
const CLOSE_TURN: f64 = 1e-3;

/// The step (cm) every frame takes a share of when [`close`] takes the
/// travel out.
const CLOSE_STEP: f64 = 0.05;

/// Closes a round of root-motion channels danced again and again (frame 0's
/// step and turn are those from the round's last frame): its turns add up to
/// none and its steps to no travel, so that each round starts where and
/// facing as the last did. Each frame takes a share of the correction in
/// proportion to how far it turns or steps (and a little, [`CLOSE_TURN`] and
/// [`CLOSE_STEP`], for all), so the dancer's own pauses stay still and the
/// travel is bent and shortened where the dancer moves anyway.
pub fn close(round: &mut [RootMotion]) {
    bend(round, 0.0, DVec3::ZERO, &|_| 1.0);
}

/// The turn (rad) and the floor travel (cm, x and z) of a run of frames,
/// seen from the facing before its first (facing 0 there): what
/// integrating them adds to where the dancer is.
pub fn travel(run: &[RootMotion]) -> (f64, DVec3) {
    let mut yaw = 0.0;
    let mut travel = DVec3::ZERO;
    for c in run {
        yaw += f64::from(c.yaw_rate);
        travel += DMat3::from_rotation_y(yaw)
            * (DVec3::X * f64::from(c.sideways) + forward() * f64::from(c.forward));
    }
    (yaw, travel)
}

/// Bends a run of root-motion channels so that it turns by `turn` (rad) and
/// travels by `travel` (cm, seen from the facing before its first frame,
/// as [`travel`] measures it), in the way [`close`] closes a round to no
/// turn and no travel: each frame takes a share of the correction in
/// proportion to how far it turns or steps, times `weight` of the frame's
/// index in the run (1 everywhere for [`close`]).
pub fn bend(run: &mut [RootMotion], turn: f64, travel: DVec3, weight: &dyn Fn(usize) -> f64) {
    let envelope = weight;
    let share = |values: &[f64], least: f64| -> Vec<f64> {
        let weighted: Vec<f64> = values
            .iter()
            .enumerate()
            .map(|(k, v)| (v + least) * envelope(k))
            .collect();
        let total: f64 = weighted.iter().sum();
        weighted.iter().map(|w| w / total).collect()
    };
    let turns: Vec<f64> = run.iter().map(|c| f64::from(c.yaw_rate)).collect();
    let extra: f64 = turns.iter().sum::<f64>() - turn;
    let sizes: Vec<f64> = turns.iter().map(|t| t.abs()).collect();
    for (c, w) in run.iter_mut().zip(share(&sizes, CLOSE_TURN)) {
        c.yaw_rate = (f64::from(c.yaw_rate) - extra * w) as f32;
    }
    // The steps in the room, facing 0 before frame 0.
    let mut yaw = 0.0;
    let mut facing = Vec::with_capacity(run.len());
    let steps: Vec<DVec3> = run
        .iter()
        .map(|c| {
            yaw += f64::from(c.yaw_rate);
            facing.push(yaw);
            DMat3::from_rotation_y(yaw)
                * (DVec3::X * f64::from(c.sideways) + forward() * f64::from(c.forward))
        })
        .collect();
    let extra = steps.iter().sum::<DVec3>() - travel;
    let sizes: Vec<f64> = steps.iter().map(|s| s.length()).collect();
    for (((c, step), w), yaw) in run
        .iter_mut()
        .zip(&steps)
        .zip(share(&sizes, CLOSE_STEP))
        .zip(facing)
    {
        let local = DMat3::from_rotation_y(-yaw) * (*step - extra * w);
        c.forward = local.dot(forward()) as f32;
        c.sideways = local.x as f32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_brings_angles_into_half_open_range() {
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-PI) - PI).abs() < 1e-12);
        assert!((wrap(TAU + 0.25) - 0.25).abs() < 1e-12);
        assert!((wrap(-0.25) + 0.25).abs() < 1e-12);
    }

    #[test]
    fn walking_ahead_while_turning_is_forward_motion() {
        // A dancer turning 0.05 rad a frame and stepping 2 cm a frame the way
        // they face, crossing yaw ±π on the way.
        let (mut pos, mut yaw) = (DVec3::new(50.0, 0.0, -20.0), 3.0);
        let (mut center, mut yaws) = (Vec::new(), Vec::new());
        for t in 0..200 {
            if t > 0 {
                yaw += 0.05;
                pos += DMat3::from_rotation_y(yaw) * forward() * 2.0;
            }
            center.push([pos.x as f32, 90.0 + (t % 3) as f32, pos.z as f32]);
            yaws.push(wrap(yaw));
        }
        let ch = channels(&center, &yaws);
        for c in &ch[1..] {
            assert!((c.forward - 2.0).abs() < 1e-3, "{c:?}");
            assert!(c.sideways.abs() < 1e-3, "{c:?}");
            assert!((c.yaw_rate - 0.05).abs() < 1e-6, "{c:?}");
        }
        let start = Start {
            x: 50.0,
            z: -20.0,
            yaw: 3.0,
        };
        let path = integrate(&ch, start);
        for (a, b) in path.center.iter().zip(&center) {
            for k in 0..3 {
                assert!((a[k] - f64::from(b[k])).abs() < 1e-2, "{a:?} {b:?}");
            }
        }
        assert!((path.yaw[199] - (3.0 + 199.0 * 0.05)).abs() < 1e-4);
    }

    #[test]
    fn a_closed_round_ends_where_and_facing_as_it_began() {
        // Walking a quarter circle and some, with pauses: it neither closes
        // nor turns back.
        let mut round: Vec<RootMotion> = (0..200)
            .map(|t| RootMotion {
                forward: if t % 25 < 15 { 2.0 } else { 0.0 },
                sideways: if t % 25 < 15 { 0.3 } else { 0.0 },
                height: 90.0,
                yaw_rate: if t % 25 < 15 { 0.02 } else { 0.0 },
            })
            .collect();
        close(&mut round);
        let three: Vec<RootMotion> = round.iter().chain(&round).chain(&round).copied().collect();
        let path = integrate(&three, Start::default());
        for k in [0, 37, 199] {
            let (a, b) = (path.center[200 + k], path.center[400 + k]);
            assert!((a[0] - b[0]).hypot(a[2] - b[2]) < 1e-3, "{a:?} {b:?}");
            assert!((path.yaw[200 + k] - path.yaw[400 + k]).abs() < 1e-6);
        }
        // A pause stays a pause (nearly: it takes the small share).
        assert!(round[20].forward.abs() < 0.05, "{:?}", round[20]);
        assert!(round[20].yaw_rate.abs() < 1e-3);
    }
}
