//! A VRM Animation (`.vrma`) read back as a dance of our armature, so that
//! it can be put on a character as a dance of ours is
//! ([`super::onto::retarget`], `dance2gltf retarget`).
//!
//! The file's humanoid table says which node plays each of our 22 bones.
//! Its rest pose is taken to be the T-pose facing +Z that VRM Animation
//! prescribes: each node's frame is turned to our bone's rest frame
//! ([`super::armature::rest_frame`]) once, at rest, and every key after
//! through the same turn, so a file whose nodes have other local axes
//! still gives our bones' rotations. The foot contacts come from the foot
//! nodes' extras where the file has them (ours do,
//! [`crate::export::gltf::contact_extras`]), so that the feet are held on
//! the character as `--character` holds them.
//!
//! VRM makes some bones optional (`chest`, `upperChest`, `neck`, the
//! shoulders, the toes): where a file has none, our bone turns with the
//! nearest one above it that the file has, as if it were at rest under it,
//! and stands where it would on a body ([`derived`]). What the file has and
//! our armature does not (fingers, eyes, expressions, `lookAt`) is left
//! out, and [`Played::left_out`] says what.

use glam::{Mat4, Quat, Vec3};
use serde_json::Value;

use super::Armature;
use super::armature::rest_frame;
use super::contact::{Contact, Contacts};
use super::onto::Follow;
use crate::character::rig::rotation_of;
use crate::character::vrm::Version;
use crate::character::{Character, accessor};
use crate::skeleton::{BONE_COUNT, Bone, Clip, FootPart, Pose, Side};

/// The highest key rate read back: a file's keys past it are refused (its
/// key times are its own, and each frame read costs memory).
pub const MAX_FPS: f32 = 1000.0;

/// A VRM Animation's dance on our armature.
#[derive(Debug, Clone)]
pub struct Played {
    /// Our armature in the file's rest pose.
    pub armature: Armature,
    /// The dance, one pose per key time of the file.
    pub clip: Clip,
    /// The heels' and toes' contacts the file's foot nodes carry.
    pub contacts: Option<Contacts>,
    /// The animation's name.
    pub name: Option<String>,
    /// What the file animates that the dance leaves out, for a note:
    /// "12 finger bones", "expressions (happy)", "lookAt".
    pub left_out: Vec<String>,
    /// Our bones the file's table has no node for, derived from the ones
    /// it has.
    pub derived: Vec<Bone>,
}

impl Played {
    /// How its bones are carried onto a character: a dance of ours (its
    /// feet carry our contacts) points them where ours point, so that it
    /// dances on a character as its song did; another tool's turns them as
    /// VRM players do ([`Follow::Turns`]).
    pub fn follow(&self) -> Follow {
        match self.contacts {
            Some(_) => Follow::Directions,
            None => Follow::Turns,
        }
    }
}

/// The bones VRM's humanoid makes optional, which a file may leave out.
pub const OPTIONAL: [Bone; 7] = [
    Bone::Spine1,
    Bone::Spine2,
    Bone::Neck,
    Bone::LeftShoulder,
    Bone::RightShoulder,
    Bone::LeftToeBase,
    Bone::RightToeBase,
];

/// Why a file cannot be read back as a dance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlayedError {
    /// No `VRMC_vrm_animation` humanoid table.
    #[error("not a VRM Animation (no VRMC_vrm_animation humanoid table)")]
    NotVrma,
    /// A bone VRM requires that the table does not name.
    #[error("its humanoid table names no node for {0}, which VRM requires")]
    Missing(&'static str),
    /// No animation, or one that cannot be read.
    #[error("{0}")]
    Animation(String),
}

/// One channel's keys: the node, its times and values (4 components for a
/// rotation, 3 for a translation), and whether it steps.
struct Channel {
    node: usize,
    rotation: bool,
    times: Vec<f32>,
    values: Vec<f32>,
    step: bool,
}

