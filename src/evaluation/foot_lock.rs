//! How the exported armature's feet and legs move: the measures of foot
//! locking, on the bones as a 3D tool imports them (in centimetres of the
//! armature, which stands 1.62 m tall), not on the model's joints.
//!
//! - [`contact_drift`]: during each foot contact, how far the held bone head
//!   (the ankle for the heel, the ball of the foot for the toe) strays from
//!   its mean place over the contact;
//! - [`bone_skating`]: [`super::feet`]'s skating ratio with the feet's bone
//!   heads as the points: a foot is planted when the lower of its ankle and
//!   toe bone heads is within [`PLANTED_CM`] of the floor, and skates when
//!   that point moves faster than [`SKATE_CM_S`];
//! - [`below_floor`]: how deep the heel and toe joints go below the floor;
//! - [`knee_speed`]: how fast each knee turns;
//! - [`FootLockQuality`]: all of them for one dance, locked against
//!   unlocked.

use crate::measure::feet::{FLOOR_QUANTILE, PLANTED_CM, SKATE_CM_S, Skating};
use crate::measure::tells::Heads;
use crate::retarget::{
    Armature, Contacts, Motion, RetargetError, armature::DANCER_HEIGHT, plant_feet, solve,
};
use crate::skeleton::{Bone, Clip, FootPart, Joints, Side};
use crate::stats::quantile;

/// Centimetres per metre of the armature.
const CM: f64 = 100.0;

/// The foot lock's measures of one dance: its clip with the feet locked
/// against the same clip unlocked.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FootLockQuality {
    /// Share of foot-part frames (two parts of two feet a frame) in contact.
    pub held_share: f64,
    /// 99th percentile of the contact drift of the locked clip (cm).
    pub drift_p99_cm: f64,
    /// The skating ratio of the bone heads, unlocked.
    pub skating_free: f64,
    /// The skating ratio of the bone heads, locked.
    pub skating_locked: f64,
    /// 99th percentile of the knees' angular speed, unlocked (deg/s).
    pub knee_p99_free: f64,
    /// 99th percentile of the knees' angular speed, locked (deg/s).
    pub knee_p99_locked: f64,
    /// 99th percentile of the depth of the heel and toe joints below the
    /// floor, locked (cm).
    pub below_p99_cm: f64,
}

impl FootLockQuality {
    /// The measures of a dance whose clip `free` was locked to `contacts`
    /// (found in it) as `locked`, on `armature`.
    pub fn of(armature: &Armature, free: &Clip, locked: &Clip, contacts: &Contacts) -> Self {
        let p99 = |mut v: Vec<f64>| quantile(&mut v, 0.99).unwrap_or(0.0);
        FootLockQuality {
            held_share: contacts.frames() as f64 / (4 * free.poses.len().max(1)) as f64,
            drift_p99_cm: p99(contact_drift(armature, locked, contacts)),
            skating_free: bone_skating(armature, free).skating_ratio,
            skating_locked: bone_skating(armature, locked).skating_ratio,
            knee_p99_free: p99(knee_speed(free)),
            knee_p99_locked: p99(knee_speed(locked)),
            below_p99_cm: p99(below_floor(armature, locked, &contacts.floor)),
        }
    }

    /// The measures of a dance as exported.
    pub fn of_exported(e: &Exported) -> Self {
        Self::of(&e.armature, &e.free, &e.locked, &e.contacts)
    }

    /// The mean of each measure over several dances (zeros for none).
    pub fn mean<'a>(all: impl IntoIterator<Item = &'a FootLockQuality>) -> Self {
        let all: Vec<&FootLockQuality> = all.into_iter().collect();
        let n = all.len().max(1) as f64;
        let m = |f: fn(&FootLockQuality) -> f64| all.iter().map(|q| f(q)).sum::<f64>() / n;
        FootLockQuality {
            held_share: m(|q| q.held_share),
            drift_p99_cm: m(|q| q.drift_p99_cm),
            skating_free: m(|q| q.skating_free),
            skating_locked: m(|q| q.skating_locked),
            knee_p99_free: m(|q| q.knee_p99_free),
            knee_p99_locked: m(|q| q.knee_p99_locked),
            below_p99_cm: m(|q| q.below_p99_cm),
        }
    }
}

/// A dance as `dance2gltf SONG` exports it: an armature fitted to its world
/// joints, the clip solved on it, and that clip with its feet locked to
/// the contacts found in it.
pub struct Exported {
    /// The fitted armature.
    pub armature: Armature,
    /// The solved clip, its feet free.
    pub free: Clip,
    /// The clip with its feet locked.
    pub locked: Clip,
    /// The foot contacts found.
    pub contacts: Contacts,
}

