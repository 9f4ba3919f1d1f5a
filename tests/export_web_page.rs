//! The web page (`dance2gltf SONG --html`) in a real browser: headless
//! Chromium opens it from a file with the network off, through
//! playwright-core (tests/browser/), and the tests read back from the page
//! itself (its `window.dance2gltf` hook) what three.js made of it.
//!
//! Needs node, Debian's chromium and the npm package playwright-core: run
//! `tests/setup/chromium.sh` and export the lines it prints. The tests fail,
//! never skip, when they are missing. The dataset (for the 207 s song) is
//! needed too.

mod common;
#[path = "browser/support.rs"]
mod support;

use std::path::{Path, PathBuf};

use dance2gltf::character;
use dance2gltf::export::{self, Format};
use dance2gltf::pipeline::{Dance, Options, dance_song};
use dance2gltf::skeleton::{BONE_COUNT, Bone};
use glam::Vec3;
use serde_json::{Value, json};
use support::{assert_quiet, bone, read_png, run_plan};

/// One centimetre, the agreement asked of the page's pose.
const CM: f32 = 0.01;

/// The 207 s song of the benches (benches/dance.sh).
const LONG_SONG: &str = "DANCE_C_4";

/// Dances `song` and writes its page (and the files to compare with) into
/// `dir`: returns the dance and the page's path.
fn page_of(song: &Path, options: &Options, dir: &Path, name: &str) -> (Dance, PathBuf) {
    let dance = dance_song(song, options, &mut |_| {}).expect("the song dances");
    let path = dir.join(format!("{name}.html"));
    export::write_files(&dance.render(&path).unwrap()).unwrap();
    (dance, path)
}

/// The largest distance between the page's bones (and the 21 joints they
/// carry) and the dance's at song time `t`, metres: (bones, joints).
fn pose_error(dance: &Dance, seek: &Value) -> (f32, f32) {
    let t = seek["time"].as_f64().unwrap();
    let frame = ((t - dance.meta.audio_offset) * f64::from(dance.clip.fps)).round() as usize;
    let frame = frame.min(dance.frames() - 1);
    let ours = dance.armature.pose_globals(&dance.clip.poses[frame]);
    let bones = &seek["bones"];
    let mut worst_bone = 0.0f32;
    let mut theirs = ours;
    for b in Bone::ALL {
        let (p, q) = bone(bones, b.name());
        worst_bone = worst_bone.max(p.distance(ours[b.index()].position));
        theirs[b.index()].position = p;
        theirs[b.index()].rotation = q;
    }
    let joints = dance.joints()[frame];
    let from_page = dance.armature.marker_positions(&theirs);
    let worst_joint = joints
        .iter()
        .zip(&from_page)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0f32, f32::max);
    (worst_bone, worst_joint)
}

#[test]
fn a_long_songs_page_is_small_and_holds_the_dance_to_the_song() {
    let dir = common::scratch("web-long");
    let song = common::dataset_song(LONG_SONG);
    let (dance, page) = page_of(&song, &Options::default(), &dir, "long");
    let last = dance.meta.audio_offset + (dance.frames() - 1) as f64 / f64::from(dance.clip.fps);
    assert!(last > 200.0, "a long song: {last} s");

    // The page costs what base64 costs the song and the .glb, and little
    // more (how fast it opens: benches/page.sh).
    let glb = export::gltf::glb(&dance.armature, &dance.clip, &dance.meta).unwrap();
    let song_size = std::fs::metadata(&song).unwrap().len() as f64;
    let page_size = std::fs::metadata(&page).unwrap().len() as f64;
    let bound = 4.0 / 3.0 * (song_size + glb.len() as f64) + 1.5e6;
    println!(
        "page {:.2} MB: song {:.2} MB, glb {:.2} MB, bound {:.2} MB (the rest {:.2} MB)",
        page_size / 1e6,
        song_size / 1e6,
        glb.len() as f64 / 1e6,
        bound / 1e6,
        (page_size - 4.0 / 3.0 * (song_size + glb.len() as f64)) / 1e6
    );
    assert!(page_size <= bound, "{page_size} bytes over {bound}");

    let report = run_plan(
        &dir,
        json!({"pages": [{
            "name": "long",
            "file": page,
            "seek": [0.0, 10.0, 60.0, last],
            "play": {"from": 30.0, "seconds": 5.0},
            "texts": ["#title", "#facts"],
        }]}),
    );
    let result = &report["pages"][0];
    // No console error or warning, no request, offline.
    assert_quiet("the long song's page", &result["log"]);
    // The pose at a song time is the file's.
    for seek in result["seeks"].as_array().unwrap() {
        let (bones, joints) = pose_error(&dance, seek);
        println!(
            "t = {:.2} s: bones within {:.3} mm, joints within {:.3} mm",
            seek["t"],
            bones * 1000.0,
            joints * 1000.0
        );
        assert!(
            (seek["time"].as_f64().unwrap() - seek["t"].as_f64().unwrap()).abs() < 1e-3,
            "the song's clock went to {}",
            seek["time"]
        );
        assert!(
            bones < CM && joints < CM,
            "at {}: {bones} m, {joints} m",
            seek["t"]
        );
        assert_eq!(seek["bones"].as_object().unwrap().len(), BONE_COUNT);
    }
    // After 5 s of real playing, the animation's time is the song's.
    let play = &result["play"];
    let song_time = play["song"].as_f64().unwrap();
    let animation = play["animation"].as_f64().unwrap();
    let played = song_time - play["fromTime"].as_f64().unwrap();
    let frame = 1.0 / f64::from(dance.clip.fps);
    println!(
        "played {:.3} s of song in {:.3} s: animation {animation:.4} s, song {song_time:.4} s (off by {:.1} ms)",
        played,
        play["wall"],
        (song_time - dance.meta.audio_offset - animation).abs() * 1000.0
    );
    assert!(played > 4.5, "the song played only {played} s");
    assert!(
        (song_time - dance.meta.audio_offset - animation).abs() <= frame,
        "animation {animation} s against song {song_time} s"
    );
    // What the page says about the dance.
    let facts = result["texts"]["#facts"].as_str().unwrap();
    assert!(facts.contains(dance.style.name()), "{facts}");
    assert!(
        facts.contains(&format!("{:.1} BPM", dance.tempo)),
        "{facts}"
    );
    assert_eq!(
        result["info"]["bars"]["beats_per_bar"],
        dance.bars.beats_per_bar
    );
}