/// Reads the dance of a `.vrma` character (one [`crate::character::load`]
/// read, which checked the file's container, accessors and table).
pub fn read(c: &Character) -> Result<Played, PlayedError> {
    let table = c
        .vrm
        .as_ref()
        .filter(|t| t.version == Version::Animation)
        .ok_or(PlayedError::NotVrma)?;
    // Per bone, the node whose turns it takes: its own, or for an optional
    // bone the file leaves out, its parent's (the bones run parents first).
    let mut nodes = [0; BONE_COUNT];
    let mut derived = Vec::new();
    for bone in Bone::ALL {
        nodes[bone.index()] = match (table.bones[bone.index()], bone.parent()) {
            (Some(n), _) => n,
            (None, Some(p)) if OPTIONAL.contains(&bone) => {
                derived.push(bone);
                nodes[p.index()]
            }
            _ => return Err(PlayedError::Missing(bone.name())),
        };
    }
    let json = &c.document.json;
    let anim = json["animations"]
        .as_array()
        .and_then(|a| a.first())
        .ok_or_else(|| PlayedError::Animation("no animation".into()))?;
    let channels = channels(c, anim)?;
    let (start, fps, frames) = grid(&channels)?;

    // Each bone's turn from its node's frame to ours, at rest.
    let rig = &c.rig;
    let turn: [Quat; BONE_COUNT] = std::array::from_fn(|i| {
        let ours = Quat::from_mat3(&rest_frame(Bone::ALL[i]));
        (rig.rotation(nodes[i]).inverse() * ours).normalize()
    });
    let armature = armature_of(c, &nodes, &derived);

    let n = rig.nodes.len();
    let mut poses = Vec::with_capacity(frames);
    for k in 0..frames {
        let t = start + k as f32 / fps;
        let mut rotation: Vec<Quat> = rig.nodes.iter().map(|n| n.rest.rotation).collect();
        let mut translation: Vec<Vec3> = rig.nodes.iter().map(|n| n.rest.translation).collect();
        for ch in &channels {
            if ch.rotation {
                rotation[ch.node] = sample_rotation(ch, t);
            } else {
                translation[ch.node] = sample_translation(ch, t);
            }
        }
        let mut world = vec![Mat4::IDENTITY; n];
        for &i in &rig.order {
            let node = &rig.nodes[i];
            let local =
                Mat4::from_scale_rotation_translation(node.rest.scale, rotation[i], translation[i]);
            world[i] = node.parent.map_or(local, |p| world[p] * local);
        }
        let global: [Quat; BONE_COUNT] =
            std::array::from_fn(|i| (rotation_of(&world[nodes[i]]) * turn[i]).normalize());
        let rotations = std::array::from_fn(|i| match Bone::ALL[i].parent() {
            Some(p) => (global[p.index()].inverse() * global[i]).normalize(),
            None => global[i],
        });
        poses.push(Pose {
            root: world[nodes[Bone::Hips.index()]].w_axis.truncate(),
            rotations,
        });
    }
    let contacts = contacts(json, &nodes, frames);
    Ok(Played {
        armature,
        clip: Clip { fps, poses },
        contacts,
        name: anim["name"].as_str().map(str::to_string),
        left_out: left_out(json, &nodes),
        derived,
    })
}

/// Whether a VRM humanoid bone name is a finger's.
fn is_finger(name: &str) -> bool {
    ["Thumb", "Index", "Middle", "Ring", "Little"]
        .iter()
        .any(|f| name.contains(f))
}

/// What the file animates that our armature has no bone for.
fn left_out(json: &Value, nodes: &[usize; BONE_COUNT]) -> Vec<String> {
    let extension = &json["extensions"][crate::character::vrm::ANIMATION_EXTENSION];
    let others: Vec<&str> = extension["humanoid"]["humanBones"]
        .as_object()
        .into_iter()
        .flatten()
        .filter(|(_, v)| {
            v["node"]
                .as_u64()
                .is_some_and(|n| !nodes.contains(&(n as usize)))
        })
        .map(|(k, _)| k.as_str())
        .collect();
    let mut out = Vec::new();
    let fingers = others.iter().filter(|n| is_finger(n)).count();
    if fingers > 0 {
        out.push(format!("{fingers} finger bones"));
    }
    let rest: Vec<&str> = others.iter().copied().filter(|n| !is_finger(n)).collect();
    if !rest.is_empty() {
        out.push(rest.join(", "));
    }
    let expressions: Vec<String> = ["preset", "custom"]
        .iter()
        .flat_map(|kind| {
            extension["expressions"][kind]
                .as_object()
                .into_iter()
                .flatten()
                .map(|(k, _)| k.clone())
        })
        .collect();
    if !expressions.is_empty() {
        out.push(format!("expressions ({})", expressions.join(", ")));
    }
    if extension.get("lookAt").is_some() {
        out.push("lookAt".into());
    }
    out
}

