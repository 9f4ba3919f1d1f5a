//! A dance put on characters this project did not make, on VRM 0.x and 1.0
//! files made from them, and on our own mannequin as a character: the file
//! written is the character's own with the dance added (the Khronos
//! validator finds no more errors or warnings than in the character file,
//! its other animations are kept), and, read back with the `gltf` crate
//! and posed at every frame, each mapped limb segment (upper arm, forearm,
//! thigh, shin, spine, neck) points where our armature's does (mean and
//! 95th percentile of the angles printed and bounded), the hips' path is
//! ours times the leg-length ratio, the ankles stay where they stand during
//! the dance's heel contacts (held on the character's own legs), and on our
//! own mannequin every bone lands where the plain dance puts it. The character file is never
//! written over.
//!
//! Needs the dataset (a validation song), the shared rigs and the
//! validator (see tests/gltf_validator.rs).

mod common;

use std::path::Path;

use common::rigs::{self, VrmVersion, posed};
use dance2gltf::character::{self, Character};
use dance2gltf::pipeline::{Dance, Options, Session};
use dance2gltf::skeleton::{Bone, Side};
use glam::{Mat4, Quat, Vec3};

/// The segments measured: a bone and the bone its segment ends at.
const SEGMENTS: [(Bone, Bone); 14] = [
    (Bone::LeftArm, Bone::LeftForeArm),
    (Bone::LeftForeArm, Bone::LeftHand),
    (Bone::RightArm, Bone::RightForeArm),
    (Bone::RightForeArm, Bone::RightHand),
    (Bone::LeftUpLeg, Bone::LeftLeg),
    (Bone::LeftLeg, Bone::LeftFoot),
    (Bone::RightUpLeg, Bone::RightLeg),
    (Bone::RightLeg, Bone::RightFoot),
    (Bone::Spine, Bone::Spine1),
    (Bone::Spine1, Bone::Spine2),
    (Bone::Spine, Bone::Spine2),
    (Bone::Spine, Bone::Neck),
    (Bone::Neck, Bone::Head),
    (Bone::Spine2, Bone::Neck),
];

/// Per frame the angles (degrees) between the character's mapped segments
/// and ours, the hips' path error, the segments measured, and the
/// character's ankles' horizontal drift during the dance's heel contacts
/// (the ankle against where it was at the contact's first frame); lengths in
/// our metres (the character's divided by the leg-length ratio), the
/// character read back from `out`.
fn measure(dance: &Dance, c: &Character, out: &Path) -> Measured {
    let worlds = posed(out, dance.meta.name.as_deref().unwrap_or("dance"));
    assert_eq!(worlds.len(), dance.frames());
    let h = &c.humanoid;
    let axes = Quat::from_mat3(&h.axes);
    let node = |b: Bone| h.bones[b.index()];
    let at = |w: &Vec<Mat4>, n: usize| w[n].w_axis.truncate();
    let rest = dance.armature.rest_globals();
    // Leg-length ratio, from both rigs' rest poses.
    let leg = |p: &dyn Fn(Bone) -> Option<Vec3>| {
        let mut sum = 0.0;
        for side in Side::BOTH {
            let [thigh, shin, foot, _] = side.leg();
            sum += p(thigh)?.distance(p(shin)?) + p(shin)?.distance(p(foot)?);
        }
        Some(sum / 2.0)
    };
    let theirs = leg(&|b| node(b).map(|n| c.rig.position(n))).expect("legs");
    let ours = leg(&|b| Some(rest[b.index()].position)).unwrap();
    let ratio = theirs / ours;
    let mut angles = Vec::new();
    let mut hips_error = 0.0f32;
    let mut measured = 0;
    for (f, world) in worlds.iter().enumerate() {
        let g = dance.armature.pose_globals(&dance.clip.poses[f]);
        for (bone, end) in SEGMENTS {
            let (Some(a), Some(b)) = (node(bone), node(end)) else {
                continue;
            };
            // Only where no mapped bone lies between the two.
            if SEGMENTS.iter().any(|(x, y)| {
                *x == bone && *y != end && node(*y).is_some() && y.index() < end.index()
            }) {
                continue;
            }
            let theirs = (at(world, b) - at(world, a)).normalize();
            let ours = axes * (g[end.index()].position - g[bone.index()].position).normalize();
            angles.push(theirs.dot(ours).clamp(-1.0, 1.0).acos().to_degrees());
            if f == 0 {
                measured += 1;
            }
        }
        let mover = h.mover;
        let want = c.rig.position(mover)
            + axes * (dance.clip.poses[f].root - rest[Bone::Hips.index()].position) * ratio;
        hips_error = hips_error.max(at(world, mover).distance(want));
    }
    let mut drift = Vec::new();
    let mut floor = Vec::new();
    let mut swings = Vec::new();
    let up = h.axes.y_axis;
    let contacts = dance.meta.contacts.as_ref().expect("contacts");
    for side in Side::BOTH {
        let foot = side.leg()[2];
        let Some(ankle) = node(foot) else {
            continue;
        };
        let standing = c.rig.position(ankle).dot(up);
        for f in 1..worlds.len() - 1 {
            let p = |k: usize| at(&worlds[k], ankle);
            swings.push((p(f + 1) - 2.0 * p(f) + p(f - 1)).length() / ratio);
        }
        for (first, last) in contacts.frame_ranges(side, dance2gltf::skeleton::FootPart::Heel) {
            let start = at(&worlds[first], ankle);
            for (f, world) in worlds
                .iter()
                .enumerate()
                .take(last.min(worlds.len() - 1) + 1)
                .skip(first)
            {
                let d = axes.inverse() * (at(world, ankle) - start);
                drift.push(Vec3::new(d.x, 0.0, d.z).length() / ratio);
                // Its sole on its floor: the ankle at its standing height,
                // raised or lowered as far as ours is from our rest.
                let ours = dance.armature.pose_globals(&dance.clip.poses[f])[foot.index()]
                    .position
                    .y
                    - rest[foot.index()].position.y;
                let want = standing + ours * ratio;
                floor.push((at(world, ankle).dot(up) - want).abs() / ratio);
            }
        }
    }
    Measured {
        angles,
        hips: hips_error / ratio,
        segments: measured,
        drift,
        floor,
        swings,
    }
}

