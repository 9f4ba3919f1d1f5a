//! Analytic two-bone inverse kinematics for a leg: the thigh and the shin
//! turned so that the ankle reaches a target, the knee bending in the plane
//! the unlocked pose gives it.
//!
//! The law of cosines gives the knee's place: at `thigh · cos α` along the
//! hip-to-target line and `thigh · sin α` off it, where
//! `cos α = (thigh² + reach² − shin²) / (2 · thigh · reach)`. Which way off
//! the line is the knee's pole, taken from the pose before the correction
//! (its knee's offset from the hip-to-target line, with the thigh's hinge
//! axis for a leg too straight to say), so a corrected leg bends as its
//! unlocked self did. Each bone then turns by the smallest rotation onto its
//! new direction, which keeps its twist.

use glam::{Quat, Vec3};

/// The stretch of the last part of a leg's reach, as a share of the reach,
/// over which the leg straightens softly: a target farther than the reach
/// less this gets the ankle only asymptotically closer to the straight leg's
/// reach. Near straight, the knee's angle changes fastest with the distance
/// to the target (by 20 degrees over the last 2 % of the reach), so a
/// target a little beyond the reach would otherwise snap the knee straight.
pub const SOFT_ZONE: f32 = 0.02;

/// Weight of the hinge axis's bend direction against the knee's offset from
/// the hip-to-target line (in thigh lengths): it decides the pole only when
/// the knee is within about 3 degrees of straight, where the offset is mostly
/// noise.
const HINGE_WEIGHT: f32 = 0.05;

/// A leg's chain in world space: where its hip, knee and ankle are, and its
/// thigh's hinge axis (the axis the knee bends about, the thigh's local X).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    /// The thigh's head.
    pub hip: Vec3,
    /// The shin's head.
    pub knee: Vec3,
    /// The foot's head.
    pub ankle: Vec3,
    /// The knee's bend axis: bending the knee turns the shin about it by a
    /// positive angle (a knee bent forward, for a leg facing +Z, has +X).
    pub hinge: Vec3,
}

/// What the solver does to a chain: the world-space turns of the thigh and
/// of the shin, and where the ankle ends up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turns {
    /// Applied on the left of the thigh's world rotation (about the hip).
    pub thigh: Quat,
    /// Applied on the left of the shin's world rotation; it includes the
    /// thigh's turn.
    pub shin: Quat,
    /// The ankle after both turns: the target, or the nearest point the leg
    /// reaches on the line from the hip towards it.
    pub ankle: Vec3,
}

impl Chain {
    /// The thigh's and the shin's lengths.
    pub fn lengths(&self) -> (f32, f32) {
        (self.hip.distance(self.knee), self.knee.distance(self.ankle))
    }

    /// The farthest the ankle gets from the hip, the leg straight.
    pub fn reach(&self) -> f32 {
        let (a, b) = self.lengths();
        a + b
    }

    /// The farthest the ankle gets from the hip exactly: the reach less the
    /// [`SOFT_ZONE`].
    pub fn firm_reach(&self) -> f32 {
        self.reach() * (1.0 - SOFT_ZONE)
    }

    /// Turns the thigh and the shin so that the ankle reaches `target`: at
    /// its distance from the hip if that is at most [`Chain::firm_reach`],
    /// beyond it softly (see [`SOFT_ZONE`]), and at least as far as the leg
    /// folded can be.
    pub fn reach_for(&self, target: Vec3) -> Turns {
        let (a, b) = self.lengths();
        let to_target = target - self.hip;
        let Some(d) = to_target.try_normalize() else {
            return Turns {
                thigh: Quat::IDENTITY,
                shin: Quat::IDENTITY,
                ankle: self.ankle,
            };
        };
        let (firm, soft) = (self.firm_reach(), (a + b) * SOFT_ZONE);
        let c = to_target.length();
        let c = if c > firm && soft > 0.0 {
            (a + b) - soft * (-(c - firm) / soft).exp()
        } else {
            c
        }
        .clamp((a - b).abs() * (1.0 + 1e-4) + 1e-6, (a + b) * (1.0 - 1e-6));
        let thigh_now = self.knee - self.hip;
        let off_line = thigh_now - d * thigh_now.dot(d);
        let pole = (off_line + d.cross(self.hinge) * (HINGE_WEIGHT * a))
            .try_normalize()
            .unwrap_or_else(|| d.any_orthonormal_vector());
        let cos = ((a * a + c * c - b * b) / (2.0 * a * c)).clamp(-1.0, 1.0);
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let knee = self.hip + (d * cos + pole * sin) * a;
        let ankle = self.hip + d * c;
        let thigh = arc(thigh_now, knee - self.hip);
        let carried = thigh * (self.ankle - self.knee);
        let shin = arc(carried, ankle - knee) * thigh;
        Turns {
            thigh,
            shin: shin.normalize(),
            ankle,
        }
    }
}