#[test]
fn an_excerpts_page_starts_where_its_dance_does_and_offers_its_files() {
    let dir = common::scratch("web-excerpt");
    let song = support::repo().join("assets/demo.ogg");
    let options = Options {
        start: 8.0,
        duration: Some(16.0),
        ..Options::default()
    };
    let (dance, page) = page_of(&song, &options, &dir, "excerpt");
    let (early, late) = (10.0, 14.0);
    let shots = [dir.join("early.png"), dir.join("late.png")];
    let report = run_plan(
        &dir,
        json!({"pages": [{
            "name": "excerpt",
            "file": page,
            // Song time 18 s is the dance's frame 250.
            "seek": [8.0, 18.0, 23.96],
            "bvh": true,
            "downloads": [{"ext": ".glb", "file": dir.join("downloaded.glb")},
                          {"ext": ".bvh", "file": dir.join("downloaded.bvh")}],
            "controls": {"from": 10.0, "to": 20.0},
            "follow": false,
            "screenshots": [{"t": early, "file": shots[0]}, {"t": late, "file": shots[1]}],
        }]}),
    );
    let result = &report["pages"][0];
    assert_quiet("the excerpt's page", &result["log"]);
    for seek in result["seeks"].as_array().unwrap() {
        let (bones, joints) = pose_error(&dance, seek);
        assert!(
            bones < CM && joints < CM,
            "at {}: {bones} m, {joints} m",
            seek["t"]
        );
    }
    // Space plays and pauses, also right after a click on Play; the time
    // bar moves the song, and the picture and the clock follow it.
    let controls = &result["controls"];
    assert_eq!(controls["clicked"], true, "{controls}");
    assert_eq!(controls["spaced"], false, "Space did not pause: {controls}");
    assert_eq!(
        controls["spacedAgain"], true,
        "Space did not play: {controls}"
    );
    assert_eq!(controls["paused"], true, "{controls}");
    let scrubbed = &controls["scrubbed"];
    assert!(
        (scrubbed["song"].as_f64().unwrap() - 20.0).abs() < 0.05,
        "{controls}"
    );
    assert!(
        (scrubbed["animation"].as_f64().unwrap() - (20.0 - dance.meta.audio_offset)).abs() < 0.05,
        "{controls}"
    );
    assert_eq!(controls["shown"], "0:20.0 / 0:24.0");
    // The downloads are the dance's own files: the .glb byte for byte, the
    // .bvh the page makes from it as dance2gltf's writer does.
    let glb = export::gltf::glb(&dance.armature, &dance.clip, &dance.meta).unwrap();
    assert_eq!(std::fs::read(dir.join("downloaded.glb")).unwrap(), glb);
    assert_eq!(result["downloads"][0]["suggested"], "excerpt.glb");
    assert_eq!(result["downloads"][1]["suggested"], "excerpt.bvh");
    let ours = export::bvh::to_string(&dance.armature, &dance.clip).unwrap();
    let theirs = std::fs::read_to_string(dir.join("downloaded.bvh")).unwrap();
    assert_eq!(result["bvh"].as_str().unwrap(), theirs);
    let worst = bvh_difference(&ours, &theirs);
    println!(
        "the page's BVH against dance2gltf's: offsets and positions within {:.2e} cm, rotations within {:.2e} (matrix entries)",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-3 && worst.1 < 1e-5, "{worst:?}");

    // The two screenshots differ where the dancer is.
    let changed = screenshot_change(&shots, &result["screens"]);
    println!(
        "screenshots at {early} s and {late} s: {:.1} % of the view changed, {:.1} % of that where the dancer is",
        changed.0 * 100.0,
        changed.1 * 100.0
    );
    assert!(changed.0 > 0.005, "the pictures hardly differ: {changed:?}");
    assert!(
        changed.1 > 0.9,
        "the pictures differ away from the dancer: {changed:?}"
    );
    // The README's picture is this test's (DANCE2GLTF_PICTURE=docs/page.png).
    if let Some(out) = std::env::var_os("DANCE2GLTF_PICTURE") {
        std::fs::copy(&shots[1], out).unwrap();
    }
}