/// Where an optional bone the file leaves out stands at rest, from where
/// the bones it has stand (a VRM Animation's rest faces +Z): a spine bone
/// evenly between the nearest the file has below and above it, a shoulder
/// half way from the neck to the upper arm at the arm's height, a toe ahead
/// of the ankle and below it, a third of the shin's length each way (not
/// under the floor).
fn derived(bone: Bone, at: &dyn Fn(Bone) -> Vec3, has: &dyn Fn(Bone) -> bool) -> Vec3 {
    use Bone::*;
    const CHAIN: [Bone; 6] = [Hips, Spine, Spine1, Spine2, Neck, Head];
    if let Some(k) = CHAIN.iter().position(|&b| b == bone) {
        let below = (0..k).rev().find(|&i| has(CHAIN[i])).unwrap_or(0);
        let above = (k + 1..CHAIN.len())
            .find(|&i| has(CHAIN[i]))
            .unwrap_or(CHAIN.len() - 1);
        let f = (k - below) as f32 / (above - below).max(1) as f32;
        return at(CHAIN[below]).lerp(at(CHAIN[above]), f);
    }
    let side = match bone {
        LeftShoulder | LeftToeBase => Side::Left,
        _ => Side::Right,
    };
    match bone {
        LeftShoulder | RightShoulder => {
            let arm = at(side.arm()[0]);
            let mid = at(Neck).lerp(arm, 0.5);
            Vec3::new(mid.x, arm.y, mid.z)
        }
        _ => {
            let [_, shin, foot, _] = side.leg();
            let ankle = at(foot);
            let reach = at(shin).distance(ankle) / 3.0;
            Vec3::new(ankle.x, 0.0f32.max(ankle.y - reach), ankle.z + reach)
        }
    }
}

/// Our armature in the file's rest pose: the bones' heads where the nodes
/// are, their frames ours.
fn armature_of(c: &Character, nodes: &[usize; BONE_COUNT], missing: &[Bone]) -> Armature {
    let rig = &c.rig;
    let has = |b: Bone| !missing.contains(&b);
    // The bones the file has, then the others from them (a spine bone
    // from the file's alone, a shoulder from the neck before it).
    let mut positions = [Vec3::ZERO; BONE_COUNT];
    for b in Bone::ALL.into_iter().filter(|&b| has(b)) {
        positions[b.index()] = rig.position(nodes[b.index()]);
    }
    for b in Bone::ALL.into_iter().filter(|&b| !has(b)) {
        let known = positions;
        positions[b.index()] = derived(b, &|o| known[o.index()], &has);
    }
    let at = |b: Bone| positions[b.index()];
    let frame = |b: Bone| Quat::from_mat3(&rest_frame(b));
    let mut offsets = [Vec3::ZERO; BONE_COUNT];
    let mut rest_local = [Quat::IDENTITY; BONE_COUNT];
    for b in Bone::ALL {
        match b.parent() {
            Some(p) => {
                offsets[b.index()] = frame(p).inverse() * (at(b) - at(p));
                rest_local[b.index()] = (frame(p).inverse() * frame(b)).normalize();
            }
            None => {
                offsets[b.index()] = at(b);
                rest_local[b.index()] = frame(b);
            }
        }
    }
    // A bone reaches its first child; a leaf, its node's farthest child,
    // or half its parent's length.
    let mut lengths = [0.0; BONE_COUNT];
    for b in Bone::ALL {
        lengths[b.index()] = match b.children().next() {
            Some(child) => offsets[child.index()].length(),
            None => rig.children[nodes[b.index()]]
                .iter()
                .map(|&k| rig.position(k).distance(at(b)))
                .fold(0.0, f32::max),
        };
    }
    for b in Bone::ALL {
        if lengths[b.index()] <= 0.0 {
            lengths[b.index()] = b.parent().map_or(0.1, |p| lengths[p.index()] * 0.5);
        }
    }
    Armature {
        offsets,
        rest_local,
        lengths,
        // A VRM Animation carries no joint markers: each joint at the head
        // of the bone it belongs to.
        markers: std::array::from_fn(|j| (marker_bone(j), Vec3::ZERO)),
        foot_pitch: [Quat::IDENTITY; 2],
        hand_turn: [Quat::IDENTITY; 2],
        scale: 1.0,
    }
}

