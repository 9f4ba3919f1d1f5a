//! Where the dance's travel goes: on the hips (as danced), on a root bone
//! at the floor under them (root motion, for game engines that move the
//! character by it), or nowhere (the dance in place).
//!
//! The travel is the hips' path on the floor and their heading, smoothed
//! ([`Travel::smoothing`]: a centred moving average, round the loop for a
//! loop, whose last frame is its first): what a dancer covers and where
//! they face over a few steps. What the smoothing leaves, the hips' sway about it and
//! their turning to and fro, stays on the hips. Taking the travel out turns
//! and moves each frame's whole body by the same rigid motion, so the feet
//! keep their place against the hips.

use glam::{Mat4, Quat, Vec3};

use super::Armature;
use super::onto::NodeClip;
use crate::character::{Humanoid, Rig};
use crate::skeleton::{Bone, Clip, Pose};

/// Seconds over which the travel is smoothed, its floor path and its
/// heading apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smoothing {
    /// The floor path's window.
    pub floor: f32,
    /// The heading's window.
    pub heading: f32,
}

/// A root bone's: two bars of a waltz, about one figure, for both, so the
/// root glides as a game moves a character and the hips keep the sway.
pub const ROOT_SMOOTHING: Smoothing = Smoothing {
    floor: 2.0,
    heading: 2.0,
};

/// A dance in place: the floor path over half a beat at 120 BPM, so that
/// the steps' travel goes too and only the body's quickest sway stays (the
/// hips then range over a few centimetres), and the heading over a figure,
/// so that the turns within it stay and only their drift goes.
pub const IN_PLACE_SMOOTHING: Smoothing = Smoothing {
    floor: 0.25,
    heading: 2.0,
};

/// Where the dance's travel goes.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    strum::EnumString,
    strum::IntoStaticStr,
    strum::EnumIter,
    strum::Display,
)]
#[strum(serialize_all = "kebab-case", ascii_case_insensitive)]
pub enum Travel {
    /// On the hips, as danced.
    #[default]
    Hips,
    /// On a root bone at the floor under the hips; the hips keep the sway.
    Root,
    /// Nowhere: the dance on the spot.
    InPlace,
}

impl Travel {
    /// Its name: `hips`, `root` or `in-place`.
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// What it does, in a line (for menus).
    pub fn description(self) -> &'static str {
        match self {
            Travel::Hips => "The travel on the hips, as danced",
            Travel::Root => {
                "A root bone at the floor carries the travel and the heading (root motion)"
            }
            Travel::InPlace => {
                "The dance on the spot: the travel and the heading's drift taken out"
            }
        }
    }

    /// How the travel it takes off the hips is smoothed (none for
    /// [`Travel::Hips`], which takes none).
    pub fn smoothing(self) -> Option<Smoothing> {
        match self {
            Travel::Hips => None,
            Travel::Root => Some(ROOT_SMOOTHING),
            Travel::InPlace => Some(IN_PLACE_SMOOTHING),
        }
    }

    /// Every name, for messages.
    pub fn names() -> Vec<&'static str> {
        use strum::IntoEnumIterator;
        Travel::iter().map(Travel::name).collect()
    }
}

/// The travel of a clip, per frame: where on the floor and facing which way.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The floor point (m, y = 0).
    pub positions: Vec<Vec3>,
    /// The heading about +Y (rad, 0 facing +Z).
    pub headings: Vec<f32>,
}

impl Track {
    /// Frame `i`'s turn about +Y.
    pub fn rotation(&self, i: usize) -> Quat {
        Quat::from_rotation_y(self.headings[i])
    }
}

/// The hips' heading in a pose (rad about +Y, 0 facing +Z as at rest).
fn heading(armature: &Armature, pose: &Pose) -> f32 {
    let hips = Bone::Hips.index();
    let forward = pose.rotations[hips] * armature.rest_local[hips].inverse() * Vec3::Z;
    forward.x.atan2(forward.z)
}