/// How two screenshots differ: the share of the view's pixels that changed,
/// and the share of those inside the boxes the dancer's bones cover in
/// either (each grown by a quarter of its size, for the hands' and feet's
/// ends, the shadow and the foot marks).
fn screenshot_change(shots: &[PathBuf; 2], screens: &Value) -> (f64, f64) {
    let (a, w, h) = read_png(&shots[0]);
    let (b, w2, h2) = read_png(&shots[1]);
    assert_eq!((w, h), (w2, h2));
    let canvas = &screens[0]["canvas"];
    let num = |v: &Value| v.as_f64().unwrap();
    let view = (
        num(&canvas["left"]),
        num(&canvas["top"]),
        num(&canvas["left"]) + num(&canvas["width"]),
        num(&canvas["top"]) + num(&canvas["height"]),
    );
    let boxes: Vec<(f64, f64, f64, f64)> = screens
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let (l, t, r, btm) = (
                num(&s["left"]),
                num(&s["top"]),
                num(&s["right"]),
                num(&s["bottom"]),
            );
            let (gx, gy) = (0.25 * (r - l), 0.25 * (btm - t));
            (l - gx, t - gy, r + gx, btm + gy)
        })
        .collect();
    let (mut all, mut changed, mut inside) = (0usize, 0usize, 0usize);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
            if fx < view.0 || fx > view.2 || fy < view.1 || fy > view.3 {
                continue;
            }
            // Not the title over the view.
            all += 1;
            let i = 4 * (y * w as usize + x);
            let d: i32 = (0..3)
                .map(|c| (a[i + c] as i32 - b[i + c] as i32).abs())
                .sum();
            if d > 24 {
                changed += 1;
                if boxes
                    .iter()
                    .any(|&(l, t, r, btm)| fx >= l && fx <= r && fy >= t && fy <= btm)
                {
                    inside += 1;
                }
            }
        }
    }
    (
        changed as f64 / all as f64,
        inside as f64 / changed.max(1) as f64,
    )
}

/// The largest differences between two BVH texts of the same skeleton:
/// (offsets and root positions, cm; rotations as the entries of their
/// matrices, since near 90 degrees of X two sets of Z, X, Y angles far
/// apart turn alike). Panics when they differ in their joints or frames.
fn bvh_difference(a: &str, b: &str) -> (f64, f64) {
    let (ha, ma) = a.split_once("MOTION\n").unwrap();
    let (hb, mb) = b.split_once("MOTION\n").unwrap();
    let words = |s: &str| s.split_whitespace().map(str::to_string).collect::<Vec<_>>();
    let (wa, wb) = (words(ha), words(hb));
    assert_eq!(wa.len(), wb.len(), "the hierarchies differ");
    let mut worst_position = 0.0f64;
    for (x, y) in wa.iter().zip(&wb) {
        match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(x), Ok(y)) => worst_position = worst_position.max((x - y).abs()),
            _ => assert_eq!(x, y, "the hierarchies differ"),
        }
    }
    let (la, lb): (Vec<&str>, Vec<&str>) = (ma.lines().collect(), mb.lines().collect());
    assert_eq!(la.len(), lb.len(), "the frames differ");
    assert_eq!(la[..2], lb[..2], "the frame count or time differs");
    let mut worst_rotation = 0.0f64;
    for (x, y) in la[2..].iter().zip(&lb[2..]) {
        let parse = |l: &str| {
            l.split(' ')
                .map(|v| v.parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        };
        let (x, y) = (parse(x), parse(y));
        assert_eq!(x.len(), y.len());
        for k in 0..3 {
            worst_position = worst_position.max((x[k] - y[k]).abs());
        }
        for j in (3..x.len()).step_by(3) {
            let m = |v: &[f64]| {
                let r = |axis: Vec3, deg: f64| {
                    glam::DQuat::from_axis_angle(axis.as_dvec3(), deg.to_radians())
                };
                glam::DMat3::from_quat(r(Vec3::Z, v[0]) * r(Vec3::X, v[1]) * r(Vec3::Y, v[2]))
            };
            let d = m(&x[j..j + 3]) - m(&y[j..j + 3]);
            for c in [d.x_axis, d.y_axis, d.z_axis] {
                worst_rotation = worst_rotation.max(c.abs().max_element());
            }
        }
    }
    (worst_position, worst_rotation)
}

#[test]
fn a_songs_markup_is_shown_as_text_and_never_runs() {
    let dir = common::scratch("web-markup");
    let markup = "</script><img src=x onerror=alert(1)>";
    // A file name cannot hold '/': the rest of the markup goes in it.
    let name = "<img src=x onerror=alert(1)>";
    let song = dir.join(format!("{name}.wav"));
    let plain = dir.join("plain.wav");
    let tune = dance2gltf::audio::synth::Tune {
        seconds: 12.0,
        sample_rate: 22_050,
        ..Default::default()
    };
    common::write_tune(&plain, &tune, 1);
    std::fs::write(
        &song,
        with_info_tags(&std::fs::read(&plain).unwrap(), markup, markup),
    )
    .unwrap();
    // The song's WAV INFO tags are read as they are.
    let tags = dance2gltf::audio::tags::read(&song);
    assert_eq!(tags.title.as_deref(), Some(markup));
    assert_eq!(tags.artist.as_deref(), Some(markup));
    let (_, page) = page_of(&song, &Options::default(), &dir, "markup");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        !html.contains("<img"),
        "markup went into the page as markup"
    );
    let report = run_plan(
        &dir,
        json!({"pages": [{"name": "markup", "file": page, "texts": ["#title", "#subtitle"]}]}),
    );
    let result = &report["pages"][0];
    // No alert, no request for "x", no error: nothing of it ran.
    assert_quiet("the page of a song with markup", &result["log"]);
    assert_eq!(result["images"], 0);
    assert_eq!(result["texts"]["#title"], markup);
    let subtitle = result["texts"]["#subtitle"].as_str().unwrap();
    assert_eq!(subtitle, format!("{markup} · {name}.wav"));
}