/// The bone whose head stands for body joint `j` where no markers are
/// known.
fn marker_bone(j: usize) -> Bone {
    use crate::skeleton::joint::*;
    match j {
        HEAD_LEFT | HEAD_RIGHT => Bone::Head,
        WAIST => Bone::Spine,
        SHOULDER_LEFT => Bone::LeftArm,
        ELBOW_LEFT => Bone::LeftForeArm,
        WRIST_LEFT | HAND_LEFT => Bone::LeftHand,
        WAIST_LEFT => Bone::LeftUpLeg,
        KNEE_LEFT => Bone::LeftLeg,
        ANKLE_LEFT | HEEL_LEFT => Bone::LeftFoot,
        TOE_LEFT => Bone::LeftToeBase,
        SHOULDER_RIGHT => Bone::RightArm,
        ELBOW_RIGHT => Bone::RightForeArm,
        WRIST_RIGHT | HAND_RIGHT => Bone::RightHand,
        WAIST_RIGHT => Bone::RightUpLeg,
        KNEE_RIGHT => Bone::RightLeg,
        ANKLE_RIGHT | HEEL_RIGHT => Bone::RightFoot,
        _ => Bone::RightToeBase,
    }
}

/// The animation's rotation and translation channels, read and checked
/// (times rising, as many values as times).
fn channels(c: &Character, anim: &Value) -> Result<Vec<Channel>, PlayedError> {
    let bad = |what: String| PlayedError::Animation(format!("animation 0: {what}"));
    let samplers = anim["samplers"].as_array().map_or(&[][..], Vec::as_slice);
    let mut out = Vec::new();
    for (i, ch) in anim["channels"]
        .as_array()
        .map_or(&[][..], Vec::as_slice)
        .iter()
        .enumerate()
    {
        let rotation = match ch["target"]["path"].as_str() {
            Some("rotation") => true,
            Some("translation") => false,
            _ => continue,
        };
        let node = ch["target"]["node"]
            .as_u64()
            .map(|n| n as usize)
            .filter(|&n| n < c.rig.nodes.len())
            .ok_or_else(|| bad(format!("channel {i} has no node of the file")))?;
        let sampler = ch["sampler"]
            .as_u64()
            .and_then(|s| samplers.get(s as usize))
            .ok_or_else(|| bad(format!("channel {i} has no sampler")))?;
        let accessor_of = |key: &str| {
            sampler[key]
                .as_u64()
                .map(|a| a as usize)
                .ok_or_else(|| bad(format!("channel {i}'s sampler has no {key}")))
        };
        let read = |a: usize, components: usize| {
            accessor::read(&c.document, a, components)
                .map_err(|e| bad(e.to_string()))?
                .ok_or_else(|| bad(format!("accessor {a} holds no data")))
        };
        let times = read(accessor_of("input")?, 1)?;
        let components = if rotation { 4 } else { 3 };
        let mut values = read(accessor_of("output")?, components)?;
        let interpolation = sampler["interpolation"].as_str().unwrap_or("LINEAR");
        if interpolation == "CUBICSPLINE" {
            // In-tangent, value, out-tangent per key: the values.
            values = values
                .chunks_exact(3 * components)
                .flat_map(|k| k[components..2 * components].to_vec())
                .collect();
        }
        if times.is_empty()
            || values.len() != times.len() * components
            || times.iter().any(|t| !t.is_finite())
            || times.windows(2).any(|w| w[1] < w[0])
            || values.iter().any(|v| !v.is_finite())
        {
            return Err(bad(format!(
                "channel {i}: its times do not rise, or its values are not one a time"
            )));
        }
        out.push(Channel {
            node,
            rotation,
            times,
            values,
            step: interpolation == "STEP",
        });
    }
    if out.is_empty() {
        return Err(bad("no rotation or translation channel".into()));
    }
    Ok(out)
}

/// The frames the dance is read at: the first key time, the rate of the
/// channel with the most keys (rounded to a whole rate within 0.1 %), and
/// enough frames to reach the last key.
fn grid(channels: &[Channel]) -> Result<(f32, f32, usize), PlayedError> {
    let start = channels
        .iter()
        .map(|c| c.times[0])
        .fold(f32::INFINITY, f32::min);
    let end = channels
        .iter()
        .map(|c| c.times[c.times.len() - 1])
        .fold(f32::NEG_INFINITY, f32::max);
    let keys = channels.iter().map(|c| c.times.len()).max().unwrap_or(1);
    if keys < 2 || end <= start {
        return Ok((start, 25.0, 1));
    }
    let mut fps = (keys - 1) as f32 / (end - start);
    if (fps - fps.round()).abs() <= 1e-3 * fps {
        fps = fps.round();
    }
    if !(fps.is_finite() && fps > 0.0 && fps <= MAX_FPS) {
        return Err(PlayedError::Animation(format!(
            "{keys} keys over {:.3} s: more than {MAX_FPS} a second",
            end - start
        )));
    }
    let frames = ((end - start) * fps).round() as usize + 1;
    Ok((start, fps, frames))
}