/// The travel of `clip` (see the module's introduction), smoothed as
/// `smoothing` says; `looped` when its
/// last frame is its first and it plays round and round.
pub fn track(armature: &Armature, clip: &Clip, smoothing: Smoothing, looped: bool) -> Track {
    let n = clip.poses.len();
    // Headings unwrapped, so that the average does not jump at ±π.
    let mut headings: Vec<f32> = Vec::with_capacity(n);
    for pose in &clip.poses {
        let h = heading(armature, pose);
        let h = match headings.last() {
            Some(&prev) => prev + wrap(h - prev),
            None => h,
        };
        headings.push(h);
    }
    let floor: Vec<Vec3> = clip.poses.iter().map(|p| p.root.with_y(0.0)).collect();
    let half = |seconds: f32| ((seconds * clip.fps) / 2.0).round() as usize;
    Track {
        positions: smooth(&floor, half(smoothing.floor), looped),
        headings: smooth(&headings, half(smoothing.heading), looped),
    }
}

/// An angle brought into [-π, π].
fn wrap(a: f32) -> f32 {
    a.sin().atan2(a.cos())
}

/// The centred moving average of `values` over `2 half + 1` frames: round
/// the ring of all but the last frame when `looped` (the last is the first
/// again), else over the frames there are near either end.
fn smooth<T>(values: &[T], half: usize, looped: bool) -> Vec<T>
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f32, Output = T>,
{
    let n = values.len();
    if n < 2 {
        return values.to_vec();
    }
    if looped {
        let ring = n - 1;
        // A ring value k rounds away from frame i: the whole round's drift,
        // if any is left, is carried with it.
        let drift = values[ring] - values[0];
        let at = |k: isize| {
            let rounds = k.div_euclid(ring as isize);
            let i = k.rem_euclid(ring as isize) as usize;
            values[i] + drift * rounds as f32
        };
        let half = half.min(ring / 2) as isize;
        let mut out: Vec<T> = (0..ring as isize)
            .map(|i| {
                let sum = (i - half..=i + half)
                    .map(at)
                    .fold(values[0] * 0.0, |a, b| a + b);
                sum * (1.0 / (2 * half + 1) as f32)
            })
            .collect();
        out.push(out[0] + drift);
        return out;
    }
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half).min(n - 1));
            let sum = values[a..=b].iter().fold(values[0] * 0.0, |s, &v| s + v);
            sum * (1.0 / (b - a + 1) as f32)
        })
        .collect()
}

/// `clip` with `track` taken out: each frame's body turned and moved so
/// that its track's point is the origin, facing +Z.
pub fn without(clip: &Clip, track: &Track) -> Clip {
    let poses = clip
        .poses
        .iter()
        .enumerate()
        .map(|(i, pose)| {
            let undo = track.rotation(i).inverse();
            let mut rotations = pose.rotations;
            let hips = Bone::Hips.index();
            rotations[hips] = (undo * rotations[hips]).normalize();
            Pose {
                root: undo * (pose.root - track.positions[i]),
                rotations,
            }
        })
        .collect();
    let mut out = Clip {
        fps: clip.fps,
        poses,
    };
    out.make_continuous();
    out
}

/// The character's own root bone: the topmost joint of its skin above the
/// node that carries its hips and legs, if there is one (Mixamo's rigs
/// have none; a rig with a `Root` or `MASTER` bone does).
pub fn character_root(rig: &Rig, humanoid: &Humanoid) -> Option<usize> {
    let mut root = None;
    let mut at = rig.nodes[humanoid.mover].parent;
    while let Some(node) = at {
        if rig.joints.binary_search(&node).is_ok() {
            root = Some(node);
        }
        at = rig.nodes[node].parent;
    }
    root
}

