//! BVH writer: HIERARCHY with OFFSETs in centimetres (the rest pose with
//! every joint's axes aligned with the world's), End Sites on the leaves, a
//! ROOT with 6 channels and joints with `Zrotation Xrotation Yrotation`, then
//! one MOTION line per frame in degrees. Every `{` and `}` is on its own line
//! and the Frame Time has at least 8 significant digits.

use std::fmt::Write as _;

use glam::{EulerRot, Quat, Vec3};

use crate::retarget::Armature;
use crate::skeleton::{BONE_COUNT, Bone, Clip};

use super::{ExportError, check};

/// Centimetres per metre.
const CM: f32 = 100.0;

/// The bones in the order BVH lists them (depth first from the root).
pub fn joint_order() -> Vec<Bone> {
    fn visit(b: Bone, out: &mut Vec<Bone>) {
        out.push(b);
        for c in b.children() {
            visit(c, out);
        }
    }
    let mut out = Vec::with_capacity(BONE_COUNT);
    visit(Bone::Hips, &mut out);
    out
}

/// The BVH text of a clip.
pub fn to_string(armature: &Armature, clip: &Clip) -> Result<String, ExportError> {
    check(clip)?;
    let rest = armature.rest_globals();
    let mut s = String::from("HIERARCHY\n");
    hierarchy(&mut s, armature, &rest, Bone::Hips, 0);
    let _ = writeln!(s, "MOTION\nFrames: {}", clip.poses.len());
    let _ = writeln!(s, "Frame Time: {:.10}", 1.0 / clip.fps as f64);
    let order = joint_order();
    let mut previous: Option<Vec<Vec3>> = None;
    for pose in &clip.poses {
        let world = armature.globals(pose.root, &pose.rotations);
        // Rotation of each bone's frame away from its rest orientation, in
        // the world: BVH rest axes are the world's.
        let delta: Vec<Quat> = (0..BONE_COUNT)
            .map(|i| world[i].rotation * rest[i].rotation.inverse())
            .collect();
        let angles: Vec<Vec3> = order
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let local = match b.parent() {
                    Some(p) => delta[p.index()].inverse() * delta[b.index()],
                    None => delta[b.index()],
                };
                let near = previous.as_ref().map(|p| p[k]);
                euler_zxy(local.normalize(), near)
            })
            .collect();
        let p = pose.root * CM;
        let _ = write!(s, "{:.6} {:.6} {:.6}", p.x, p.y, p.z);
        for a in &angles {
            let _ = write!(s, " {:.6} {:.6} {:.6}", a.x, a.y, a.z);
        }
        s.push('\n');
        previous = Some(angles);
    }
    Ok(s)
}

fn hierarchy(
    s: &mut String,
    armature: &Armature,
    rest: &[crate::retarget::armature::Transform],
    bone: Bone,
    depth: usize,
) {
    let tab = "\t".repeat(depth);
    let offset = match bone.parent() {
        // The root's rest position comes with its position channels.
        None => Vec3::ZERO,
        Some(p) => (rest[bone.index()].position - rest[p.index()].position) * CM,
    };
    let kind = if depth == 0 { "ROOT" } else { "JOINT" };
    let _ = writeln!(s, "{tab}{kind} {}\n{tab}{{", bone.name());
    let _ = writeln!(
        s,
        "{tab}\tOFFSET {:.6} {:.6} {:.6}",
        offset.x, offset.y, offset.z
    );
    if depth == 0 {
        let _ = writeln!(
            s,
            "{tab}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        );
    } else {
        let _ = writeln!(s, "{tab}\tCHANNELS 3 Zrotation Xrotation Yrotation");
    }
    if bone.is_leaf() {
        let g = rest[bone.index()];
        let end = g.rotation * armature.tail(bone) * CM;
        let _ = writeln!(
            s,
            "{tab}\tEnd Site\n{tab}\t{{\n{tab}\t\tOFFSET {:.6} {:.6} {:.6}\n{tab}\t}}",
            end.x, end.y, end.z
        );
    }
    for c in bone.children() {
        hierarchy(s, armature, rest, c, depth + 1);
    }
    let _ = writeln!(s, "{tab}}}");
}

/// Z, X, Y angles in degrees with R = Rz * Rx * Ry; of the two solutions and
/// their turns by 360 degrees, the one closest to `near`.
fn euler_zxy(q: Quat, near: Option<Vec3>) -> Vec3 {
    let (z, x, y) = q.to_euler(EulerRot::ZXY);
    let a = Vec3::new(z, x, y).map(f32::to_degrees);
    let Some(near) = near else { return a };
    let b = Vec3::new(a.x + 180.0, 180.0 - a.y, a.z + 180.0);
    let wrap = |v: Vec3| v - ((v - near) / 360.0).round() * 360.0;
    let (a, b) = (wrap(a), wrap(b));
    if a.distance_squared(near) <= b.distance_squared(near) {
        a
    } else {
        b
    }
}
