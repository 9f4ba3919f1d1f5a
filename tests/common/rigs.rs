//! Character files for the tests: the shared rigs made by other people,
//! our own mannequin, VRM files made from them (a humanoid table added to
//! the JSON), and binary glTF taken apart and put back together.

use std::path::{Path, PathBuf};

use glam::{Mat4, Quat, Vec3};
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

/// Each node's world matrix at every key of the animation named `name`,
/// read with the `gltf` crate (rest transforms where a node has no
/// channel).
pub fn posed(path: &Path, name: &str) -> Vec<Vec<Mat4>> {
    let bytes = std::fs::read(path).unwrap();
    let doc = gltf::Gltf::from_slice(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let blob = doc.blob.clone().expect("a binary chunk");
    let n = doc.nodes().count();
    let mut parent = vec![None; n];
    for node in doc.nodes() {
        for c in node.children() {
            parent[c.index()] = Some(node.index());
        }
    }
    let rest: Vec<(Vec3, Quat, Vec3)> = doc
        .nodes()
        .map(|node| {
            let (t, r, s) = node.transform().decomposed();
            (
                Vec3::from_array(t),
                Quat::from_array(r),
                Vec3::from_array(s),
            )
        })
        .collect();
    let anim = doc
        .animations()
        .find(|a| a.name() == Some(name))
        .unwrap_or_else(|| panic!("no animation {name}"));
    let mut t_keys: Vec<Option<Vec<Vec3>>> = vec![None; n];
    let mut r_keys: Vec<Option<Vec<Quat>>> = vec![None; n];
    let mut frames = 0;
    for ch in anim.channels() {
        let reader = ch.reader(|_| Some(&blob[..]));
        frames = reader.read_inputs().unwrap().count();
        let node = ch.target().node().index();
        match reader.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Translations(it) => {
                t_keys[node] = Some(it.map(Vec3::from_array).collect());
            }
            gltf::animation::util::ReadOutputs::Rotations(it) => {
                r_keys[node] = Some(it.into_f32().map(Quat::from_array).collect());
            }
            _ => panic!("unexpected channel"),
        }
    }
    let order: Vec<usize> = {
        let mut order: Vec<usize> = (0..n).filter(|&i| parent[i].is_none()).collect();
        let mut k = 0;
        while k < order.len() {
            let i = order[k];
            order.extend(doc.nodes().nth(i).unwrap().children().map(|c| c.index()));
            k += 1;
        }
        order
    };
    (0..frames)
        .map(|f| {
            let mut world = vec![Mat4::IDENTITY; n];
            for &i in &order {
                let (t, r, s) = rest[i];
                let t = t_keys[i].as_ref().map_or(t, |k| k[f]);
                let r = r_keys[i].as_ref().map_or(r, |k| k[f]);
                let local = Mat4::from_scale_rotation_translation(s, r, t);
                world[i] = parent[i].map_or(local, |p| world[p] * local);
            }
            world
        })
        .collect()
}