/// What [`measure`] finds on a danced character.
struct Measured {
    /// Per frame and segment, the angle to ours (degrees).
    angles: Vec<f32>,
    /// The hips' largest distance from their path (our metres).
    hips: f32,
    /// Segments measured.
    segments: usize,
    /// Per frame of the heel contacts, the ankle's horizontal drift from
    /// where it stood (our metres).
    drift: Vec<f32>,
    /// Per frame of the heel contacts, the ankle's height off its standing
    /// height on the character's floor (our metres).
    floor: Vec<f32>,
    /// Per frame, how far each ankle's step from the frame before differs
    /// from its step to the next (our metres a frame, a frame): large where
    /// a foot jumps.
    swings: Vec<f32>,
}

/// The 99th percentile of some distances.
fn p99(values: &mut [f32]) -> f32 {
    values.sort_by(f32::total_cmp);
    values[(values.len() * 99 / 100).min(values.len() - 1)]
}

/// Whether two JSON values are equal, numbers to within 1e-12 of their
/// size (JSON numbers are read as f64 and written back shortest).
fn same_json(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-12 * x.abs().max(y.abs())
        }
        (Array(x), Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(x, y)| same_json(x, y)),
        (Object(x), Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| same_json(v, w)))
        }
        _ => a == b,
    }
}

/// A tune of `seconds`, `tune.wav` in `dir`, for the command line to dance.
fn write_tune(dir: &Path, seconds: f64) {
    common::write_tune(
        &dir.join("tune.wav"),
        &dance2gltf::audio::synth::Tune {
            seconds,
            sample_rate: 22_050,
            ..Default::default()
        },
        1,
    );
}

fn validator_counts(dir: &Path, file: &Path) -> (u64, u64) {
    let report = common::validate(dir, file);
    let i = &report["issues"];
    (
        i["numErrors"].as_u64().unwrap(),
        i["numWarnings"].as_u64().unwrap(),
    )
}

/// The first `seconds` of the validation song DANCE_C_6, danced.
fn validation_dance(seconds: f64) -> Dance {
    let options = Options {
        duration: Some(seconds),
        ..Options::default()
    };
    let song = common::dataset_song("DANCE_C_6");
    Session::new().dance(&song, &options, &mut |_| {}).unwrap()
}