impl Exported {
    /// A dance given as world joints (cm, 25 fps, as the evaluation has
    /// them), retargeted as `dance2gltf SONG` retargets a dance.
    pub fn of_joints(poses: &[Joints]) -> Result<Exported, RetargetError> {
        let motion = Motion::from_body_joints(poses, crate::features::FPS as f32).facing_plus_z();
        let armature = Armature::fit(&motion, DANCER_HEIGHT)?;
        let free = solve(&armature, &motion)?;
        let (locked, contacts) = plant_feet(&armature, &free);
        Ok(Exported {
            armature,
            free,
            locked,
            contacts,
        })
    }

    /// The locked clip's bone heads (m) at every frame: what a 3D tool
    /// shows.
    pub fn heads(&self) -> Vec<Heads> {
        self.locked
            .poses
            .iter()
            .map(|p| self.armature.pose_globals(p).map(|g| g.position))
            .collect()
    }
}

/// Per frame of every contact, the distance (cm) of the contact's anchor
/// (the ankle for a heel contact, the ball of the foot for a toe contact)
/// from its mean position over the contact.
pub fn contact_drift(armature: &Armature, clip: &Clip, contacts: &Contacts) -> Vec<f64> {
    let mut drift = Vec::with_capacity(contacts.frames());
    for (side, part, contact) in contacts.iter() {
        let bone = part.anchor(side).index();
        let at: Vec<glam::Vec3> = contact
            .frames
            .clone()
            .filter(|&i| i < clip.poses.len())
            .map(|i| armature.pose_globals(&clip.poses[i])[bone].position)
            .collect();
        if at.is_empty() {
            continue;
        }
        let mean = at.iter().copied().sum::<glam::Vec3>() / at.len() as f32;
        drift.extend(at.iter().map(|p| f64::from(p.distance(mean)) * CM));
    }
    drift
}

/// The skating of a clip's feet measured on its bone heads (see the module's
/// documentation): the shares of [`bone_sliding`]'s frames.
pub fn bone_skating(armature: &Armature, clip: &Clip) -> Skating {
    let frames = bone_sliding(armature, clip);
    let feet = frames.iter().flatten();
    let total = 2 * frames.len();
    let planted = feet.clone().filter(|f| f.is_some()).count();
    let skating = feet.filter(|f| **f == Some(true)).count();
    let share = |part: usize, whole: usize| {
        if whole == 0 {
            0.0
        } else {
            part as f64 / whole as f64
        }
    };
    Skating {
        planted_share: share(planted, total),
        skating_ratio: share(skating, planted),
    }
}

/// Per frame after the first and per foot (left, right), whether the foot
/// is planted and then whether it slides, on the clip's bone heads: planted
/// within [`PLANTED_CM`] of the floor (the [`FLOOR_QUANTILE`] quantile over
/// frames of the lowest of the four bone heads), sliding when its lower
/// bone head moves faster than [`SKATE_CM_S`] across the floor.
pub fn bone_sliding(armature: &Armature, clip: &Clip) -> Vec<[Option<bool>; 2]> {
    let feet = Side::BOTH.map(|side| {
        [
            FootPart::Heel.anchor(side).index(),
            FootPart::Toe.anchor(side).index(),
        ]
    });
    // Per frame and foot, the lower bone head.
    let lower: Vec<[glam::Vec3; 2]> = (0..clip.poses.len())
        .map(|i| {
            let g = armature.pose_globals(&clip.poses[i]);
            feet.map(|[ankle, ball]| {
                let (a, b) = (g[ankle].position, g[ball].position);
                if b.y < a.y { b } else { a }
            })
        })
        .collect();
    let mut lowest: Vec<f64> = lower
        .iter()
        .map(|f| f64::from(f[0].y.min(f[1].y)) * CM)
        .collect();
    let floor = quantile(&mut lowest, FLOOR_QUANTILE).unwrap_or(0.0);
    let heads: Vec<[[glam::Vec3; 2]; 2]> = (0..clip.poses.len())
        .map(|i| {
            let g = armature.pose_globals(&clip.poses[i]);
            feet.map(|[ankle, ball]| [g[ankle].position, g[ball].position])
        })
        .collect();
    (1..clip.poses.len())
        .map(|i| {
            std::array::from_fn(|foot| {
                if f64::from(lower[i][foot].y) * CM - floor > PLANTED_CM {
                    return None;
                }
                let [ankle, ball] = heads[i][foot];
                let k = usize::from(ball.y < ankle.y);
                let step = heads[i][foot][k] - heads[i - 1][foot][k];
                Some(f64::from(step.x.hypot(step.z)) * CM * f64::from(clip.fps) > SKATE_CM_S)
            })
        })
        .collect()
}

/// Per frame and foot, how far (cm) the lower of the foot's heel and toe
/// joints lies below `floor` (the floor's height under each frame, m, as
/// [`Contacts::floor`] gives it); 0 on or above it.
pub fn below_floor(armature: &Armature, clip: &Clip, floor: &[f32]) -> Vec<f64> {
    let mut depth = Vec::with_capacity(2 * clip.poses.len());
    for (i, &level) in floor.iter().enumerate().take(clip.poses.len()) {
        let joints = armature.marker_positions(&armature.pose_globals(&clip.poses[i]));
        for side in Side::BOTH {
            let [heel, toe] = side.heel_and_toe();
            let low = joints[heel].y.min(joints[toe].y);
            depth.push(f64::from((level - low).max(0.0)) * CM);
        }
    }
    depth
}