/// A character's clip, retargeted from `ours` (whose travel is `track`),
/// with the travel taken off the node that carries its hips: onto its
/// `root` bone (see [`character_root`]) when given, else nowhere. Each
/// frame's body is moved as one, as [`without`] moves ours.
pub fn without_on(
    clip: &NodeClip,
    track: &Track,
    armature: &Armature,
    rig: &Rig,
    humanoid: &Humanoid,
    root: Option<usize>,
) -> NodeClip {
    let mover = humanoid.mover;
    // The body's move per frame in the character's world: ours, seen
    // through the retargeting's map from our world to theirs (their axes,
    // scaled by the leg ratio about their hips' rest point).
    let axes = Quat::from_mat3(&humanoid.axes).normalize();
    let centre = rig.position(mover);
    let hips_rest = armature.rest_globals()[Bone::Hips.index()].position;
    let moves: Vec<Mat4> = (0..clip.frames)
        .map(|i| {
            let undo = track.rotation(i).inverse();
            let turn = axes * undo * axes.inverse();
            let shift =
                axes * ((undo * (hips_rest - track.positions[i]) - hips_rest) * clip.leg_ratio);
            Mat4::from_rotation_translation(turn, centre - turn * centre + shift)
        })
        .collect();
    let parent_world = |node: usize| {
        rig.nodes[node]
            .parent
            .map_or(Mat4::IDENTITY, |p| rig.world[p])
    };
    let mut out = clip.clone();
    // The mover, and the detached nodes that hang outside it (an IK rig's
    // feet): moved with the body, and by as much again against a root
    // bone above them that now carries the travel. A detached node outside
    // the root keeps its keys: the root's move does not reach it.
    let mut moved = vec![mover];
    for bone in &humanoid.detached {
        let Some(node) = humanoid.bones[bone.index()] else {
            continue;
        };
        let outside = !rig.is_ancestor(mover, node);
        let beside_root = root.is_some_and(|r| !rig.is_ancestor(r, node));
        if outside && !beside_root && !moved.contains(&node) {
            moved.push(node);
        }
    }
    for node in moved {
        let parent = parent_world(node);
        let local: Vec<Mat4> = moves
            .iter()
            .map(|m| parent.inverse() * *m * parent)
            .collect();
        transform_keys(&mut out, rig, node, |i, key| local[i] * key);
    }
    if let Some(r) = root {
        let parent = parent_world(r);
        let rest = rig.world[r];
        transform_keys(&mut out, rig, r, |i, _| {
            parent.inverse() * moves[i].inverse() * rest
        });
    }
    out
}

/// Sets `node`'s keys in `clip` to `f(frame, its local matrix)` (from its
/// keys, or its rest where it has none), adding the channels it lacks.
fn transform_keys(clip: &mut NodeClip, rig: &Rig, node: usize, f: impl Fn(usize, Mat4) -> Mat4) {
    let rest = rig.nodes[node].rest;
    let frames = clip.frames;
    let rotations = match clip.rotations.iter().position(|(n, _)| *n == node) {
        Some(k) => k,
        None => {
            clip.rotations.push((node, vec![rest.rotation; frames]));
            clip.rotations.len() - 1
        }
    };
    let translations = match clip.translations.iter().position(|(n, _)| *n == node) {
        Some(k) => k,
        None => {
            clip.translations
                .push((node, vec![rest.translation; frames]));
            clip.translations.len() - 1
        }
    };
    for i in 0..frames {
        let key = Mat4::from_scale_rotation_translation(
            rest.scale,
            clip.rotations[rotations].1[i],
            clip.translations[translations].1[i],
        );
        let (_, rotation, translation) = f(i, key).to_scale_rotation_translation();
        clip.rotations[rotations].1[i] = rotation;
        clip.translations[translations].1[i] = translation;
    }
    crate::skeleton::short_way(&mut clip.rotations[rotations].1);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn travels_go_by_their_names() {
        assert_eq!("in-place".parse::<Travel>().unwrap(), Travel::InPlace);
        assert_eq!("Root".parse::<Travel>().unwrap(), Travel::Root);
        assert_eq!(Travel::names(), ["hips", "root", "in-place"]);
    }

    #[test]
    fn a_straight_walk_is_all_travel_and_a_sway_stays() {
        // 4 s walking along +X at 0.5 m/s, swaying 3 cm sideways each second.
        let frames: Vec<f32> = (0..=100).map(|k| k as f32 / 25.0).collect();
        let values: Vec<Vec3> = frames
            .iter()
            .map(|&t| Vec3::new(0.5 * t, 0.0, 0.03 * (std::f32::consts::TAU * t).sin()))
            .collect();
        let smoothed = smooth(&values, 25, false);
        // Within the walk (away from its ends) the path is the line.
        for k in 30..70 {
            assert!((smoothed[k].x - values[k].x).abs() < 1e-3, "{k}");
            assert!(smoothed[k].z.abs() < 2e-3, "{k}: {}", smoothed[k].z);
        }
        // Round a loop that closes, the average is round the ring.
        let ring: Vec<f32> = (0..=50)
            .map(|k| (k as f32 / 50.0 * std::f32::consts::TAU).sin())
            .collect();
        let s = smooth(&ring, 5, true);
        assert!((s[0] - s[50]).abs() < 1e-6);
        assert!(s[0].abs() < 1e-5);
    }
}