/// The key interval `t` falls in: the key at or before it, the next key and
/// how far between them (0 before the first key and after the last).
fn between(times: &[f32], t: f32) -> (usize, usize, f32) {
    let after = times.partition_point(|&x| x <= t);
    if after == 0 {
        return (0, 0, 0.0);
    }
    let k = after - 1;
    if after == times.len() {
        return (k, k, 0.0);
    }
    let span = times[after] - times[k];
    let f = if span > 0.0 {
        (t - times[k]) / span
    } else {
        0.0
    };
    (k, after, f.clamp(0.0, 1.0))
}

/// A channel's value at `t`: the key at or before it for a stepping
/// channel, else the two keys around it mixed by `mix`.
fn sample<T>(ch: &Channel, t: f32, key: impl Fn(usize) -> T, mix: impl Fn(T, T, f32) -> T) -> T {
    let (a, b, f) = between(&ch.times, t);
    if ch.step || a == b {
        key(a)
    } else {
        mix(key(a), key(b), f)
    }
}

fn sample_rotation(ch: &Channel, t: f32) -> Quat {
    let key = |k: usize| Quat::from_slice(&ch.values[4 * k..4 * k + 4]).normalize();
    sample(ch, t, key, |a, b, f| a.slerp(b, f).normalize())
}

fn sample_translation(ch: &Channel, t: f32) -> Vec3 {
    let key = |k: usize| Vec3::from_slice(&ch.values[3 * k..3 * k + 3]);
    sample(ch, t, key, Vec3::lerp)
}

/// The contacts in the foot nodes' extras (`{"contacts": {"heel": [[first,
/// last], ...], "toe": ...}}`), kept where they lie within the frames and
/// in order; `None` where no foot has any.
fn contacts(json: &Value, nodes: &[usize; BONE_COUNT], frames: usize) -> Option<Contacts> {
    let mut out = Contacts::default();
    let mut any = false;
    for side in Side::BOTH {
        let foot = nodes[side.leg()[2].index()];
        let extras = &json["nodes"][foot]["extras"]["contacts"];
        for part in FootPart::BOTH {
            let key = match part {
                FootPart::Heel => "heel",
                FootPart::Toe => "toe",
            };
            let mut last_end = 0;
            for range in extras[key].as_array().map_or(&[][..], Vec::as_slice) {
                let (Some(first), Some(last)) = (range[0].as_u64(), range[1].as_u64()) else {
                    continue;
                };
                let (first, last) = (first as usize, last as usize);
                if first < last_end || last < first || last >= frames {
                    continue;
                }
                out.feet[side.index()][part.index()].push(Contact {
                    frames: first..last + 1,
                    place: Vec3::ZERO,
                });
                last_end = last + 1;
                any = true;
            }
        }
    }
    any.then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel(times: &[f32]) -> Channel {
        Channel {
            node: 0,
            rotation: false,
            times: times.to_vec(),
            values: times.iter().flat_map(|&t| [t, 0.0, 0.0]).collect(),
            step: false,
        }
    }

    #[test]
    fn keys_are_read_between_their_times_and_held_outside_them() {
        let ch = channel(&[0.0, 1.0, 3.0]);
        assert_eq!(sample_translation(&ch, 2.0).x, 2.0);
        assert_eq!(sample_translation(&ch, -1.0).x, 0.0);
        assert_eq!(sample_translation(&ch, 9.0).x, 3.0);
        let step = Channel {
            step: true,
            ..channel(&[0.0, 1.0, 3.0])
        };
        assert_eq!(sample_translation(&step, 2.5).x, 1.0);
    }

    #[test]
    fn the_frames_are_the_densest_channels_at_a_whole_rate() {
        // 101 keys over 4 s written as f32 times: 25 frames a second.
        let times: Vec<f32> = (0..101).map(|k| k as f32 / 25.0).collect();
        let (start, fps, frames) = grid(&[channel(&times), channel(&[0.0, 4.0])]).unwrap();
        assert_eq!((start, fps, frames), (0.0, 25.0, 101));
        // One key: one frame; keys packed past the highest rate: refused.
        assert_eq!(grid(&[channel(&[2.0])]).unwrap(), (2.0, 25.0, 1));
        let dense: Vec<f32> = (0..100).map(|k| k as f32 * 1e-6).collect();
        assert!(grid(&[channel(&dense)]).is_err());
    }
}