/// Per frame from the second and per knee (left, right), the knee's angular
/// speed (degrees per second): the angle of the shin's turn relative to the
/// thigh since the frame before.
pub fn knee_speed(clip: &Clip) -> Vec<f64> {
    let knees = [Bone::LeftLeg.index(), Bone::RightLeg.index()];
    clip.poses
        .windows(2)
        .flat_map(|w| {
            knees.map(|k| {
                // The turn's angle from its half-angle's sine and cosine,
                // exact for small turns (unlike the arc cosine of a dot
                // product).
                let turn = w[0].rotations[k].inverse() * w[1].rotations[k];
                let angle = 2.0 * turn.xyz().length().atan2(turn.w.abs());
                f64::from(angle.to_degrees()) * f64::from(clip.fps)
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::contact::{Thresholds, detect};
    use crate::retarget::fixtures::{sliding, solved, standing};
    use crate::retarget::lock::lock;
    use glam::{Quat, Vec3};

    #[test]
    fn drift_is_what_the_lock_takes_away() {
        // The dancer slides 4 mm a frame: its feet drift over each contact
        // unless locked.
        let (armature, clip) = sliding();
        let contacts = detect(&armature, &clip, &Thresholds::default());
        let mut before = contact_drift(&armature, &clip, &contacts);
        let mut after = contact_drift(&armature, &lock(&armature, &clip, &contacts), &contacts);
        assert_eq!(before.len(), contacts.frames());
        assert!(quantile(&mut before, 0.99).unwrap() > 2.0, "{before:?}");
        assert!(quantile(&mut after, 1.0).unwrap() < 0.2, "{after:?}");
    }

    #[test]
    fn a_dance_s_measures_locked_against_unlocked() {
        let (armature, clip) = sliding();
        let contacts = detect(&armature, &clip, &Thresholds::default());
        let locked = lock(&armature, &clip, &contacts);
        let q = FootLockQuality::of(&armature, &clip, &locked, &contacts);
        assert!(q.held_share > 0.5 && q.held_share <= 1.0, "{q:?}");
        assert!(q.drift_p99_cm < 0.2, "{q:?}");
        // Sliding at 10 cm/s the unlocked feet do not skate; locked, they
        // move only between holds.
        assert_eq!(q.skating_free, 0.0);
        assert!(q.skating_locked < 0.2, "{q:?}");
        assert!(q.knee_p99_free < q.knee_p99_locked, "{q:?}");
        // Nothing goes below the floor but rounding (under 0.1 mm).
        assert!(q.below_p99_cm < 0.01, "{q:?}");
    }

    #[test]
    fn standing_feet_are_planted_and_gliding_ones_skate() {
        let (armature, clip) = solved(30, |_| standing(Vec3::ZERO, 0.0));
        let s = bone_skating(&armature, &clip);
        assert_eq!((s.planted_share, s.skating_ratio), (1.0, 0.0));
        // 2.4 cm a frame is 60 cm/s.
        let (armature, clip) = solved(30, |k| standing(Vec3::Z * 2.4 * k as f32, 0.0));
        let s = bone_skating(&armature, &clip);
        assert_eq!((s.planted_share, s.skating_ratio), (1.0, 1.0));
    }

    #[test]
    fn depth_below_the_floor_and_knee_speed() {
        let (armature, clip) = solved(10, |_| standing(Vec3::ZERO, 0.0));
        let lowest = armature
            .marker_positions(&armature.pose_globals(&clip.poses[0]))
            .iter()
            .map(|m| m.y)
            .fold(f32::INFINITY, f32::min);
        let depth = below_floor(&armature, &clip, &[lowest + 0.02; 10]);
        assert_eq!(depth.len(), 20);
        assert!(depth.iter().all(|d| (d - 2.0).abs() < 1e-3), "{depth:?}");
        assert!(
            below_floor(&armature, &clip, &[lowest - 0.01; 10])
                .iter()
                .all(|d| *d == 0.0)
        );
        // The left knee turning 0.01 rad a frame at 25 fps: 14.3 degrees a
        // second; the right one still.
        let mut turning = clip.clone();
        let still = clip.poses[0];
        for (k, pose) in turning.poses.iter_mut().enumerate() {
            *pose = still;
            let knee = &mut pose.rotations[Bone::LeftLeg.index()];
            *knee = (*knee * Quat::from_rotation_x(0.01 * k as f32)).normalize();
        }
        let speed = knee_speed(&turning);
        assert_eq!(speed.len(), 18);
        for pair in speed.chunks(2) {
            assert!(
                (pair[0] - 0.01f64.to_degrees() * 25.0).abs() < 0.05,
                "{pair:?}"
            );
            assert!(pair[1] < 1e-3);
        }
    }
}