/// A WAV file's bytes with a LIST INFO chunk (title and artist) before its
/// data chunk.
fn with_info_tags(wav: &[u8], title: &str, artist: &str) -> Vec<u8> {
    let mut info = b"INFO".to_vec();
    for (id, text) in [(b"INAM", title), (b"IART", artist)] {
        let mut value = text.as_bytes().to_vec();
        value.push(0);
        if value.len() % 2 == 1 {
            value.push(0);
        }
        info.extend_from_slice(id);
        info.extend_from_slice(&(value.len() as u32).to_le_bytes());
        info.extend_from_slice(&value);
    }
    let data = wav
        .windows(4)
        .position(|w| w == b"data")
        .expect("a data chunk");
    let mut out = wav[..data].to_vec();
    out.extend_from_slice(b"LIST");
    out.extend_from_slice(&(info.len() as u32).to_le_bytes());
    out.extend_from_slice(&info);
    out.extend_from_slice(&wav[data..]);
    let riff = (out.len() - 8) as u32;
    out[4..8].copy_from_slice(&riff.to_le_bytes());
    out
}

#[test]
fn three_js_loads_every_kind_of_file_we_write_without_a_warning() {
    let dir = common::scratch("web-loads");
    let song = support::repo().join("assets/demo.ogg");
    let options = Options {
        duration: Some(10.0),
        ..Options::default()
    };
    let dance = dance_song(&song, &options, &mut |_| {}).unwrap();
    for ext in ["glb", "gltf"] {
        let path = dir.join(format!("dance.{ext}"));
        assert_ne!(Format::from_path(&path).unwrap(), Format::Html);
        export::write_files(&dance.render(&path).unwrap()).unwrap();
    }
    let mut loads = vec![
        json!({"name": "our .glb", "main": "dance.glb", "files": {"dance.glb": dir.join("dance.glb")}}),
        json!({"name": "our .gltf with its .bin", "main": "dance.gltf",
         "files": {"dance.gltf": dir.join("dance.gltf"), "dance.bin": dir.join("dance.bin")}}),
    ];
    // For games: a loop, with a root bone and in place.
    for (name, options) in [
        (
            "a loop with a root bone",
            Options {
                loop_bars: Some(4),
                travel: dance2gltf::retarget::travel::Travel::Root,
                ..Options::default()
            },
        ),
        (
            "a dance in place",
            Options {
                travel: dance2gltf::retarget::travel::Travel::InPlace,
                ..options.clone()
            },
        ),
    ] {
        let game = dance_song(&song, &options, &mut |_| {}).unwrap();
        let path = dir.join(format!("{}.glb", name.replace(' ', "-")));
        export::write_files(&game.render(&path).unwrap()).unwrap();
        loads.push(json!({"name": name, "main": "game.glb", "files": {"game.glb": path}}));
    }
    // Characters of others with the dance added: their own animations and
    // ours.
    let mut own_clips = std::collections::BTreeMap::new();
    for rig in RIGS {
        let c = character::load(&common::rigs::rigs_dir().join(rig)).unwrap();
        let out = dir.join(format!("danced-{rig}"));
        export::write_files(&dance.render_on(&c, &out).unwrap()).unwrap();
        let name = format!("the character {rig}");
        own_clips.insert(
            name.clone(),
            c.document.json["animations"].as_array().map_or(0, Vec::len),
        );
        loads.push(json!({"name": name, "main": "danced.glb", "files": {"danced.glb": out}}));
    }
    let report = run_plan(&dir, json!({ "loads": loads }));
    for load in report["loads"].as_array().unwrap() {
        let name = load["name"].as_str().unwrap();
        assert_quiet(name, &load["log"]);
        let result = &load["result"];
        println!("{name}: {result}");
        assert!(result["skinned"].as_u64().unwrap() >= 1, "{name}: {result}");
        assert!(
            !result["clips"].as_array().unwrap().is_empty(),
            "{name}: {result}"
        );
        if name.starts_with("our") {
            assert_eq!(result["bones"], BONE_COUNT);
            let clips = result["clips"].as_array().unwrap();
            assert_eq!(clips.len(), 1);
            assert_eq!(clips[0]["tracks"], BONE_COUNT + 1);
            let material = &result["materials"][0];
            assert_eq!(material["name"], "Mannequin");
            assert_eq!(material["metalness"], 0.0);
        }
        if let Some(&own) = own_clips.get(name) {
            let clips = result["clips"].as_array().unwrap();
            assert_eq!(clips.len(), own + 1, "{name}: {result}");
        }
        if name == "a loop with a root bone" {
            assert_eq!(
                result["bones"],
                BONE_COUNT + 1,
                "{name}: the root is a bone"
            );
            assert_eq!(
                result["clips"][0]["tracks"],
                BONE_COUNT + 3,
                "{name}: {result}"
            );
            assert!(
                result["clips"][0]["name"]
                    .as_str()
                    .unwrap()
                    .ends_with("-loop")
            );
        }
    }
}

/// The shared rigs: characters this project did not make.
const RIGS: [&str; 2] = ["RobotExpressive.glb", "godot-platformer-robot.glb"];

/// VRM 0.x and 1.0 avatars made from RobotExpressive in `dir` (a humanoid
/// table added to its JSON), named `robot-V0.vrm` and `robot-V1.vrm`.
fn robot_avatars(dir: &Path) -> Vec<(String, PathBuf)> {
    let robot = common::rigs::rigs_dir().join("RobotExpressive.glb");
    [common::rigs::VrmVersion::V0, common::rigs::VrmVersion::V1]
        .into_iter()
        .map(|version| {
            let name = format!("robot-{version:?}.vrm");
            let vrm = dir.join(&name);
            common::rigs::make_vrm(&robot, common::rigs::ROBOT_VRM, version, &vrm);
            (name, vrm)
        })
        .collect()
}

