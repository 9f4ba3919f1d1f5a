//! VRM Animation (`.vrma`): the armature and its animation as binary glTF
//! with the extension `VRMC_vrm_animation` 1.0, whose humanoid table names
//! the node of each VRM humanoid bone, so that any VRM avatar can play the
//! dance (three-vrm's animation loader, UniVRM). The rest pose is the
//! T-pose facing +Z, +Y up, that VRM 1.0 expects.

use serde_json::{Value, json};

use super::{ExportError, Metadata};
use crate::retarget::Armature;
use crate::skeleton::{Bone, Clip, names};

/// The extension's name.
pub const EXTENSION: &str = crate::character::vrm::ANIMATION_EXTENSION;

/// A `.vrma` file's bytes.
pub fn vrma(armature: &Armature, clip: &Clip, meta: &Metadata) -> Result<Vec<u8>, ExportError> {
    let (root, bin) = super::gltf::document(armature, clip, meta, None)?;
    let mut json = serde_json::to_value(&root).map_err(|e| ExportError::Gltf(e.to_string()))?;
    let nodes = json["nodes"].as_array().cloned().unwrap_or_default();
    let mut bones = serde_json::Map::new();
    for bone in Bone::ALL {
        let node = nodes
            .iter()
            .position(|n| n["name"] == bone.name())
            .ok_or_else(|| ExportError::Gltf(format!("no node for {}", bone.name())))?;
        bones.insert(names::vrm(bone).to_string(), json!({ "node": node }));
    }
    json["extensions"][EXTENSION] = json!({
        "specVersion": "1.0",
        "humanoid": { "humanBones": Value::Object(bones) },
    });
    let mut used = json["extensionsUsed"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    used.push(json!(EXTENSION));
    json["extensionsUsed"] = Value::Array(used);
    super::character::pack(&json, bin)
}