/// How far the hip must come down (along −Y) for `target` to be within
/// `reach` of it: 0 when it already is; `None` when lowering alone cannot do
/// it (the target is farther than `reach` sideways) or the target is above
/// the hip.
pub fn drop_to_reach(hip: Vec3, target: Vec3, reach: f32) -> Option<f32> {
    let v = target - hip;
    if v.length_squared() <= reach * reach {
        return Some(0.0);
    }
    let side = v.x * v.x + v.z * v.z;
    let below = -v.y;
    if side >= reach * reach || below <= 0.0 {
        return None;
    }
    Some(below - (reach * reach - side).sqrt())
}

/// The smallest turn about `axis` (a unit vector) through `pivot` that brings
/// `point` up to the height `height`, or as high as it gets if no turn
/// reaches it; the identity if it is there already.
pub fn lift_about(point: Vec3, pivot: Vec3, axis: Vec3, height: f32) -> Quat {
    if point.y >= height {
        return Quat::IDENTITY;
    }
    // With v = point − pivot split along the axis and across it (across, and
    // across turned a quarter about the axis), the height after a turn by θ
    // is pivot.y + along.y + across.y cos θ + quarter.y sin θ.
    let v = point - pivot;
    let along = axis * axis.dot(v);
    let across = v - along;
    let quarter = axis.cross(across);
    let (a, b) = (across.y, quarter.y);
    let r = a.hypot(b);
    if r < 1e-9 {
        return Quat::IDENTITY;
    }
    let phase = b.atan2(a);
    let c = ((height - pivot.y - along.y) / r).clamp(-1.0, 1.0);
    let wrap = |t: f32| {
        (t + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU) - std::f32::consts::PI
    };
    let (t1, t2) = (wrap(phase + c.acos()), wrap(phase - c.acos()));
    let angle = if t1.abs() <= t2.abs() { t1 } else { t2 };
    Quat::from_axis_angle(axis, angle)
}