#[test]
fn a_character_dances_on_its_page() {
    let dir = common::scratch("web-character");
    let song = support::repo().join("assets/demo.ogg");
    let options = Options {
        duration: Some(12.0),
        ..Options::default()
    };
    let dance = dance_song(&song, &options, &mut |_| {}).unwrap();
    let rigs_dir = common::rigs::rigs_dir();
    let mut files: Vec<(String, PathBuf)> = RIGS
        .iter()
        .map(|r| (r.to_string(), rigs_dir.join(r)))
        .collect();
    // VRM avatars, on which three-vrm plays the dance as a VRM Animation.
    files.extend(robot_avatars(&dir));
    // A VRM 0.x avatar as UniVRM writes one: its expressions, and lookAt
    // degree maps with curves of their own (which three-vrm does not play).
    let v0 = dir.join("robot-V0.vrm");
    let (mut json, bin) = common::rigs::split_glb(&std::fs::read(&v0).unwrap());
    let head = common::rigs::joint_named(&json, "Head");
    let map = json!({"curve": [0, 0, 0, 1, 0.5, 0.5, 0.5, 0], "xRange": 90, "yRange": 10});
    json["extensions"]["VRM"]["firstPerson"] = json!({
        "firstPersonBone": head,
        "firstPersonBoneOffset": {"x": 0, "y": 0.06, "z": 0},
        "lookAtTypeName": "Bone",
        "lookAtHorizontalInner": map, "lookAtHorizontalOuter": map,
        "lookAtVerticalDown": map, "lookAtVerticalUp": map,
    });
    json["extensions"]["VRM"]["blendShapeMaster"] = json!({"blendShapeGroups": []});
    std::fs::write(&v0, common::rigs::join_glb(&json, &bin)).unwrap();
    let mut pages = Vec::new();
    for (rig, file) in &files {
        let c = character::load(file).unwrap();
        let page = dir.join(format!("{rig}.html"));
        export::write_files(&dance.render_on(&c, &page).unwrap()).unwrap();
        let html = std::fs::read_to_string(&page).unwrap();
        assert_eq!(
            html.contains("id=\"d2g-animation\""),
            c.is_avatar(),
            "{rig}: a VRM Animation is embedded for an avatar, and only for one"
        );
        pages.push(json!({"name": rig, "file": page, "seek": [2.0, 8.0]}));
    }
    let report = run_plan(&dir, json!({ "pages": pages }));
    let names = files.iter().map(|(n, _)| n.as_str());
    for (rig, result) in names.zip(report["pages"].as_array().unwrap()) {
        assert_quiet(rig, &result["log"]);
        // The dance plays, not the character's own animations: the pose
        // changes from one time to another.
        let clip = &result["info"]["clip"];
        assert_eq!(clip, dance.meta.name.as_deref().unwrap_or("dance"), "{rig}");
        let seeks = result["seeks"].as_array().unwrap();
        let (a, b) = (&seeks[0]["bones"], &seeks[1]["bones"]);
        let moved = a
            .as_object()
            .unwrap()
            .keys()
            .filter(|name| b.get(name.as_str()).is_some())
            .map(|name| bone(a, name).0.distance(bone(b, name).0))
            .fold(0.0f32, f32::max);
        println!("{rig}: a bone moved {moved:.3} between the two times");
        assert!(
            moved > 0.05,
            "{rig}: the character does not dance ({moved})"
        );
    }
}

/// The dance's pose at animation time `t` (s), between its keys as the
/// page's glTF player interpolates them: the root's position linearly,
/// each bone's rotation by slerp.
fn pose_at(dance: &Dance, t: f64) -> dance2gltf::skeleton::Pose {
    let clip = &dance.clip;
    let x = (t * f64::from(clip.fps)).clamp(0.0, (clip.poses.len() - 1) as f64);
    let (i, f) = (x.floor() as usize, (x - x.floor()) as f32);
    let (a, b) = (clip.poses[i], clip.poses[(i + 1).min(clip.poses.len() - 1)]);
    dance2gltf::skeleton::Pose {
        root: a.root.lerp(b.root, f),
        rotations: std::array::from_fn(|k| a.rotations[k].slerp(b.rotations[k], f)),
    }
}

/// The largest distance (m) between the page's bones and the dance's pose.
fn bones_off(dance: &Dance, bones: &Value, pose: &dance2gltf::skeleton::Pose) -> f32 {
    let ours = dance.armature.pose_globals(pose);
    Bone::ALL
        .into_iter()
        .map(|b| bone(bones, b.name()).0.distance(ours[b.index()].position))
        .fold(0.0, f32::max)
}

