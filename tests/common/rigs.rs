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

/// A VRM Animation as another tool scripts one: a T-pose body of its own
/// (1.55 m, every node's rest rotation the identity, as the VRM Animation
/// spec's T-pose allows) without `upperChest`, shoulders or toes, the
/// upper arms hung from the chest; its bones swung by sines (legs stepping,
/// arms swaying, spine twisting, fingers curling) and its hips swaying,
/// bobbing and turning in place; a `happy` and a `blink` expression track
/// and a lookAt track. `seconds` long at `fps`.
pub fn scripted_vrma(out: &Path, seconds: f32, fps: f32) {
    use std::f32::consts::TAU;
    // (VRM bone, parent, rest offset from the parent in metres).
    let mut body: Vec<(String, Option<String>, Vec3)> = vec![
        ("hips".into(), None, Vec3::new(0.0, 0.88, 0.0)),
        (
            "spine".into(),
            Some("hips".into()),
            Vec3::new(0.0, 0.08, 0.0),
        ),
        (
            "chest".into(),
            Some("spine".into()),
            Vec3::new(0.0, 0.14, 0.0),
        ),
        (
            "neck".into(),
            Some("chest".into()),
            Vec3::new(0.0, 0.24, 0.0),
        ),
        (
            "head".into(),
            Some("neck".into()),
            Vec3::new(0.0, 0.09, 0.0),
        ),
    ];
    for (side, x) in [("left", 1.0f32), ("right", -1.0)] {
        let limb = |name: &str| format!("{side}{name}");
        let chain = [
            ("UpperArm", "chest", Vec3::new(0.16 * x, 0.21, -0.01)),
            ("LowerArm", "UpperArm", Vec3::new(0.26 * x, 0.0, 0.0)),
            ("Hand", "LowerArm", Vec3::new(0.23 * x, 0.0, 0.0)),
            ("ThumbMetacarpal", "Hand", Vec3::new(0.02 * x, -0.01, 0.03)),
            (
                "ThumbProximal",
                "ThumbMetacarpal",
                Vec3::new(0.03 * x, 0.0, 0.02),
            ),
            (
                "ThumbDistal",
                "ThumbProximal",
                Vec3::new(0.025 * x, 0.0, 0.01),
            ),
            ("IndexProximal", "Hand", Vec3::new(0.08 * x, 0.0, 0.02)),
            (
                "IndexIntermediate",
                "IndexProximal",
                Vec3::new(0.035 * x, 0.0, 0.0),
            ),
            (
                "IndexDistal",
                "IndexIntermediate",
                Vec3::new(0.025 * x, 0.0, 0.0),
            ),
            ("MiddleProximal", "Hand", Vec3::new(0.085 * x, 0.0, 0.0)),
            (
                "MiddleIntermediate",
                "MiddleProximal",
                Vec3::new(0.04 * x, 0.0, 0.0),
            ),
            (
                "MiddleDistal",
                "MiddleIntermediate",
                Vec3::new(0.027 * x, 0.0, 0.0),
            ),
            ("UpperLeg", "hips", Vec3::new(0.085 * x, -0.06, 0.0)),
            ("LowerLeg", "UpperLeg", Vec3::new(0.0, -0.375, 0.0)),
            ("Foot", "LowerLeg", Vec3::new(0.0, -0.37, -0.01)),
        ];
        for (name, parent, offset) in chain {
            let parent = if parent == "chest" || parent == "hips" {
                parent.to_string()
            } else {
                limb(parent)
            };
            body.push((limb(name), Some(parent), offset));
        }
    }
    let index = |name: &str| body.iter().position(|(n, _, _)| n == name).unwrap();

    // Each bone's swing: degrees about x, y and z at `beats` per second,
    // started `phase` of a round late; `bias` degrees about each axis.
    let swing = |name: &str| -> ([f32; 3], [f32; 3], f32, f32) {
        let side = if name.starts_with("left") { 1.0 } else { -1.0 };
        let phase = if name.starts_with("left") { 0.0 } else { 0.5 };
        let part = name.trim_start_matches("left").trim_start_matches("right");
        match part {
            "hips" => ([4.0, 20.0, 5.0], [0.0; 3], 0.5, 0.0),
            "spine" => ([6.0, 10.0, 4.0], [0.0; 3], 1.0, 0.1),
            "chest" => ([8.0, 12.0, 6.0], [0.0; 3], 1.0, 0.3),
            "neck" => ([10.0, 15.0, 5.0], [0.0; 3], 1.0, 0.6),
            "head" => ([12.0, 20.0, 8.0], [0.0; 3], 2.0, 0.2),
            "UpperArm" => ([20.0, 25.0, 20.0], [0.0, 0.0, -55.0 * side], 1.0, phase),
            "LowerArm" => (
                [10.0, 25.0 * side, 0.0],
                [0.0, -35.0 * side, 0.0],
                2.0,
                phase,
            ),
            "Hand" => ([15.0, 10.0, 20.0], [0.0; 3], 2.0, phase),
            "UpperLeg" => ([25.0, 8.0, 6.0 * side], [-5.0, 0.0, 0.0], 1.0, phase),
            "LowerLeg" => ([25.0, 0.0, 0.0], [25.0, 0.0, 0.0], 1.0, phase + 0.25),
            "Foot" => ([15.0, 5.0, 0.0], [0.0; 3], 1.0, phase + 0.5),
            // Fingers curl towards the palm.
            _ => (
                [0.0, 0.0, 30.0 * side],
                [0.0, 0.0, -30.0 * side],
                2.0,
                phase,
            ),
        }
    };

    let frames = (seconds * fps).round() as usize;
    let times: Vec<f32> = (0..frames).map(|k| k as f32 / fps).collect();
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut push = |values: &[f32], kind: &str, count: usize, bounds: bool| -> usize {
        let view = json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": values.len() * 4});
        bin.extend(values.iter().flat_map(|v| v.to_le_bytes()));
        views.push(view);
        let mut accessor = json!({"bufferView": views.len() - 1, "componentType": 5126,
            "count": count, "type": kind});
        if bounds {
            let lo = values.iter().cloned().fold(f32::INFINITY, f32::min);
            let hi = values.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
            accessor["min"] = json!([lo]);
            accessor["max"] = json!([hi]);
        }
        accessors.push(accessor);
        accessors.len() - 1
    };
    let input = push(&times, "SCALAR", frames, true);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let mut channel = |node: usize, path: &str, output: usize| {
        samplers.push(json!({"input": input, "output": output}));
        channels
            .push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": path}}));
    };
    for (k, (name, _, _)) in body.iter().enumerate() {
        let (amplitude, bias, beats, phase) = swing(name);
        let values: Vec<f32> = times
            .iter()
            .flat_map(|&t| {
                let s = (TAU * (beats * t - phase)).sin();
                let c = (TAU * (beats * t - phase)).cos();
                let deg = |i: usize, wave: f32| (bias[i] + amplitude[i] * wave).to_radians();
                Quat::from_euler(
                    glam::EulerRot::YXZ,
                    deg(1, c),
                    deg(0, s),
                    deg(2, s * c * 2.0),
                )
                .normalize()
                .to_array()
            })
            .collect();
        channel(k, "rotation", push(&values, "VEC4", frames, false));
    }
    let hips: Vec<f32> = times
        .iter()
        .flat_map(|&t| {
            let w = TAU * 0.5 * t;
            [
                0.06 * w.sin(),
                0.88 - 0.02 * (1.0 - (2.0 * w).cos()),
                0.05 * (w * 0.5).sin(),
            ]
        })
        .collect();
    channel(
        index("hips"),
        "translation",
        push(&hips, "VEC3", frames, false),
    );

    // The nodes: the body, then the two expressions and the lookAt.
    let mut nodes: Vec<Value> = body
        .iter()
        .map(|(name, _, offset)| json!({"name": name, "translation": offset.to_array()}))
        .collect();
    for (k, (_, parent, _)) in body.iter().enumerate() {
        if let Some(p) = parent {
            let p = index(p);
            let children = nodes[p]
                .as_object_mut()
                .unwrap()
                .entry("children")
                .or_insert(json!([]));
            children.as_array_mut().unwrap().push(json!(k));
        }
    }
    let first_extra = nodes.len();
    for (k, (name, beats)) in [("happy", 0.5f32), ("blink", 2.0)].into_iter().enumerate() {
        nodes.push(json!({"name": name}));
        let weights: Vec<f32> = times
            .iter()
            .flat_map(|&t| [0.5 - 0.5 * (TAU * beats * t).cos(), 0.0, 0.0])
            .collect();
        channel(
            first_extra + k,
            "translation",
            push(&weights, "VEC3", frames, false),
        );
    }
    nodes.push(json!({"name": "lookAt", "translation": [0.0, 1.45, 0.0]}));
    let look: Vec<f32> = times
        .iter()
        .flat_map(|&t| {
            Quat::from_rotation_y((20.0 * (TAU * 0.25 * t).sin()).to_radians()).to_array()
        })
        .collect();
    channel(
        first_extra + 2,
        "rotation",
        push(&look, "VEC4", frames, false),
    );

    let bones: serde_json::Map<String, Value> = body
        .iter()
        .enumerate()
        .map(|(k, (name, _, _))| (name.clone(), json!({"node": k})))
        .collect();
    let json = json!({
        "asset": {"version": "2.0", "generator": "dance2gltf tests: a scripted VRM Animation"},
        "scene": 0,
        "scenes": [{"nodes": [0, first_extra, first_extra + 1, first_extra + 2]}],
        "nodes": nodes,
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors,
        "animations": [{"name": "scripted", "samplers": samplers, "channels": channels}],
        "extensionsUsed": ["VRMC_vrm_animation"],
        "extensions": {"VRMC_vrm_animation": {
            "specVersion": "1.0",
            "humanoid": {"humanBones": bones},
            "expressions": {"preset": {"happy": {"node": first_extra}, "blink": {"node": first_extra + 1}}},
            "lookAt": {"node": first_extra + 2},
        }},
    });
    std::fs::write(out, join_glb(&json, &bin)).unwrap();
}
