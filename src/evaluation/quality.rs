//! The measures of one dance (pure functions of its frames, the music's
//! beats and its style), and their mean over several dances: what the
//! evaluation's runner ([`super::evaluate`]) reports per song and per set.

use serde::Serialize;

use super::foot_lock::{Exported, FootLockQuality};
use crate::measure::beats::{bas_bailando, bas_fact, kinematic_beats, speed_at_beats};
use crate::measure::body::{bone_variation, jerk};
use crate::measure::feet::{lodge_skating, pfc, skating};
use crate::measure::timing::bar_lock;
use crate::model::metric::joint_speed;
use crate::motion::Style;
use crate::motion::target::Target;
use crate::skeleton::Joints;

/// PFC is reported × 10⁴, as EDGE does.
pub const PFC_SCALE: f64 = 1e4;

/// The per-dance measures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MotionQuality {
    /// Mean joint speed relative to the pelvis, facing-normalised (cm/s).
    pub joint_speed_cm_s: f64,
    /// Kinematic beats (Bailando's) per minute.
    pub kinematic_beats_per_min: f64,
    /// Bailando's beat alignment score (mean over music beats).
    pub bas_bailando: f64,
    /// FACT's beat alignment score (mean over kinematic beats).
    pub bas_fact: f64,
    /// Smoothed joint speed at the music beats over its mean (below 1: the
    /// dance slows on the beats).
    pub speed_at_beats: f64,
    /// How the dance's bar events lie in the music's beat grid folded by
    /// the style's bar: the phase-locking value ([`bar_lock`]).
    pub bar_lock: f64,
    /// EDGE's physical foot contact score × 10⁴ (lower is better).
    pub pfc: f64,
    /// Share of foot-frames with the foot planted.
    pub planted_share: f64,
    /// Share of planted foot-frames that slide.
    pub skating_ratio: f64,
    /// Lodge's foot-skating ratio ([`lodge_skating`]): by its own contact
    /// and sliding thresholds, for setting beside Lodge's published figures.
    pub lodge_skating_ratio: f64,
    /// Mean standard deviation of the bone lengths (cm).
    pub bone_std_cm: f64,
    /// Mean coefficient of variation of the bone lengths (%).
    pub bone_cv_percent: f64,
    /// Mean jerk of the joints (m/s³).
    pub jerk_m_s3: f64,
    /// The dance retargeted onto the exported armature, its feet locked
    /// against unlocked.
    pub foot_lock: FootLockQuality,
}

impl MotionQuality {
    /// The measures of a dance in `style`: its target frames (for the joint
    /// speed), its world joints, the same dance as exported, and the music
    /// beats as frames of the dance.
    pub fn of(
        targets: &[Target],
        poses: &[Joints],
        exported: &Exported,
        beats: &[usize],
        style: Style,
    ) -> MotionQuality {
        let skate = skating(poses);
        let bones = bone_variation(poses);
        MotionQuality {
            joint_speed_cm_s: joint_speed(targets),
            kinematic_beats_per_min: beat_rate(poses),
            bas_bailando: bas_bailando(poses, beats),
            bas_fact: bas_fact(poses, beats),
            speed_at_beats: speed_at_beats(poses, beats),
            bar_lock: bar_lock(poses, beats, style).r,
            pfc: pfc(poses) * PFC_SCALE,
            planted_share: skate.planted_share,
            skating_ratio: skate.skating_ratio,
            lodge_skating_ratio: lodge_skating(poses),
            bone_std_cm: bones.std_cm,
            bone_cv_percent: bones.cv_percent,
            jerk_m_s3: jerk(poses),
            foot_lock: FootLockQuality::of_exported(exported),
        }
    }

    /// The mean of each measure over several dances (zeros for none).
    pub fn mean<'a>(all: impl IntoIterator<Item = &'a MotionQuality>) -> MotionQuality {
        let all: Vec<&MotionQuality> = all.into_iter().collect();
        let n = all.len().max(1) as f64;
        let m = |f: fn(&MotionQuality) -> f64| all.iter().map(|q| f(q)).sum::<f64>() / n;
        MotionQuality {
            joint_speed_cm_s: m(|q| q.joint_speed_cm_s),
            kinematic_beats_per_min: m(|q| q.kinematic_beats_per_min),
            bas_bailando: m(|q| q.bas_bailando),
            bas_fact: m(|q| q.bas_fact),
            speed_at_beats: m(|q| q.speed_at_beats),
            bar_lock: m(|q| q.bar_lock),
            pfc: m(|q| q.pfc),
            planted_share: m(|q| q.planted_share),
            skating_ratio: m(|q| q.skating_ratio),
            lodge_skating_ratio: m(|q| q.lodge_skating_ratio),
            bone_std_cm: m(|q| q.bone_std_cm),
            bone_cv_percent: m(|q| q.bone_cv_percent),
            jerk_m_s3: m(|q| q.jerk_m_s3),
            foot_lock: FootLockQuality::mean(all.iter().map(|q| &q.foot_lock)),
        }
    }
}

/// Kinematic beats per minute of a dance.
pub fn beat_rate(poses: &[Joints]) -> f64 {
    let minutes = poses.len() as f64 / crate::features::FPS / 60.0;
    kinematic_beats(poses).len() as f64 / minutes.max(1e-9)
}