#[test]
fn a_loops_page_plays_it_round_and_round_with_its_music() {
    let dir = common::scratch("web-loop");
    let song = support::repo().join("assets/demo.ogg");
    let options = Options {
        loop_bars: Some(2),
        ..Options::default()
    };
    let (dance, page) = page_of(&song, &options, &dir, "loop");
    let seconds = dance.looped.as_ref().unwrap().seconds;
    let frame = 1.0 / f64::from(dance.clip.fps);
    let report = run_plan(
        &dir,
        json!({"pages": [{
            "name": "loop",
            "file": page,
            "seek": [0.0, seconds / 2.0, seconds],
            "rounds": 3.0 * seconds + 0.5,
        }]}),
    );
    let result = &report["pages"][0];
    assert_quiet("the loop's page", &result["log"]);
    assert_eq!(result["info"]["looped"], true);
    // The end of the loop is its first frame again.
    let seeks = result["seeks"].as_array().unwrap();
    let first = pose_at(&dance, 0.0);
    for seek in [&seeks[0], &seeks[2]] {
        let off = bones_off(&dance, &seek["bones"], &first);
        println!(
            "at {} s the bones are within {:.4} mm of the first frame's",
            seek["t"],
            off * 1000.0
        );
        assert!(
            off < 1e-3,
            "at {} s: {off} m from the first frame",
            seek["t"]
        );
    }
    // Played for three rounds and a bit: the music and the animation wrap
    // together, the pose at each wrap is the file's, and at every frame
    // the two clocks are within a frame of each other.
    let rounds = &result["rounds"];
    let wraps = rounds["wraps"].as_array().unwrap();
    assert!(
        wraps.len() >= 3,
        "{} wraps in {} s",
        wraps.len(),
        3.0 * seconds + 0.5
    );
    // Each wrap goes round to the start: from the frame drawn before it to
    // the one after, the animation advanced as far as the music did (in real
    // time the two frames may be far apart on a busy machine).
    let frames = rounds["frames"].as_array().unwrap();
    let clocks = |f: &Value| {
        (
            f["song"].as_f64().unwrap(),
            f["animation"].as_f64().unwrap(),
        )
    };
    for pair in frames.windows(2) {
        let ((s0, a0), (s1, a1)) = (clocks(&pair[0]), clocks(&pair[1]));
        // A wrap, not a clock's rounding near the start.
        if a0 - a1 > seconds / 2.0 {
            let advanced = (seconds - a0) + a1;
            let song_advanced = (s1 - s0).rem_euclid(seconds);
            assert!(
                (advanced - song_advanced).abs() <= frame,
                "the animation went from {a0} s round to {a1} s as the music went {song_advanced} s"
            );
        }
    }
    for wrap in wraps {
        let t = wrap["animation"].as_f64().unwrap();
        let off = bones_off(&dance, &wrap["bones"], &pose_at(&dance, t));
        println!(
            "wrapped to {t:.4} s (the song at {:.4} s): the bones within {:.4} mm",
            wrap["song"],
            off * 1000.0
        );
        assert!(
            off < 1e-3,
            "at the wrap to {t} s: {off} m off the file's pose"
        );
    }
    let mut song_wraps = 0;
    let mut worst = 0.0f64;
    let mut previous = 0.0;
    for f in rounds["frames"].as_array().unwrap() {
        let (song, animation) = (
            f["song"].as_f64().unwrap(),
            f["animation"].as_f64().unwrap(),
        );
        if song < previous {
            song_wraps += 1;
        }
        previous = song;
        // Round the loop: 0.01 s before the end is 0.01 s before 0.
        let d = (song - animation).rem_euclid(seconds);
        worst = worst.max(d.min(seconds - d));
    }
    println!(
        "the music wrapped {song_wraps} times; the clocks at most {:.1} ms apart",
        worst * 1000.0
    );
    assert!(song_wraps >= 3, "the music wrapped {song_wraps} times");
    assert!(
        worst <= frame,
        "the music and the animation {worst} s apart"
    );
}

#[test]
fn a_plans_page_shows_its_bars_and_which_were_danced_again() {
    let dir = common::scratch("web-plan");
    let song = support::repo().join("assets/demo.ogg");
    let dance = dance_song(&song, &Options::default(), &mut |_| {}).unwrap();
    let mut plan = dance.plan.clone().expect("a plan");
    dance2gltf::choreo::plan::mark_again(&mut plan.bars, 5..=6).unwrap();
    let options = Options {
        plan: Some(plan.clone()),
        seed: 1,
        ..Options::default()
    };
    let (again, page) = page_of(&song, &options, &dir, "again");
    assert_eq!(again.redanced, [5, 6]);
    // Inside bar 5, the strip marks it.
    let in_fifth =
        (plan.bars[4].beats[0] + plan.bars[4].beats[1]) / 2.0 / dance2gltf::features::FPS;
    let report = run_plan(
        &dir,
        json!({"pages": [{
            "name": "again",
            "file": page,
            "seek": [in_fifth],
            "texts": ["#strip-legend", "#strip .on"],
        }]}),
    );
    let result = &report["pages"][0];
    assert_quiet("the plan's page", &result["log"]);
    let kept = plan.bars.len() - 2;
    assert_eq!(
        result["texts"]["#strip-legend"],
        format!("bars 5-6 danced again, {kept} kept")
    );
    assert_eq!(result["texts"]["#strip .on"], "5");
    let bars = result["info"]["plan_bars"].as_array().unwrap();
    assert_eq!(bars.len(), plan.bars.len());
    let marked: Vec<u64> = bars
        .iter()
        .filter(|b| b["again"] == true)
        .map(|b| b["bar"].as_u64().unwrap())
        .collect();
    assert_eq!(marked, [5, 6]);
    println!(
        "the strip: {} bars, {}",
        bars.len(),
        result["texts"]["#strip-legend"]
    );
}

