//! A game engine opens our files: Godot 3's importer (Debian's `godot3`, its
//! editor run under `xvfb-run`) imports the plain dance, a loop, one with a
//! root bone and one on a shared rig, and a script (tests/godot/probe.gd)
//! plays each clip and reads the skeleton's global bone positions. Each clip
//! has the name and length we wrote, loops when its name ends in `-loop`,
//! and its bones are within 1 mm of where the file puts them.
//!
//! Needs godot3 and xvfb-run (tests/setup/godot.sh, which says where
//! through DANCE2GLTF_GODOT) and the shared rigs.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::{Value, json};

fn godot() -> PathBuf {
    let godot = std::env::var_os("DANCE2GLTF_GODOT")
        .map_or_else(|| PathBuf::from("/usr/bin/godot3"), PathBuf::from);
    assert!(
        godot.is_file(),
        "Godot 3 is not at {}: run tests/setup/godot.sh and export the DANCE2GLTF_GODOT it prints",
        godot.display()
    );
    godot
}

/// Runs Godot in the project `dir` with `args` under a virtual display,
/// for at most five minutes: whether it exited cleanly, and its output.
/// Godot 3.2.3 sometimes crashes on its way out (after its "free_static"
/// errors), once its work is done: the callers judge by that work.
fn run_godot(dir: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new("timeout")
        .arg("300")
        .arg("xvfb-run")
        .arg("-a")
        .arg(godot())
        .arg("--path")
        .arg(dir)
        .args(args)
        .args(["--audio-driver", "Dummy"])
        .env("LANG", "C.UTF-8")
        .output()
        .expect("run xvfb-run (is xvfb installed?)");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

/// Copies the probe project (tests/godot) into `dir`.
fn project(dir: &Path) {
    let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/godot");
    for file in [
        "project.godot",
        "probe.gd",
        "addons/imported/plugin.cfg",
        "addons/imported/plugin.gd",
    ] {
        let to = dir.join(file);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(from.join(file), to).unwrap();
    }
}

/// A name as a loose key: its letters and digits, lower case (Godot 3
/// renames bones to snake case, `LeftHand` to `left_hand`).
fn key(name: &str) -> String {
    name.chars()
        .filter(char::is_ascii_alphanumeric)
        .map(|c| c.to_ascii_lowercase())
        .collect()
}

#[test]
fn godot_imports_each_dance_and_plays_it_where_the_file_says() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    project(dir);
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo.ogg");
    let demo = demo.to_str().unwrap();
    let robot = common::rigs::rigs_dir().join("godot-platformer-robot.glb");
    let robot = robot.to_str().unwrap();
    let cases: [(&str, &[&str]); 5] = [
        ("plain.glb", &[]),
        ("loop.glb", &["--loop", "4"]),
        ("root.glb", &["--root-motion", "root"]),
        ("robot.glb", &["--character", robot]),
        (
            "robot-loop.glb",
            &["--character", robot, "--loop", "4", "--root-motion", "root"],
        ),
    ];
    let mut probes = Vec::new();
    for (file, args) in cases {
        let mut all = vec![demo, "-o", file, "--json"];
        all.extend_from_slice(args);
        let (code, stdout, stderr) = common::run_cli(dir, &all);
        assert_eq!(code, 0, "{stderr}");
        let summary: Value = serde_json::from_str(&stdout).unwrap();
        let looped = args.contains(&"--loop");
        let name = format!(
            "demo - {}{}",
            summary["style"].as_str().unwrap(),
            if looped { "-loop" } else { "" }
        );
        // The loop's music is not for Godot to import.
        let _ = std::fs::remove_file(dir.join(file).with_extension("wav"));
        let frames = summary["frames"].as_u64().unwrap() as usize;
        let fps = summary["fps"].as_f64().unwrap();
        let seconds = summary["duration"].as_f64().unwrap();
        // A few keys: the first, two within, and the last.
        let keys = [0, frames / 3, 2 * frames / 3 + 1, frames - 1];
        let times: Vec<f64> = keys
            .iter()
            .map(|&k| (k as f64 / fps).min(seconds))
            .collect();
        probes.push((file, name, keys, times, looped, seconds));
    }
    let asked: Vec<Value> = probes
        .iter()
        .map(
            |(file, name, _, times, _, _)| json!({"file": file, "animation": name, "times": times}),
        )
        .collect();
    std::fs::write(
        dir.join("cases.json"),
        serde_json::to_string(&asked).unwrap(),
    )
    .unwrap();

    let (_, import_log) = run_godot(dir, &["--editor"]);
    let imported: Vec<String> = std::fs::read_dir(dir.join(".import"))
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    for (file, ..) in &probes {
        assert!(
            imported
                .iter()
                .any(|n| n.starts_with(&format!("{file}-")) && n.ends_with(".scn")),
            "Godot did not import {file}: {import_log}"
        );
    }
    let (_, log) = run_godot(dir, &["-s", "probe.gd"]);
    let read: Vec<Value> = log
        .lines()
        .filter_map(|l| l.strip_prefix("probe: "))
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(read.len(), probes.len(), "{import_log}\n{log}");

    for ((file, name, keys, _, looped, seconds), got) in probes.iter().zip(&read) {
        assert!(got.get("error").is_none(), "{file}: {got}");
        let animations = got["animations"].as_array().unwrap();
        let clip = animations
            .iter()
            .find(|a| a["name"] == name.as_str())
            .unwrap_or_else(|| panic!("{file}: no animation {name:?} in {animations:?}"));
        let length = clip["length"].as_f64().unwrap();
        assert!(
            (length - seconds).abs() < 1e-3,
            "{file}: {length} s long, not {seconds} s"
        );
        assert_eq!(clip["loop"], *looped, "{file}: loop flag");

        // Every bone Godot has is a node of the file, posed where the file
        // poses it.
        let worlds = common::rigs::posed(&dir.join(file), name);
        let doc = gltf::Gltf::open(dir.join(file)).unwrap();
        let nodes: Vec<String> = doc.nodes().map(|n| key(n.name().unwrap_or(""))).collect();
        let mut worst = (0.0f32, String::new());
        let mut bones = 0;
        for (pose, &k) in got["poses"].as_array().unwrap().iter().zip(keys) {
            let pose = pose.as_object().unwrap();
            bones = pose.len();
            for (bone, at) in pose {
                let at = glam::Vec3::new(
                    at[0].as_f64().unwrap() as f32,
                    at[1].as_f64().unwrap() as f32,
                    at[2].as_f64().unwrap() as f32,
                );
                // Godot makes names unique with a number (`head` and `HEAD`
                // become `head` and `head_2`): of the nodes so named, the
                // nearest.
                let base = bone
                    .rsplit_once('_')
                    .filter(|(_, n)| n.parse::<u32>().is_ok())
                    .map_or(bone.as_str(), |(b, _)| b);
                let d = (0..nodes.len())
                    .filter(|&n| nodes[n] == key(bone) || nodes[n] == key(base))
                    .map(|n| at.distance(worlds[k][n].w_axis.truncate()))
                    .reduce(f32::min)
                    .unwrap_or_else(|| {
                        panic!("{file}: Godot's bone {bone} is no node of the file")
                    });
                if d > worst.0 {
                    worst = (d, format!("{bone} at key {k}"));
                }
            }
        }
        println!(
            "{file}: {name:?}, {length} s, loop {looped}, {bones} bones, worst {} mm ({})",
            worst.0 * 1000.0,
            worst.1
        );
        assert!(bones >= 22, "{file}: {bones} bones");
        assert!(worst.0 < 1e-3, "{file}: {} m off, {}", worst.0, worst.1);
        if *file == "root.glb" {
            assert!(
                got["poses"][0].get("root").is_some(),
                "{file}: no root bone in Godot"
            );
        }
    }
}
