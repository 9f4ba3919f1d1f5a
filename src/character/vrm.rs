//! The VRM humanoid tables: VRM 0.x's extension `VRM` (`humanoid.humanBones`,
//! a list of `{bone, node}`) and VRM 1.0's `VRMC_vrm` (`humanoid.humanBones`,
//! an object of `{node}` keyed by bone). Both use the same bone names
//! ([`crate::skeleton::names::vrm`]).

use serde_json::Value;

use super::error::CharacterErrorKind as Kind;
use crate::skeleton::{BONE_COUNT, Bone, names};

/// The extension of a VRM Animation (`.vrma`).
pub const ANIMATION_EXTENSION: &str = "VRMC_vrm_animation";

/// Which VRM a file is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// VRM 0.x (extension `VRM`): the avatar faces -Z.
    V0,
    /// VRM 1.0 (extension `VRMC_vrm`): the avatar faces +Z.
    V1,
    /// VRM Animation 1.0 (extension `VRMC_vrm_animation`, a `.vrma`): an
    /// animated humanoid skeleton in a T-pose facing +Z.
    Animation,
}

impl Version {
    /// The version's name as reports show it.
    pub fn name(self) -> &'static str {
        match self {
            Version::V0 => "VRM 0.x",
            Version::V1 => "VRM 1.0",
            Version::Animation => "VRM Animation 1.0",
        }
    }

    /// Whether the file is a VRM avatar (written back as `.vrm`).
    pub fn is_avatar(self) -> bool {
        self != Version::Animation
    }
}

/// A VRM file's humanoid table, for our bones.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The VRM version.
    pub version: Version,
    /// Per bone of ours, the node the table gives it.
    pub bones: [Option<usize>; BONE_COUNT],
}

/// Our bone for a VRM humanoid bone name (`chest` is our Spine1,
/// `upperChest` our Spine2); `None` for the bones we do not animate
/// (fingers, eyes, jaw).
pub fn bone_of(name: &str) -> Option<Bone> {
    Bone::ALL.into_iter().find(|&b| names::vrm(b) == name)
}

/// The humanoid table of a glTF document, if it is a VRM; `nodes` is how
/// many nodes the document has.
pub fn table(json: &Value, nodes: usize) -> Result<Option<Table>, Kind> {
    let extensions = &json["extensions"];
    let mut bones = [None; BONE_COUNT];
    let mut set = |name: &str, node: &Value| -> Result<(), Kind> {
        let node = node
            .as_u64()
            .ok_or_else(|| Kind::Vrm(format!("{name} has no node index (found {node})")))?;
        if node >= nodes as u64 {
            return Err(Kind::Vrm(format!(
                "{name} names node {node}, but the file has {nodes} nodes"
            )));
        }
        if let Some(bone) = bone_of(name) {
            bones[bone.index()] = Some(node as usize);
        }
        Ok(())
    };
    let one = [
        ("VRMC_vrm", Version::V1),
        (ANIMATION_EXTENSION, Version::Animation),
    ]
    .into_iter()
    .find_map(|(key, version)| extensions.get(key).map(|e| (key, e, version)));
    let version = if let Some((key, vrm1, version)) = one {
        let human = &vrm1["humanoid"]["humanBones"];
        let human = human
            .as_object()
            .ok_or_else(|| Kind::Vrm(format!("{key} has no humanoid.humanBones object")))?;
        for (name, bone) in human {
            set(name, &bone["node"])?;
        }
        version
    } else if let Some(vrm0) = extensions.get("VRM") {
        let human = &vrm0["humanoid"]["humanBones"];
        let human = human
            .as_array()
            .ok_or_else(|| Kind::Vrm("VRM has no humanoid.humanBones list".into()))?;
        for bone in human {
            let name = bone["bone"]
                .as_str()
                .ok_or_else(|| Kind::Vrm(format!("a human bone without a name: {bone}")))?;
            set(name, &bone["node"])?;
        }
        Version::V0
    } else {
        return Ok(None);
    };
    Ok(Some(Table { version, bones }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_versions_and_a_missing_node() {
        let v1 = serde_json::json!({"extensions": {"VRMC_vrm": {"humanoid": {"humanBones": {
            "hips": {"node": 0}, "upperChest": {"node": 2}, "leftThumbProximal": {"node": 1}}}}}});
        let t = table(&v1, 3).unwrap().unwrap();
        assert_eq!(t.version, Version::V1);
        assert_eq!(t.bones[Bone::Hips.index()], Some(0));
        assert_eq!(t.bones[Bone::Spine2.index()], Some(2));
        let v0 = serde_json::json!({"extensions": {"VRM": {"humanoid": {"humanBones": [
            {"bone": "leftLowerLeg", "node": 1}]}}}});
        let t = table(&v0, 3).unwrap().unwrap();
        assert_eq!(
            (t.version, t.bones[Bone::LeftLeg.index()]),
            (Version::V0, Some(1))
        );
        let e = table(&v0, 1).unwrap_err().to_string();
        assert!(
            e.contains("leftLowerLeg names node 1, but the file has 1 nodes"),
            "{e}"
        );
        assert!(table(&serde_json::json!({}), 3).unwrap().is_none());
    }
}