#[test]
fn the_camera_starts_in_front_of_every_character() {
    // The shared rigs, VRM avatars made from one, our mannequin, two
    // characters that do not face +Z in their files (the Godot robot turned
    // to face +X, and saved in a pose: its hips turned 40 degrees, its skin
    // bound as it was), and an FBX character.
    let dir = common::scratch("web-facing");
    let song = support::repo().join("assets/demo.ogg");
    let options = Options {
        duration: Some(8.0),
        ..Options::default()
    };
    let dance = dance_song(&song, &options, &mut |_| {}).unwrap();
    let rigs_dir = common::rigs::rigs_dir();
    let mut files: Vec<(String, Option<PathBuf>)> = vec![("mannequin".into(), None)];
    files.extend(RIGS.iter().map(|r| (r.to_string(), Some(rigs_dir.join(r)))));
    files.extend(robot_avatars(&dir).into_iter().map(|(n, f)| (n, Some(f))));
    let (json, bin) = common::rigs::split_glb(
        &std::fs::read(rigs_dir.join("godot-platformer-robot.glb")).unwrap(),
    );
    let turned = |json: &Value, node: usize, by: glam::Quat| {
        let mut json = json.clone();
        let r = &json["nodes"][node]["rotation"];
        let q = if r.is_array() {
            glam::Quat::from_array(std::array::from_fn(|k| r[k].as_f64().unwrap() as f32))
        } else {
            glam::Quat::IDENTITY
        };
        json["nodes"][node]["rotation"] = json!((by * q).normalize().to_array());
        json
    };
    // Every root of the scene turned: the whole character faces +X.
    let mut sideways = json.clone();
    for root in json["scenes"][0]["nodes"].as_array().unwrap() {
        let n = root.as_u64().unwrap() as usize;
        sideways = turned(
            &sideways,
            n,
            glam::Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
        );
    }
    let side_file = dir.join("robot-facing-x.glb");
    std::fs::write(&side_file, common::rigs::join_glb(&sideways, &bin)).unwrap();
    files.push(("Godot robot facing +X".into(), Some(side_file)));
    let hips = common::rigs::joint_named(&json, "hip");
    let posed = turned(&json, hips, glam::Quat::from_rotation_y(40f32.to_radians()));
    let posed_file = dir.join("robot-posed.glb");
    std::fs::write(&posed_file, common::rigs::join_glb(&posed, &bin)).unwrap();
    files.push(("Godot robot saved in a pose".into(), Some(posed_file)));
    // And one from an FBX file, as Blender exports it (tests/setup/fbx_rigs.sh).
    let fbx = std::env::var_os("DANCE2GLTF_FBX_RIGS")
        .map(PathBuf::from)
        .expect(
            "DANCE2GLTF_FBX_RIGS is not set: run tests/setup/fbx_rigs.sh and export what it prints",
        );
    files.push((
        "RobotExpressive FBX".into(),
        Some(fbx.join("RobotExpressive-default.fbx")),
    ));

    let mut pages = Vec::new();
    let mut legs = Vec::new();
    for (name, file) in &files {
        let page = dir.join(format!("{}.html", name.replace(' ', "-")));
        let c = file.as_ref().map(|f| character::load(f).unwrap());
        let files = match &c {
            Some(c) => dance.render_on(c, &page).unwrap(),
            None => dance.render(&page).unwrap(),
        };
        export::write_files(&files).unwrap();
        // The nodes of the hips and thighs, which tell which way it faces.
        legs.push(c.map(|c| {
            let b = |bone: Bone| c.humanoid.bones[bone.index()].unwrap();
            (b(Bone::Hips), b(Bone::LeftUpLeg), b(Bone::RightUpLeg))
        }));
        pages.push(json!({"name": name, "file": page, "camera": true}));
    }
    let report = run_plan(&dir, json!({ "pages": pages }));
    for (((name, _), result), legs) in files
        .iter()
        .zip(report["pages"].as_array().unwrap())
        .zip(&legs)
    {
        assert_quiet(name, &result["log"]);
        let cam = &result["camera"];
        let v = |a: &Value| {
            Vec3::new(
                a[0].as_f64().unwrap() as f32,
                a[1].as_f64().unwrap() as f32,
                a[2].as_f64().unwrap() as f32,
            )
        };
        let bones = cam["bones"].as_object().unwrap();
        // A bone by its glTF node, or by our name on our mannequin.
        let at = |node: usize, ours: &str| -> Vec3 {
            bones
                .values()
                .find(|b| b["node"].as_u64() == Some(node as u64))
                .or_else(|| bones.get(ours))
                .map(|b| v(&b["position"]))
                .unwrap_or_else(|| panic!("{name}: no bone for node {node} ({ours})"))
        };
        let (h, l, r) = legs.unwrap_or((usize::MAX, usize::MAX, usize::MAX));
        let (hips, left, right) = (at(h, "Hips"), at(l, "LeftUpLeg"), at(r, "RightUpLeg"));
        // Facing: the left hip's side crossed with up, on the floor.
        let forward = (left - right).cross(Vec3::Y).with_y(0.0).normalize();
        let to_camera = (v(&cam["position"]) - hips).with_y(0.0).normalize();
        let degrees = forward.dot(to_camera).clamp(-1.0, 1.0).acos().to_degrees();
        println!("{name}: the camera {degrees:.1} deg off the character's front");
        assert!(
            degrees < 30.0,
            "{name}: the camera is {degrees} deg off its front"
        );
    }
}

