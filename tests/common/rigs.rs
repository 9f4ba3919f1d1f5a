//! Character files for the tests: the shared rigs made by other people,
//! our own mannequin, VRM files made from them (a humanoid table added to
//! the JSON), and binary glTF taken apart and put back together.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

/// The folder of shared rigs: $DANCE2GLTF_RIGS, else `rigs` beside the
/// dataset. Fails when it is missing.
pub fn rigs_dir() -> PathBuf {
    let dir = std::env::var_os("DANCE2GLTF_RIGS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            super::dataset_dir()
                .parent()
                .expect("the dataset's folder")
                .join("rigs")
        });
    assert!(
        dir.join("RobotExpressive.glb").is_file(),
        "shared rigs not found at {}: set DANCE2GLTF_RIGS to the rigs folder",
        dir.display()
    );
    dir
}

/// The JSON and binary chunk of a binary glTF.
pub fn split_glb(bytes: &[u8]) -> (Value, Vec<u8>) {
    let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    let json_len = u32_at(12);
    let json: Value = serde_json::from_slice(&bytes[20..20 + json_len]).expect("GLB JSON");
    let at = 20 + json_len;
    let bin = if at + 8 <= bytes.len() {
        let len = u32_at(at);
        bytes[at + 8..at + 8 + len].to_vec()
    } else {
        Vec::new()
    };
    (json, bin)
}

/// A binary glTF of this JSON and binary chunk.
pub fn join_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    dance2gltf::export::character::pack(json, bin.to_vec()).unwrap()
}

/// Node indices by name (the first node of each name that is a skin
/// joint).
pub fn joint_named(json: &Value, name: &str) -> usize {
    let joints: Vec<u64> = json["skins"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|s| {
            s["joints"]
                .as_array()
                .unwrap()
                .iter()
                .map(|j| j.as_u64().unwrap())
        })
        .collect();
    json["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .find(|(i, n)| n["name"] == name && joints.contains(&(*i as u64)))
        .unwrap_or_else(|| panic!("no joint {name}"))
        .0
}

/// Which VRM a made file is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VrmVersion {
    V0,
    V1,
}

/// A VRM file made from a glTF one: its humanoid table (VRM bone name,
/// node name) and a meta added to the JSON as VRM 0.x's `VRM` or VRM
/// 1.0's `VRMC_vrm`.
pub fn make_vrm(glb: &Path, bones: &[(&str, &str)], version: VrmVersion, out: &Path) {
    let (mut json, bin) = split_glb(&std::fs::read(glb).unwrap());
    let table: Vec<(String, usize)> = bones
        .iter()
        .map(|(vrm, node)| (vrm.to_string(), joint_named(&json, node)))
        .collect();
    let (name, ext) = match version {
        VrmVersion::V0 => (
            "VRM",
            json!({"specVersion": "0.0", "meta": {"title": "test", "author": "test"},
                "humanoid": {"humanBones":
                table.iter().map(|(b, n)| json!({"bone": b, "node": n})).collect::<Vec<_>>()}}),
        ),
        VrmVersion::V1 => (
            "VRMC_vrm",
            json!({"specVersion": "1.0", "meta": {"name": "test", "authors": ["test"],
                "licenseUrl": "https://vrm.dev/licenses/1.0/"},
                "humanoid": {"humanBones": table.iter().map(|(b, n)| (b.clone(), json!({"node": n})))
                    .collect::<serde_json::Map<_, _>>()}}),
        ),
    };
    json["extensions"][name] = ext;
    let used = json["extensionsUsed"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let mut used: Vec<Value> = used;
    used.push(json!(name));
    json["extensionsUsed"] = Value::Array(used);
    std::fs::write(out, join_glb(&json, &bin)).unwrap();
}

/// RobotExpressive's humanoid, as a VRM table would give it.
pub const ROBOT_VRM: &[(&str, &str)] = &[
    ("hips", "Hips"),
    ("spine", "Abdomen"),
    ("chest", "Torso"),
    ("neck", "Neck"),
    ("head", "Head"),
    ("leftShoulder", "Shoulder.L"),
    ("leftUpperArm", "UpperArm.L"),
    ("leftLowerArm", "LowerArm.L"),
    ("leftHand", "Palm2.L"),
    ("rightShoulder", "Shoulder.R"),
    ("rightUpperArm", "UpperArm.R"),
    ("rightLowerArm", "LowerArm.R"),
    ("rightHand", "Palm2.R"),
    ("leftUpperLeg", "UpperLeg.L"),
    ("leftLowerLeg", "LowerLeg.L"),
    ("leftFoot", "Foot.L"),
    ("rightUpperLeg", "UpperLeg.R"),
    ("rightLowerLeg", "LowerLeg.R"),
    ("rightFoot", "Foot.R"),
];

/// Our mannequin with a short synthetic dance, as `dance2gltf` writes it.
pub fn write_mannequin(out: &Path) {
    use dance2gltf::export::{self, Metadata};
    use dance2gltf::retarget::{Armature, armature::DANCER_HEIGHT, solve};
    let motion = super::synthetic_motion(50, 25.0, 0.0);
    let armature = Armature::fit(&motion, DANCER_HEIGHT).unwrap();
    let clip = solve(&armature, &motion).unwrap();
    export::write(out, &armature, &clip, &Metadata::default()).unwrap();
}