#[test]
fn a_song_danced_on_other_peoples_characters() {
    let validator = common::validator_dir();
    let rigs_dir = rigs::rigs_dir();
    let tmp = tempfile::tempdir().unwrap();
    let dance = validation_dance(40.0);
    let robot = rigs_dir.join("RobotExpressive.glb");
    let mannequin = tmp.path().join("mannequin.glb");
    dance2gltf::export::write_files(&dance.render(&mannequin).unwrap()).unwrap();
    // Our mannequin fitted to a synthetic dance's proportions.
    let other = tmp.path().join("other-mannequin.glb");
    rigs::write_mannequin(&other);
    let mut files = vec![
        ("RobotExpressive", robot.clone()),
        ("Godot robot", rigs_dir.join("godot-platformer-robot.glb")),
        ("our mannequin", mannequin.clone()),
        ("a mannequin of other proportions", other.clone()),
    ];
    for version in [VrmVersion::V0, VrmVersion::V1] {
        let vrm = tmp.path().join(format!("robot-{version:?}.vrm"));
        rigs::make_vrm(&robot, rigs::ROBOT_VRM, version, &vrm);
        files.push((
            if version == VrmVersion::V0 {
                "Robot VRM 0.x"
            } else {
                "Robot VRM 1.0"
            },
            vrm,
        ));
    }
    println!(
        "| character | segments | mean deg | p95 deg | max deg | hips path error | ankle drift in heel contacts, p99 | ankle off its floor in heel contacts, p99 | ankle's change of step, p99 |"
    );
    for (label, file) in &files {
        let c = character::load(file).unwrap();
        let ext = if c.vrm.is_some() { "vrm" } else { "glb" };
        let out = tmp
            .path()
            .join(format!("danced-{}.{ext}", label.replace(' ', "-")));
        let before = std::fs::read(file).unwrap();
        dance2gltf::export::write_files(&dance.render_on(&c, &out).unwrap()).unwrap();
        assert_eq!(
            std::fs::read(file).unwrap(),
            before,
            "{label}: the character file changed"
        );

        // The validator finds nothing new; the character's animations stay.
        let (e0, w0) = validator_counts(&validator, file);
        let (e1, w1) = validator_counts(&validator, &out);
        assert!(e1 <= e0 && w1 <= w0, "{label}: {e0}/{w0} -> {e1}/{w1}");
        let json_in = rigs::split_glb(&before).0;
        let json_out = rigs::split_glb(&std::fs::read(&out).unwrap()).0;
        let count = |j: &serde_json::Value, k: &str| j[k].as_array().map_or(0, Vec::len);
        assert_eq!(
            count(&json_out, "animations"),
            count(&json_in, "animations") + 1,
            "{label}"
        );
        for key in [
            "meshes",
            "materials",
            "textures",
            "images",
            "skins",
            "extensions",
        ] {
            assert!(
                same_json(&json_out[key], &json_in[key]),
                "{label}: {key} changed"
            );
        }
        // The nodes stay, their transforms too unless the file was saved
        // in a pose, when they are the skin's bind pose.
        let without_pose = |j: &serde_json::Value| {
            let mut nodes = j["nodes"].clone();
            if c.rig.saved_pose.is_some() {
                for node in nodes.as_array_mut().unwrap() {
                    let node = node.as_object_mut().unwrap();
                    for k in ["translation", "rotation", "scale", "matrix"] {
                        node.remove(k);
                    }
                }
            }
            nodes
        };
        assert!(
            same_json(&without_pose(&json_out), &without_pose(&json_in)),
            "{label}: nodes changed"
        );

        let mut m = measure(&dance, &c, &out);
        let (mean, p95, max) = common::stats(&mut m.angles);
        let (drift, floor, swing) = (p99(&mut m.drift), p99(&mut m.floor), p99(&mut m.swings));
        let (hips, segments) = (m.hips, m.segments);
        println!(
            "| {label} | {segments} | {mean:.2} | {p95:.2} | {max:.2} | {:.2} mm | {:.1} cm | {:.1} cm | {:.1} cm |",
            hips * 1000.0,
            drift * 100.0,
            floor * 100.0,
            swing * 100.0
        );
        assert!(segments >= 8, "{label}: {segments} segments measured");
        assert!(mean <= 3.0 && p95 <= 8.0, "{label}: mean {mean}, p95 {p95}");
        assert!(hips <= 0.01, "{label}: hips {hips}");
        assert!(
            drift <= 0.01,
            "{label}: ankles drift {drift} m while planted"
        );
        assert!(
            floor <= 0.01,
            "{label}: ankles {floor} m off the floor while planted"
        );
    }

    // On our own mannequin, every bone where the plain dance puts it.
    let c = character::load(&mannequin).unwrap();
    let out = tmp.path().join("danced-our-mannequin.glb");
    let worlds = posed(&out, dance.meta.name.as_deref().unwrap_or("dance"));
    let mut worst = 0.0f32;
    for (f, world) in worlds.iter().enumerate() {
        let g = dance.armature.pose_globals(&dance.clip.poses[f]);
        for bone in Bone::ALL {
            let n = c.humanoid.bones[bone.index()].unwrap();
            worst = worst.max(
                world[n]
                    .w_axis
                    .truncate()
                    .distance(g[bone.index()].position),
            );
        }
    }
    println!(
        "our mannequin: bones at most {:.3} mm from the plain dance's",
        worst * 1000.0
    );
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn the_command_line_dances_a_character_and_never_writes_over_it() {
    let rigs_dir = rigs::rigs_dir();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_tune(dir, 8.0);
    let robot = dir.join("robot.glb");
    std::fs::copy(rigs_dir.join("RobotExpressive.glb"), &robot).unwrap();
    let before = std::fs::read(&robot).unwrap();
    let (code, stdout, stderr) = common::run_cli(
        dir,
        &[
            "tune.wav",
            "--character",
            "robot.glb",
            "-o",
            "out.glb",
            "-q",
        ],
    );
    assert_eq!(code, 0, "{stdout}{stderr}");
    let (json, _) = rigs::split_glb(&std::fs::read(dir.join("out.glb")).unwrap());
    assert_eq!(json["animations"].as_array().unwrap().len(), 15);
    // Without -o: the song's name with the character's extension.
    let (code, _, stderr) = common::run_cli(dir, &["tune.wav", "--character", "robot.glb", "-q"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(dir.join("tune.glb").is_file());
    for args in [
        &["tune.wav", "--character", "robot.glb", "-o", "robot.glb"][..],
        &[
            "tune.wav",
            "--character",
            "robot.glb",
            "-o",
            "./robot.glb",
            "--force",
        ][..],
    ] {
        let (code, _, stderr) = common::run_cli(dir, args);
        assert_eq!(code, 1);
        assert!(
            stderr.contains("refusing to write over the character file"),
            "{stderr}"
        );
    }
    let (code, _, stderr) = common::run_cli(
        dir,
        &["tune.wav", "--character", "robot.glb", "-o", "x.bvh"],
    );
    assert_eq!(code, 1);
    assert!(
        stderr.contains("x.bvh: a danced character is written as .glb"),
        "{stderr}"
    );
    assert!(!dir.join("x.bvh").exists());
    let (code, _, stderr) =
        common::run_cli(dir, &["tune.wav", "--character", "song-not-there.glb"]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("song-not-there.glb: cannot read"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&robot).unwrap(), before);
}

#[test]
fn a_vrm_animation_names_every_bone_it_animates() {
    let validator = common::validator_dir();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_tune(dir, 6.0);
    let (code, _, stderr) = common::run_cli(dir, &["tune.wav", "-o", "dance.vrma", "-q"]);
    assert_eq!(code, 0, "{stderr}");
    let vrma = dir.join("dance.vrma");
    let report = common::validate(&validator, &vrma);
    assert_eq!(report["issues"]["numErrors"], 0, "{:#}", report["issues"]);
    assert_eq!(report["issues"]["numWarnings"], 0, "{:#}", report["issues"]);
    let (json, _) = rigs::split_glb(&std::fs::read(&vrma).unwrap());
    assert!(
        json["extensionsUsed"]
            .as_array()
            .unwrap()
            .contains(&serde_json::json!("VRMC_vrm_animation"))
    );
    let table = json["extensions"]["VRMC_vrm_animation"]["humanoid"]["humanBones"]
        .as_object()
        .unwrap();
    assert_eq!(table.len(), 22);
    let named: Vec<u64> = table
        .values()
        .map(|b| b["node"].as_u64().unwrap())
        .collect();
    for channel in json["animations"][0]["channels"].as_array().unwrap() {
        let node = channel["target"]["node"].as_u64().unwrap();
        assert!(
            named.contains(&node),
            "node {node} animated but not in the table"
        );
    }
    for bone in Bone::ALL {
        let node = table[dance2gltf::skeleton::names::vrm(bone)]["node"]
            .as_u64()
            .unwrap();
        assert_eq!(json["nodes"][node as usize]["name"], bone.name());
    }
    // The project's own reader takes its table.
    let (code, stdout, stderr) = common::run_cli(dir, &["rig", "--json", "dance.vrma"]);
    assert_eq!(code, 0, "{stderr}");
    let rig: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(rig["source"], "VRM Animation 1.0 humanoid table");
    assert_eq!(rig["mapped"].as_array().unwrap().len(), 22);
}

#[test]
fn a_vrm_animation_read_back_dances_a_character_as_the_song_does() {
    let rigs_dir = rigs::rigs_dir();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_tune(dir, 8.0);
    let robot = rigs_dir.join("RobotExpressive.glb");
    let mut characters = vec![robot.clone(), rigs_dir.join("godot-platformer-robot.glb")];
    for version in [VrmVersion::V0, VrmVersion::V1] {
        let vrm = dir.join(format!("robot-{version:?}.vrm"));
        rigs::make_vrm(&robot, rigs::ROBOT_VRM, version, &vrm);
        characters.push(vrm);
    }
    let seed = ["--seed", "4", "-q", "--clip-name", "tune"];
    let (code, _, stderr) = common::run_cli(
        dir,
        &[&["tune.wav", "-o", "dance.vrma"][..], &seed].concat(),
    );
    assert_eq!(code, 0, "{stderr}");
    for character in &characters {
        let c = character::load(character).unwrap();
        let ext = c.extension();
        let name = character.file_stem().unwrap().to_str().unwrap();
        let (from_song, from_vrma) = (
            dir.join(format!("{name}-song.{ext}")),
            dir.join(format!("{name}-vrma.{ext}")),
        );
        let character = character.to_str().unwrap();
        let args = [
            "tune.wav",
            "--character",
            character,
            "-o",
            from_song.to_str().unwrap(),
        ];
        let (code, _, stderr) = common::run_cli(dir, &[&args[..], &seed].concat());
        assert_eq!(code, 0, "{stderr}");
        let args = [
            "retarget",
            "dance.vrma",
            "--character",
            character,
            "-o",
            from_vrma.to_str().unwrap(),
            "-q",
        ];
        let (code, _, stderr) = common::run_cli(dir, &args);
        assert_eq!(code, 0, "{stderr}");
        let (a, b) = (posed(&from_song, "tune"), posed(&from_vrma, "tune"));
        assert_eq!(a.len(), b.len(), "{name}: frames");
        let worst = a
            .iter()
            .zip(&b)
            .flat_map(|(x, y)| {
                x.iter()
                    .zip(y)
                    .map(|(p, q)| p.w_axis.truncate().distance(q.w_axis.truncate()))
            })
            .fold(0.0f32, f32::max);
        println!(
            "{name}: the .vrma read back puts every node within {:.4} mm of the song's dance",
            worst * 1000.0
        );
        assert!(worst <= 1e-3, "{name}: {worst} m apart");
    }
    // Another tool's VRM Animation is a skeleton alone: without the mesh and
    // skin ours carries, the same dance on the character.
    let (mut json, bin) = rigs::split_glb(&std::fs::read(dir.join("dance.vrma")).unwrap());
    let obj = json.as_object_mut().unwrap();
    obj.remove("skins");
    obj.remove("meshes");
    for node in json["nodes"].as_array_mut().unwrap() {
        let node = node.as_object_mut().unwrap();
        node.remove("mesh");
        node.remove("skin");
    }
    std::fs::write(dir.join("bare.vrma"), rigs::join_glb(&json, &bin)).unwrap();
    for (vrma, out) in [("dance.vrma", "full.glb"), ("bare.vrma", "bare.glb")] {
        let args = [
            "retarget",
            vrma,
            "--character",
            robot.to_str().unwrap(),
            "-o",
            out,
            "-q",
        ];
        let (code, _, stderr) = common::run_cli(dir, &args);
        assert_eq!(code, 0, "{vrma}: {stderr}");
    }
    assert!(
        std::fs::read(dir.join("full.glb")).unwrap()
            == std::fs::read(dir.join("bare.glb")).unwrap(),
        "a VRM Animation without a mesh dances otherwise"
    );

    // Other tools' files play on both VRM files and on the shared rigs,
    // saying what they derived and what they left out; their bones move:
    // three-vrm's own sample (no upperChest; fingers, an expression and
    // lookAt) and a scripted one without upperChest, shoulders or toes.
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/setup/three-vrm-test.vrma");
    let scripted = dir.join("scripted.vrma");
    rigs::scripted_vrma(&scripted, 4.0, 30.0);
    let files = [
        (
            &sample,
            "turned with the bone above them: Spine2\n",
            "30 finger bones, expressions (happy), lookAt",
        ),
        (
            &scripted,
            "turned with the bone above them: Spine2, LeftShoulder, RightShoulder, LeftToeBase, RightToeBase\n",
            "18 finger bones, expressions (blink, happy), lookAt",
        ),
    ];
    for ((vrma, derived, left_out), character) in files
        .iter()
        .flat_map(|f| characters.iter().map(move |c| (f, c)))
    {
        let c = character::load(character).unwrap();
        let out = dir.join(format!(
            "{}-{}.{}",
            vrma.file_stem().unwrap().to_str().unwrap(),
            character.file_stem().unwrap().to_str().unwrap(),
            c.extension()
        ));
        let args = [
            "retarget",
            vrma.to_str().unwrap(),
            "--character",
            character.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        let (code, stdout, stderr) = common::run_cli(dir, &args);
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains(derived), "{stdout}");
        assert!(stdout.contains(left_out), "{stdout}");
        let name = rigs::split_glb(&std::fs::read(&out).unwrap()).0["animations"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()["name"]
            .as_str()
            .unwrap()
            .to_string();
        let worlds = posed(&out, &name);
        // Both turn the right upper arm.
        let hand = c.humanoid.bones[Bone::RightForeArm.index()].unwrap();
        let moved = worlds
            .iter()
            .map(|w| {
                w[hand]
                    .w_axis
                    .truncate()
                    .distance(worlds[0][hand].w_axis.truncate())
            })
            .fold(0.0f32, f32::max);
        assert!(
            moved > 0.01 * c.humanoid.height,
            "{} on {}: the hand stays",
            vrma.display(),
            character.display()
        );
    }

    // A file that is no VRM Animation is one error, and nothing is written.
    let args = [
        "retarget",
        robot.to_str().unwrap(),
        "--character",
        robot.to_str().unwrap(),
        "-o",
        "never.glb",
    ];
    let (code, _, stderr) = common::run_cli(dir, &args);
    assert_eq!(code, 1);
    assert!(stderr.contains("not a VRM Animation"), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(!dir.join("never.glb").exists());
}

/// A 2 x 2 RGB PNG: its signature, header, one deflated image chunk and
/// its end, each chunk with its CRC.
fn tiny_png() -> Vec<u8> {
    use std::io::Write as _;
    let chunk = |kind: &[u8; 4], data: &[u8], out: &mut Vec<u8>| {
        out.extend_from_slice(&(data.len() as u32).to_be_bytes());
        let mut crc = crc32fast::Hasher::new();
        crc.update(kind);
        crc.update(data);
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        out.extend_from_slice(&crc.finalize().to_be_bytes());
    };
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut header = Vec::new();
    header.extend_from_slice(&2u32.to_be_bytes());
    header.extend_from_slice(&2u32.to_be_bytes());
    header.extend_from_slice(&[8, 2, 0, 0, 0]);
    chunk(b"IHDR", &header, &mut png);
    let rows = [0u8, 255, 0, 0, 0, 255, 0, 0, 0, 0, 255, 255, 255, 255];
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
    z.write_all(&rows).unwrap();
    chunk(b"IDAT", &z.finish().unwrap(), &mut png);
    chunk(b"IEND", &[], &mut png);
    png
}

#[test]
fn a_gltf_character_and_its_files_become_one_glb() {
    let validator = common::validator_dir();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_tune(dir, 8.0);
    // Our mannequin as a .gltf with its buffer and a texture in files of
    // their own, one folder down.
    let glb = dir.join("mannequin.glb");
    rigs::write_mannequin(&glb);
    let (mut json, bin) = rigs::split_glb(&std::fs::read(&glb).unwrap());
    let folder = dir.join("character");
    std::fs::create_dir_all(folder.join("skin textures")).unwrap();
    std::fs::write(folder.join("mannequin.bin"), &bin).unwrap();
    let png = tiny_png();
    std::fs::write(folder.join("skin textures/skin.png"), &png).unwrap();
    json["buffers"][0]["uri"] = "mannequin.bin".into();
    json["images"] = serde_json::json!([{"uri": "skin%20textures/skin.png"}]);
    json["textures"] = serde_json::json!([{"source": 0}]);
    let gltf = folder.join("mannequin.gltf");
    std::fs::write(&gltf, serde_json::to_vec(&json).unwrap()).unwrap();

    let (code, stdout, stderr) = common::run_cli(
        dir,
        &[
            "tune.wav",
            "--character",
            "character/mannequin.gltf",
            "-o",
            "danced.glb",
            "-q",
        ],
    );
    assert_eq!(code, 0, "{stdout}{stderr}");
    let danced = dir.join("danced.glb");
    let (out, out_bin) = rigs::split_glb(&std::fs::read(&danced).unwrap());
    let image = &out["images"][0];
    assert!(image.get("uri").is_none(), "{image}");
    assert_eq!(image["mimeType"], "image/png");
    let view = &out["bufferViews"][image["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    let length = view["byteLength"].as_u64().unwrap() as usize;
    assert_eq!(&out_bin[start..start + length], png.as_slice());
    // The file stands alone: no more errors or warnings than the character
    // read with its files beside it.
    let before = validator_counts(&validator, &gltf);
    let after = validator_counts(&validator, &danced);
    println!("validator errors/warnings: character {before:?}, danced {after:?}");
    assert!(after.0 <= before.0 && after.1 <= before.1);

    // A texture file that is not there, or not an image: one error naming
    // it, nothing written.
    let refused = || {
        let args = [
            "tune.wav",
            "--character",
            "character/mannequin.gltf",
            "-o",
            "no.glb",
        ];
        let (code, _, stderr) = common::run_cli(dir, &args);
        assert_eq!(code, 1, "{stderr}");
        assert!(!dir.join("no.glb").exists());
        stderr
    };
    std::fs::remove_file(folder.join("skin textures/skin.png")).unwrap();
    let stderr = refused();
    assert!(
        stderr.contains("mannequin.gltf")
            && stderr.contains("image 0")
            && stderr.contains("skin.png"),
        "{stderr}"
    );
    std::fs::write(folder.join("skin textures/skin.png"), b"not a picture").unwrap();
    let stderr = refused();
    assert!(
        stderr.contains("is not a PNG, JPEG, WebP or KTX2 image"),
        "{stderr}"
    );
}

/// The shared rigs as Blender 5.0.1 exports them to FBX (binary; default
/// settings, and centimetres with "Apply Transform"), made by
/// tests/setup/fbx_rigs.sh into $DANCE2GLTF_FBX_RIGS.
fn fbx_rigs() -> std::path::PathBuf {
    let dir = std::env::var_os("DANCE2GLTF_FBX_RIGS")
        .map(std::path::PathBuf::from)
        .expect(
            "DANCE2GLTF_FBX_RIGS is not set: run tests/setup/fbx_rigs.sh and export what it prints",
        );
    assert!(
        dir.join("RobotExpressive-default.fbx").is_file(),
        "no FBX rigs in {}: run tests/setup/fbx_rigs.sh",
        dir.display()
    );
    dir
}

#[test]
fn a_song_danced_on_fbx_characters() {
    let validator = common::validator_dir();
    let dir = fbx_rigs();
    let tmp = tempfile::tempdir().unwrap();
    let dance = validation_dance(40.0);
    println!(
        "| character | segments | mean deg | p95 deg | max deg | hips path error | ankle drift in heel contacts, p99 | ankle off its floor in heel contacts, p99 |"
    );
    for rig in ["RobotExpressive", "godot-platformer-robot"] {
        for settings in ["default", "cm"] {
            let label = format!("{rig} FBX ({settings})");
            let file = dir.join(format!("{rig}-{settings}.fbx"));
            let before = std::fs::read(&file).unwrap();
            let c = character::load(&file).unwrap_or_else(|e| panic!("{label}: {e}"));
            assert_eq!(c.extension(), "glb", "{label}");
            let out = tmp.path().join(format!("danced-{rig}-{settings}.glb"));
            dance2gltf::export::write_files(&dance.render_on(&c, &out).unwrap()).unwrap();
            assert_eq!(
                std::fs::read(&file).unwrap(),
                before,
                "{label}: the FBX changed"
            );
            let (errors, _) = validator_counts(&validator, &out);
            assert_eq!(errors, 0, "{label}: the validator finds errors");

            let mut m = measure(&dance, &c, &out);
            let (mean, p95, max) = common::stats(&mut m.angles);
            let (drift, floor) = (p99(&mut m.drift), p99(&mut m.floor));
            println!(
                "| {label} | {} | {mean:.2} | {p95:.2} | {max:.2} | {:.2} mm | {:.1} cm | {:.1} cm |",
                m.segments,
                m.hips * 1000.0,
                drift * 100.0,
                floor * 100.0
            );
            assert!(m.segments >= 8, "{label}: {} segments measured", m.segments);
            assert!(mean <= 3.0 && p95 <= 8.0, "{label}: mean {mean}, p95 {p95}");
            assert!(
                drift <= 0.01,
                "{label}: ankles drift {drift} m while planted"
            );
        }
    }
}

#[test]
fn a_character_saved_in_a_pose_dances_from_its_bind_pose() {
    // The Godot robot with its nodes saved in a pose (its hips turned 40
    // degrees, its upper arms raised 50), its skin's bind matrices as they
    // were: the rest is the bind pose, so it maps, faces and dances as the
    // file saved at rest does.
    let rigs_dir = rigs::rigs_dir();
    let tmp = tempfile::tempdir().unwrap();
    let original = rigs_dir.join("godot-platformer-robot.glb");
    let (mut json, bin) = rigs::split_glb(&std::fs::read(&original).unwrap());
    let turn = |json: &mut serde_json::Value, node: usize, by: Quat| {
        let r = &json["nodes"][node]["rotation"];
        let q = if r.is_array() {
            Quat::from_array(std::array::from_fn(|k| r[k].as_f64().unwrap() as f32))
        } else {
            Quat::IDENTITY
        };
        json["nodes"][node]["rotation"] = serde_json::json!((q * by).normalize().to_array());
    };
    let hips = rigs::joint_named(&json, "hip");
    turn(&mut json, hips, Quat::from_rotation_y(40f32.to_radians()));
    for arm in ["l-arm", "r-arm"] {
        let n = rigs::joint_named(&json, arm);
        turn(&mut json, n, Quat::from_rotation_z(50f32.to_radians()));
    }
    let posed_file = tmp.path().join("posed-robot.glb");
    std::fs::write(&posed_file, rigs::join_glb(&json, &bin)).unwrap();

    let at_rest = character::load(&original).unwrap();
    let posed = character::load(&posed_file).unwrap();
    assert!(at_rest.rig.saved_pose.is_none());
    let saved = posed.rig.saved_pose.expect("the pose is seen");
    assert!(saved.degrees > 30.0, "{saved:?}");
    assert_eq!(posed.humanoid.bones, at_rest.humanoid.bones);
    assert!(
        posed
            .humanoid
            .axes
            .z_axis
            .angle_between(at_rest.humanoid.axes.z_axis)
            < 0.5f32.to_radians(),
        "facing {} against {}",
        posed.humanoid.axes.z_axis,
        at_rest.humanoid.axes.z_axis
    );
    for &j in &at_rest.rig.joints {
        let d = posed.rig.position(j).distance(at_rest.rig.position(j));
        assert!(d < 1e-4, "joint {j} rests {d} away");
    }

    let dance = validation_dance(20.0);
    for (label, c) in [("at rest", &at_rest), ("saved in a pose", &posed)] {
        let out = tmp
            .path()
            .join(format!("danced-{}.glb", label.replace(' ', "-")));
        dance2gltf::export::write_files(&dance.render_on(c, &out).unwrap()).unwrap();
        let mut m = measure(&dance, c, &out);
        let (mean, p95, max) = common::stats(&mut m.angles);
        let drift = p99(&mut m.drift);
        println!(
            "Godot robot {label}: limbs mean {mean:.2} p95 {p95:.2} max {max:.2} deg, ankle drift p99 {:.2} cm",
            drift * 100.0
        );
        assert!(mean <= 3.0 && p95 <= 8.0, "{label}: mean {mean}, p95 {p95}");
        assert!(drift <= 0.01, "{label}: ankles drift {drift} m");
    }
}