#[test]
fn another_tools_vrm_animations_play_as_three_vrm_plays_them() {
    // VRM Animations from elsewhere, three-vrm's own sample (no
    // upperChest; fingers, an expression and lookAt, which we leave out)
    // and a scripted one (no upperChest, shoulders or toes; fingers, two
    // expressions and lookAt; its hips sway in place), and ours, each on a VRM 1.0 avatar in a T-pose (our mannequin with a
    // VRM table): `dance2gltf retarget` against three-vrm playing the same
    // file on the same avatar in Chromium, at the files' keys. The hips:
    // three-vrm scales their path by the hips' heights, we by the legs'
    // lengths (so that held feet stay held), which differ where the two
    // bodies' proportions do, by the ratio times how far the hips go:
    // three-vrm's sample does not move them, the scripted one sways them in
    // place (within 1 cm asked), ours travels the floor (not asked).
    use dance2gltf::export::html::{self, Embed, Info, Page};
    use dance2gltf::retarget::{onto, played};
    let dir = common::scratch("web-vrma");
    let mannequin = dir.join("mannequin.glb");
    common::rigs::write_mannequin(&mannequin);
    let table: Vec<(&str, &str)> = Bone::ALL
        .iter()
        .map(|&b| (dance2gltf::skeleton::names::vrm(b), b.name()))
        .collect();
    let avatar_file = dir.join("avatar.vrm");
    common::rigs::make_vrm(
        &mannequin,
        &table,
        common::rigs::VrmVersion::V1,
        &avatar_file,
    );
    let avatar = character::load(&avatar_file).unwrap();

    let ours = dir.join("ours.vrma");
    let options = Options {
        duration: Some(6.0),
        ..Options::default()
    };
    let dance = dance_song(
        &support::repo().join("assets/demo.ogg"),
        &options,
        &mut |_| {},
    )
    .unwrap();
    export::write_files(&dance.render(&ours).unwrap()).unwrap();
    let scripted = dir.join("scripted.vrma");
    common::rigs::scripted_vrma(&scripted, 4.0, 30.0);
    let vrmas = [
        (
            "three-vrm's test.vrma",
            support::repo().join("tests/setup/three-vrm-test.vrma"),
        ),
        ("a scripted VRMA", scripted.clone()),
        ("ours", ours.clone()),
    ];

    let avatar_bytes = std::fs::read(&avatar_file).unwrap();
    let mut pages = Vec::new();
    let mut danced = Vec::new();
    for (k, (label, file)) in vrmas.iter().enumerate() {
        let c = character::load(file).unwrap();
        let p = played::read(&c).unwrap_or_else(|e| panic!("{label}: {e}"));
        let clip = onto::retarget(
            &p.armature,
            &p.clip,
            p.contacts.as_ref(),
            &avatar.rig,
            &avatar.humanoid,
            p.follow(),
        );
        let name = p.name.clone().unwrap_or_else(|| "dance".into());
        let out = dir.join(format!("danced-{k}.vrm"));
        std::fs::write(
            &out,
            export::character::glb(&avatar.document, &clip, &name, None).unwrap(),
        )
        .unwrap();
        let info = Info {
            clip: Some(name.clone()),
            fps: p.clip.fps,
            hips: avatar.humanoid.bones[Bone::Hips.index()],
            facing: Some([0.0, 0.0, 1.0]),
            ..Info::default()
        };
        let vrma = std::fs::read(file).unwrap();
        let page = html::page(&Page {
            info: &info,
            model: Embed {
                name: "avatar.vrm",
                media_type: "model/gltf-binary",
                bytes: &avatar_bytes,
            },
            animation: Some(Embed {
                name: "dance.vrma",
                media_type: "model/gltf-binary",
                bytes: &vrma,
            }),
            song: None,
        })
        .unwrap();
        let page_file = dir.join(format!("vrma-{k}.html"));
        std::fs::write(&page_file, page).unwrap();
        let frames = p.clip.poses.len();
        let keys: Vec<f64> = (0..frames)
            .step_by((frames / 6).max(1))
            .map(|f| f as f64 / f64::from(p.clip.fps))
            .collect();
        pages.push(json!({"name": label, "file": page_file, "seek": keys}));
        danced.push((out, name, p.clip.fps, p.left_out.clone(), p.derived.clone()));
    }
    let report = run_plan(&dir, json!({ "pages": pages }));
    let node = |b: Bone| avatar.humanoid.bones[b.index()].unwrap();
    for (((label, _), result), (out, name, fps, left_out, derived)) in vrmas
        .iter()
        .zip(report["pages"].as_array().unwrap())
        .zip(&danced)
    {
        assert_quiet(label, &result["log"]);
        let worlds = common::rigs::posed(out, name);
        let mut worst_deg = 0.0f32;
        let mut worst_hips = 0.0f32;
        for seek in result["seeks"].as_array().unwrap() {
            let t = seek["t"].as_f64().unwrap();
            let f = ((t * f64::from(*fps)).round() as usize).min(worlds.len() - 1);
            let page_at = |n: usize| -> Vec3 {
                let b = seek["bones"]
                    .as_object()
                    .unwrap()
                    .values()
                    .find(|b| b["node"].as_u64() == Some(n as u64));
                let p = &b.unwrap_or_else(|| panic!("{label}: no bone for node {n}"))["position"];
                Vec3::new(
                    p[0].as_f64().unwrap() as f32,
                    p[1].as_f64().unwrap() as f32,
                    p[2].as_f64().unwrap() as f32,
                )
            };
            let file_at = |n: usize| worlds[f][n].w_axis.truncate();
            for b in Bone::ALL {
                let Some(end) = b.children().next() else {
                    continue;
                };
                let (a, z) = (node(b), node(end));
                let theirs = (page_at(z) - page_at(a)).normalize();
                let mine = (file_at(z) - file_at(a)).normalize();
                let deg = theirs.dot(mine).clamp(-1.0, 1.0).acos().to_degrees();
                worst_deg = worst_deg.max(deg);
            }
            worst_hips =
                worst_hips.max(page_at(node(Bone::Hips)).distance(file_at(node(Bone::Hips))));
        }
        println!(
            "{label}: bones within {worst_deg:.2} deg of three-vrm's, hips within {:.2} cm; derived {derived:?}; left out {left_out:?}",
            worst_hips * 100.0
        );
        assert!(
            worst_deg <= 2.0,
            "{label}: a bone {worst_deg} deg from three-vrm's"
        );
        if *label != "ours" {
            assert!(
                worst_hips <= 0.01,
                "{label}: the hips {worst_hips} m from three-vrm's"
            );
            assert!(
                left_out.iter().any(|n| n.contains("finger")),
                "{left_out:?}"
            );
            assert!(left_out.iter().any(|n| n.contains("happy")), "{left_out:?}");
        }
        let optional: &[Bone] = match *label {
            "ours" => &[],
            "a scripted VRMA" => &[
                Bone::Spine2,
                Bone::LeftShoulder,
                Bone::RightShoulder,
                Bone::LeftToeBase,
                Bone::RightToeBase,
            ],
            _ => &[Bone::Spine2],
        };
        assert_eq!(derived, optional, "{label}");
    }
}