/// The smallest rotation taking the direction of `from` to that of `to`
/// (the identity for a zero vector).
pub(crate) fn arc(from: Vec3, to: Vec3) -> Quat {
    match (from.try_normalize(), to.try_normalize()) {
        (Some(f), Some(t)) => Quat::from_rotation_arc(f, t),
        _ => Quat::IDENTITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A leg hanging from the origin with its knee bent forward (+Z) by
    /// `bend` radians: thigh 0.45, shin 0.42.
    fn leg(bend: f32) -> Chain {
        let knee = Vec3::new(0.0, -0.45, 0.0);
        let ankle = knee + Quat::from_rotation_x(bend) * Vec3::new(0.0, -0.42, 0.0);
        let ankle = Quat::from_rotation_x(-bend / 2.0) * ankle;
        let knee = Quat::from_rotation_x(-bend / 2.0) * knee;
        Chain {
            hip: Vec3::ZERO,
            knee,
            ankle,
            hinge: Vec3::X,
        }
    }

    #[test]
    fn the_ankle_reaches_a_reachable_target_and_the_bones_keep_their_lengths() {
        let chain = leg(0.6);
        for target in [
            Vec3::new(0.05, -0.75, 0.1),
            Vec3::new(-0.1, -0.6, -0.05),
            Vec3::new(0.0, -0.85, 0.0),
        ] {
            let turns = chain.reach_for(target);
            assert!(turns.ankle.distance(target) < 1e-5, "{target}");
            let knee = chain.hip + turns.thigh * (chain.knee - chain.hip);
            let ankle = knee + turns.shin * (chain.ankle - chain.knee);
            assert!(ankle.distance(target) < 1e-4, "{ankle} vs {target}");
            assert!((knee.distance(chain.hip) - 0.45).abs() < 1e-5);
            assert!((ankle.distance(knee) - 0.42).abs() < 1e-5);
        }
    }

    #[test]
    fn the_current_ankle_as_target_changes_nothing() {
        let chain = leg(0.8);
        let turns = chain.reach_for(chain.ankle);
        assert!(turns.thigh.angle_between(Quat::IDENTITY) < 1e-3);
        assert!(turns.shin.angle_between(Quat::IDENTITY) < 1e-3);
    }

    #[test]
    fn the_knee_keeps_bending_the_way_it_did() {
        // Bent forward, the knee stays in front of the hip-ankle line when
        // the target comes closer; a straight leg bends forward too (its
        // hinge axis decides).
        for bend in [0.7, 0.0] {
            let chain = leg(bend);
            let turns = chain.reach_for(Vec3::new(0.0, -0.7, 0.02));
            let knee = chain.hip + turns.thigh * (chain.knee - chain.hip);
            assert!(knee.z > 0.1, "bend {bend}: knee at {knee}");
            assert!(
                knee.x.abs() < 1e-4,
                "bend {bend}: knee left its plane: {knee}"
            );
        }
    }

    #[test]
    fn a_target_out_of_reach_straightens_the_leg_towards_it_softly() {
        let chain = leg(0.5);
        let target = Vec3::new(0.0, -1.2, 0.3);
        let turns = chain.reach_for(target);
        let reached = turns.ankle.length();
        assert!(reached < 0.87 && reached > 0.87 * (1.0 - 1e-3), "{reached}");
        assert!(turns.ankle.normalize().dot(target.normalize()) > 0.9999);
        // In the soft zone the ankle falls short of the target, less so the
        // nearer the target is to the firm reach; within it, it is exact.
        let dir = Vec3::new(0.0, -1.0, 0.1).normalize();
        let firm = chain.firm_reach();
        let short = |c: f32| c - chain.reach_for(dir * c).ankle.length();
        assert!(short(firm) < 1e-5);
        assert!(short(firm + 0.005) > 0.0);
        assert!(short(firm + 0.005) < short(firm + 0.02));
        assert!(short(0.87) < 0.87 * SOFT_ZONE);
    }

    #[test]
    fn a_point_below_a_height_turns_up_to_it_by_the_smaller_turn() {
        let pivot = Vec3::new(0.0, 0.1, 0.0);
        let point = Vec3::new(0.0, 0.05, 0.15);
        let turn = lift_about(point, pivot, Vec3::X, 0.08);
        let lifted = pivot + turn * (point - pivot);
        assert!((lifted.y - 0.08).abs() < 1e-5, "{lifted}");
        // The smaller of the two turns that reach the height: the point
        // stays in front of the pivot.
        assert!(lifted.z > 0.0 && turn.angle_between(Quat::IDENTITY) < 0.5);
        assert_eq!(lift_about(point, pivot, Vec3::X, 0.0), Quat::IDENTITY);
        // Out of reach: as high as it gets.
        let top = lift_about(point, pivot, Vec3::X, 0.5);
        let highest = pivot + top * (point - pivot);
        assert!((highest.y - (0.1 + (point - pivot).length())).abs() < 1e-4);
    }

    #[test]
    fn the_hip_drops_just_enough() {
        let hip = Vec3::new(0.0, 1.0, 0.0);
        let target = Vec3::new(0.3, 0.05, 0.4);
        assert_eq!(drop_to_reach(hip, target, 1.2), Some(0.0));
        let drop = drop_to_reach(hip, target, 0.9).unwrap();
        let lowered = hip - Vec3::Y * drop;
        assert!((lowered.distance(target) - 0.9).abs() < 1e-5, "{drop}");
        assert_eq!(drop_to_reach(hip, Vec3::new(1.0, 0.0, 0.0), 0.9), None);
        assert_eq!(drop_to_reach(hip, Vec3::new(0.0, 2.0, 0.0), 0.9), None);
    }
}
