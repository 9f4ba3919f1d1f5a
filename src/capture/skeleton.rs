//! Forward kinematics of a BVH: every joint's world position and rotation
//! per frame, and the world position of every joint's tail.
//!
//! A joint's local transform is its OFFSET, with any position channels
//! taking the place of the OFFSET's components (the convention of the
//! exporters that write position channels on every joint, Blender's among
//! them, and of roots written with `OFFSET 0 0 0`), then its rotation
//! channels multiplied in the order they are listed: `Zrotation Xrotation
//! Yrotation` is R = Rz·Rx·Ry. In the rest pose (all channels zero) every
//! joint's world rotation is the identity.

use glam::{DQuat, DVec3};

use super::bvh::{Bvh, Channel};

/// One joint's world transform in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct World {
    /// The joint's head.
    pub position: DVec3,
    /// The joint's rotation away from the rest pose.
    pub rotation: DQuat,
}

/// World transforms of every joint for one row of channel values (or the
/// rest pose for `None`).
pub fn pose(bvh: &Bvh, row: Option<&[f64]>) -> Vec<World> {
    let mut out: Vec<World> = Vec::with_capacity(bvh.joints.len());
    for joint in &bvh.joints {
        let mut translation = joint.offset;
        let mut rotation = DQuat::IDENTITY;
        if let Some(row) = row {
            for (k, &c) in joint.channels.iter().enumerate() {
                let v = row[joint.first_channel + k];
                if c.is_position() {
                    translation[c.axis()] = v;
                } else {
                    let angle = v.to_radians();
                    rotation *= match c {
                        Channel::Xrotation => DQuat::from_rotation_x(angle),
                        Channel::Yrotation => DQuat::from_rotation_y(angle),
                        _ => DQuat::from_rotation_z(angle),
                    };
                }
            }
        }
        let world = match joint.parent {
            // Parents come first in the file, so `out[p]` is there.
            Some(p) => World {
                position: out[p].position + out[p].rotation * translation,
                rotation: (out[p].rotation * rotation).normalize(),
            },
            None => World {
                position: translation,
                rotation: rotation.normalize(),
            },
        };
        out.push(world);
    }
    out
}

/// Where a bone ends, as the file gives it.
#[derive(Debug, Clone, PartialEq)]
pub enum Tail {
    /// At the joint's End Site (this offset from its head).
    EndSite(DVec3),
    /// At the head of this child joint.
    Child(usize),
    /// At the mean of these children's heads.
    Children(Vec<usize>),
}

impl Tail {
    /// The tail's world position given the frame's world transforms.
    pub fn position(&self, joint: usize, world: &[World]) -> DVec3 {
        match self {
            Tail::EndSite(o) => world[joint].position + world[joint].rotation * *o,
            Tail::Child(c) => world[*c].position,
            Tail::Children(cs) => {
                cs.iter().map(|&c| world[c].position).sum::<DVec3>() / cs.len().max(1) as f64
            }
        }
    }
}

/// The tail of a joint: its End Site; else its only child; else the child
/// whose name says it is the middle finger or the finger base (a hand with
/// fingers ends at its middle knuckle); else the mean of its children.
/// `None` for a joint with neither.
pub fn tail(bvh: &Bvh, joint: usize) -> Option<Tail> {
    if let Some(o) = bvh.joints[joint].end_site {
        return Some(Tail::EndSite(o));
    }
    let children: Vec<usize> = bvh.children(joint).collect();
    match children.as_slice() {
        [] => None,
        [only] => Some(Tail::Child(*only)),
        _ => {
            let preferred = children.iter().copied().find(|&c| {
                let n = bvh.joints[c].name.to_ascii_lowercase();
                n.contains("middle") || n.contains("fingerbase")
            });
            Some(match preferred {
                Some(c) => Tail::Child(c),
                None => Tail::Children(children),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn channels_turn_in_the_listed_order() {
        let text = "HIERARCHY\nROOT a\n{\nOFFSET 1 2 3\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\nJOINT b\n{\nOFFSET 0 10 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 5 0\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 90 0 0 0 90 0\n";
        let bvh = crate::capture::bvh::parse(Path::new("t.bvh"), text).unwrap();
        let rest = pose(&bvh, None);
        assert!((rest[1].position - DVec3::new(1.0, 12.0, 3.0)).length() < 1e-9);
        let w = pose(&bvh, Some(bvh.row(0)));
        // The root's position channels replace its OFFSET; Z by 90° takes
        // the child's +Y offset to -X.
        assert!((w[1].position - DVec3::new(-10.0, 0.0, 0.0)).length() < 1e-9);
        // Then the child's X by 90° turns its End Site (+Y) towards +Z, and
        // the root's Z turn leaves +Z alone.
        let end = tail(&bvh, 1).unwrap().position(1, &w);
        assert!((end - DVec3::new(-10.0, 0.0, 5.0)).length() < 1e-9, "{end}");
    }
}
