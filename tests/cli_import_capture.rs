//! `dance2gltf import-capture`: dataset dances exported as BVH with our
//! writer come back through the importer onto the armature's joints; bad
//! captures each fail with one clear line and leave nothing behind.

mod common;

use std::path::{Path, PathBuf};

use dance2gltf::export::{self, Metadata};
use dance2gltf::motion::{self, Sequence};
use dance2gltf::retarget::{Armature, Motion, armature::DANCER_HEIGHT, plant_feet, solve};
use dance2gltf::skeleton::Clip;
use glam::Vec3;

use common::{dataset_dir, run_cli};

/// Captures across the styles (the validation dances and the tango).
const DANCES: [&str; 5] = [
    "DANCE_W_24",
    "DANCE_W_6",
    "DANCE_T_5",
    "DANCE_C_6",
    "DANCE_R_5",
];

/// A dataset dance retargeted as `export-dataset` does it: the armature,
/// the clip at `fps` (feet locked when `lock`) and the motion it was fitted
/// to (in the armature's axes, cm).
fn retarget(seq: &Sequence, fps: u32, lock: bool) -> (Armature, Clip, Motion) {
    let input = Motion::from_dataset(&seq.world_joints(), 25.0).facing_plus_z();
    let armature = Armature::fit(&input, DANCER_HEIGHT).unwrap();
    let clip = solve(&armature, &input).unwrap();
    let clip = export::resample::resample(&clip, fps as f32).unwrap();
    let clip = if lock {
        plant_feet(&armature, &clip).0
    } else {
        clip
    };
    (armature, clip, input)
}

/// Writes `<stem>.bvh` with our writer, the song beside it and a sidecar
/// placing the capture where the dataset has it.
fn write_capture(dir: &Path, stem: &str, seq: &Sequence, armature: &Armature, clip: &Clip) {
    let meta = Metadata {
        name: Some(seq.name.clone()),
        song: None,
        style: Some(seq.style.name().into()),
        audio_offset: seq.start_position as f64 / 25.0,
        contacts: None,
        root: None,
        plan: None,
    };
    export::write(&dir.join(format!("{stem}.bvh")), armature, clip, &meta).unwrap();
    std::fs::copy(&seq.audio, dir.join(format!("{stem}.mp3"))).unwrap();
    let sidecar = serde_json::json!({
        "style": seq.style.name(),
        "offset": seq.start_position as f64 / 25.0,
    });
    std::fs::write(dir.join(format!("{stem}.json")), sidecar.to_string()).unwrap();
}

/// A fresh scratch folder.
fn fresh(name: &str) -> PathBuf {
    let dir = common::scratch("capture").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The imported world joints (centre + skeleton) in the armature's axes:
/// X negated back, as `Motion::from_dataset` does.
fn imported(out: &Path, name: &str) -> (Sequence, Vec<[Vec3; 23]>) {
    let seq = motion::load_sequence(out, name).unwrap();
    let m = Motion::from_dataset(&seq.world_joints(), 25.0);
    (seq, m.frames)
}

/// Mean and largest distance over the 21 joints of every frame.
fn error(a: &[[Vec3; 23]], b: impl Fn(usize) -> [Vec3; 21]) -> (f32, f32) {
    error_of(a, b, &(0..21).collect::<Vec<_>>())
}

/// The joints that are bone heads or tails (all but the head markers and
/// the heels, which the importer places by rule).
const BONE_ENDS: [usize; 17] = [2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14, 15, 16, 17, 18, 20];

/// Mean and largest distance over some joints of every frame.
fn error_of(a: &[[Vec3; 23]], b: impl Fn(usize) -> [Vec3; 21], joints: &[usize]) -> (f32, f32) {
    let (mut sum, mut max, mut n) = (0.0f64, 0.0f32, 0usize);
    for (k, frame) in a.iter().enumerate() {
        let want = b(k);
        for &j in joints {
            let d = frame[j].distance(want[j]);
            sum += f64::from(d);
            max = max.max(d);
            n += 1;
        }
    }

    ((sum / n as f64) as f32, max)
}

/// Runs `import-capture` from `input` to `out` with `extra` options;
/// (exit code, stdout, stderr).
fn run_import(input: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "import-capture",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run_cli(Path::new("."), &args)
}

/// Runs `import-capture` from `input` to `out`, which must succeed; its
/// report.
fn import(input: &Path, out: &Path) -> String {
    let (code, stdout, stderr) = run_import(input, out, &[]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    stdout
}

fn armature_joints(armature: &Armature, clip: &Clip, k: usize) -> [Vec3; 21] {
    armature
        .marker_positions(&armature.pose_globals(&clip.poses[k]))
        .map(|p| p * 100.0)
}

#[test]
fn dataset_dances_come_back_onto_the_armature() {
    let data = dataset_dir();
    let input = fresh("round-trip-in");
    let out = fresh("round-trip-out");
    let mut exported = Vec::new();
    for name in DANCES {
        let seq = motion::load_sequence(&data, name).unwrap();
        let (armature, clip, motion) = retarget(&seq, 25, true);
        write_capture(&input, name, &seq, &armature, &clip);
        exported.push((seq, armature, clip, motion));
    }
    let stdout = import(&input, &out);
    println!("{stdout}");
    for (seq, armature, clip, motion) in &exported {
        let (back, joints) = imported(&out, &seq.name);
        assert_eq!(back.frames(), clip.poses.len(), "{}", seq.name);
        assert_eq!(back.start_position, seq.start_position, "{}", seq.name);
        assert_eq!(back.end_position, seq.start_position + clip.poses.len());
        assert_eq!(back.style, seq.style);
        let config: serde_json::Value = serde_json::from_slice(
            &std::fs::read(out.join(&seq.name).join("config.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(config["style"], seq.style.name());
        assert_eq!(config["beats_per_bar"], seq.beats_per_bar);
        assert_eq!(back.beats_per_bar, seq.beats_per_bar);
        let (mean, max) = error(&joints, |k| armature_joints(armature, clip, k));
        let (ends, ends_max) =
            error_of(&joints, |k| armature_joints(armature, clip, k), &BONE_ENDS);
        // The dataset's joints, as the armature is scaled (its 1.62 m).
        let scale = armature.scale * 100.0;
        let (mean_data, max_data) = error(&joints, |k| {
            std::array::from_fn(|j| motion.frames[k][j] * scale)
        });
        println!(
            "{}: {} frames; vs the exported armature's joints mean {mean:.3} cm, max {max:.2} cm (bone ends mean {ends:.4} cm, max {ends_max:.4} cm); vs the dataset's joints mean {mean_data:.2} cm, max {max_data:.2} cm",
            seq.name,
            joints.len()
        );
        assert!(
            ends_max <= 0.01,
            "{}: bone ends up to {ends_max} cm off",
            seq.name
        );
        assert!(
            mean <= 1.0,
            "{}: mean {mean} cm from the armature",
            seq.name
        );
        assert!(
            mean_data <= 5.0,
            "{}: mean {mean_data} cm from the dataset",
            seq.name
        );
    }
}

#[test]
fn a_60_fps_capture_is_resampled_to_25() {
    let data = dataset_dir();
    let input = fresh("fps-in");
    let out = fresh("fps-out");
    let seq = motion::load_sequence(&data, "DANCE_C_6").unwrap();
    // Unlocked, the 60 fps clip is the 25 fps one slerped, so at k / 25 it
    // is the 25 fps clip's frame k.
    let (armature, clip25, _) = retarget(&seq, 25, false);
    let clip60 = export::resample::resample(&clip25, 60.0).unwrap();
    write_capture(&input, "DANCE_C_6", &seq, &armature, &clip60);
    let stdout = import(&input, &out);
    assert!(stdout.contains("at 60.0000 fps"), "{stdout}");
    let (_, joints) = imported(&out, "DANCE_C_6");
    // Every k / 25 s up to the 60 fps clip's last frame (which falls short
    // of the 25 fps clip's last).
    let last60 = (clip60.poses.len() - 1) as f64 / 60.0;
    assert_eq!(joints.len(), (last60 * 25.0 + 1e-6).floor() as usize + 1);
    assert!(joints.len() + 1 >= clip25.poses.len());
    let (mean, max) = error(&joints, |k| armature_joints(&armature, &clip25, k));
    println!(
        "DANCE_C_6 at 60 fps -> {} frames at 25 fps: mean {mean:.3} cm, max {max:.2} cm from the armature",
        joints.len()
    );
    assert!(mean <= 1.0, "mean {mean} cm");
}

/// `text` with every OFFSET and the root's position channels multiplied by
/// `factor`.
fn scaled(text: &str, factor: f64) -> String {
    let mut out = String::new();
    let mut motion = false;
    let mut frame_time = false;
    for line in text.lines() {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix("OFFSET") {
            let v: Vec<String> = rest
                .split_whitespace()
                .map(|x| format!("{}", x.parse::<f64>().unwrap() * factor))
                .collect();
            out.push_str(&format!("OFFSET {}\n", v.join(" ")));
        } else if motion && frame_time {
            let mut v: Vec<String> = line.split_whitespace().map(str::to_string).collect();
            for x in v.iter_mut().take(3) {
                *x = format!("{}", x.parse::<f64>().unwrap() * factor);
            }
            out.push_str(&v.join(" "));
            out.push('\n');
        } else {
            motion |= t.starts_with("MOTION");
            frame_time |= t.starts_with("Frame Time");
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

#[test]
fn bad_captures_fail_one_line_each_and_leave_nothing() {
    let data = dataset_dir();
    let input = fresh("bad-in");
    let out = fresh("bad-out");
    let seq = motion::load_sequence(&data, "DANCE_W_24").unwrap();
    let (armature, clip, _) = retarget(&seq, 25, true);
    write_capture(&input, "good", &seq, &armature, &clip);
    let text = std::fs::read_to_string(input.join("good.bvh")).unwrap();
    let song = input.join("good.mp3");
    let add = |stem: &str, bvh: &str, with_song: bool| {
        std::fs::write(input.join(format!("{stem}.bvh")), bvh).unwrap();
        if with_song {
            std::fs::copy(&song, input.join(format!("{stem}.mp3"))).unwrap();
        }
    };
    add("truncated", &text[..text.len() * 2 / 3], true);
    add(
        "renamed",
        &text.replace("LeftForeArm", "LeftLowerArm"),
        true,
    );
    add("nosong", &text, false);
    add("giant", &scaled(&text, 25.0), true);
    add("sidecar", &text, true);
    std::fs::write(
        input.join("sidecar.json"),
        r#"{"style": "waltz", "tempo": 90}"#,
    )
    .unwrap();
    add("nostyle", &text, true);
    add("longer", &text, false);
    std::fs::write(input.join("longer.json"), r#"{"style": "waltz"}"#).unwrap();
    common::write_tune(
        &input.join("longer.wav"),
        &dance2gltf::audio::synth::Tune {
            seconds: 5.0,
            ..Default::default()
        },
        1,
    );

    let (code, stdout, stderr) = run_import(&input, &out, &[]);
    println!("{stdout}{stderr}");
    assert_eq!(code, 1);
    let line = |stem: &str| {
        let lines: Vec<&str> = stdout
            .lines()
            .filter(|l| l.contains(&format!(" {stem}.bvh")))
            .collect();
        assert_eq!(lines.len(), 1, "{stem}: {stdout}");
        lines[0].to_string()
    };
    assert!(
        line("good").starts_with("imported good.bvh -> good: 970 frames"),
        "{stdout}"
    );
    for (stem, want) in [
        ("truncated", "truncated motion"),
        (
            "renamed",
            "unknown skeleton: no bone for LeftForeArm (names known: Mixamo, CMU, Rigify, dance2gltf)",
        ),
        ("nosong", "no song beside it"),
        ("giant", "not 1.2-2.2 m tall in any unit"),
        ("sidecar", "unknown field `tempo`"),
        ("nostyle", "no style"),
        ("longer", "runs past the end of its song"),
    ] {
        let l = line(stem);
        assert!(l.starts_with(&format!("failed {stem}.bvh: ")), "{l}");
        assert!(l.contains(want), "{stem}: {l}");
    }
    assert!(
        line("truncated").contains("truncated.bvh:"),
        "names the line"
    );
    assert!(
        stdout.contains("imported 1 captures, skipped 0 (already there), failed 7"),
        "{stdout}"
    );
    assert!(stderr.contains("7 of 8 captures failed"), "{stderr}");
    let left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        left,
        vec!["good".to_string()],
        "only the good capture's folder"
    );
    let mut files: Vec<String> = std::fs::read_dir(out.join("good"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files, ["audio.mp3", "config.json", "skeletons.json"]);

    // Again: the good one is there and skipped; --force imports it again.
    let (code, stdout, _) = run_import(&input, &out, &[]);
    assert_eq!(code, 1);
    assert!(stdout.contains("skipped good.bvh: good exists"), "{stdout}");
    for stem in [
        "truncated",
        "renamed",
        "nosong",
        "giant",
        "sidecar",
        "longer",
    ] {
        std::fs::remove_file(input.join(format!("{stem}.bvh"))).unwrap();
    }
    let (code, stdout, stderr) = run_import(&input, &out, &["--force", "--style", "waltz"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("imported good.bvh"), "{stdout}");
    assert!(
        stdout.contains("imported nostyle.bvh"),
        "--style gives the style: {stdout}"
    );
}

#[test]
fn a_missing_or_empty_folder_is_one_error() {
    let empty = fresh("empty");
    let out = fresh("empty-out");
    for dir in [empty.join("missing"), empty.clone()] {
        let (code, stdout, stderr) = run_import(&dir, &out, &[]);
        assert_eq!(code, 1);
        assert!(stdout.is_empty(), "{stdout}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains("no such folder") || stderr.contains("no BVH files"),
            "{stderr}"
        );
    }
    // An output that cannot be a folder.
    let input = fresh("unwritable-in");
    std::fs::write(input.join("take.bvh"), "HIERARCHY\n").unwrap();
    let file = out.join("a file");
    std::fs::write(&file, "not a folder").unwrap();
    let (code, _, stderr) = run_import(&input, &file, &[]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("cannot make the output folder") && stderr.contains("a file"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}

/// A CMU-style BVH: CMU's names and hierarchy (LowerBack, hip joints,
/// finger bases, thumbs), Y up, in the CMU library's unit, at 120 fps, the
/// root walking along +Z with every joint at rest.
fn cmu_bvh(frames: usize) -> String {
    // (name, parent, offset); joints listed parents first.
    let mut joints: Vec<(String, Option<String>, [f64; 3])> = vec![
        ("Hips".into(), None, [0.0, 0.0, 0.0]),
        ("LowerBack".into(), Some("Hips".into()), [0.0, 0.0, 0.0]),
        ("Spine".into(), Some("LowerBack".into()), [0.0, 2.0, 0.0]),
        ("Spine1".into(), Some("Spine".into()), [0.0, 2.0, 0.0]),
        ("Neck".into(), Some("Spine1".into()), [0.0, 4.0, 0.0]),
        ("Neck1".into(), Some("Neck".into()), [0.0, 0.8, 0.0]),
        ("Head".into(), Some("Neck1".into()), [0.0, 0.8, 0.0]),
    ];
    for (side, s, short) in [("Left", 1.0, "L"), ("Right", -1.0, "R")] {
        let j = |n: &str| format!("{side}{n}");
        joints.extend([
            (
                format!("{short}HipJoint"),
                Some("Hips".into()),
                [0.0, 0.0, 0.0],
            ),
            (
                j("UpLeg"),
                Some(format!("{short}HipJoint")),
                [s * 1.6, -1.0, 0.0],
            ),
            (j("Leg"), Some(j("UpLeg")), [0.0, -7.3, 0.0]),
            (j("Foot"), Some(j("Leg")), [0.0, -7.3, 0.0]),
            (j("ToeBase"), Some(j("Foot")), [0.0, -1.3, 2.2]),
            (j("Shoulder"), Some("Spine1".into()), [s * 0.3, 3.6, 0.0]),
            (j("Arm"), Some(j("Shoulder")), [s * 2.8, 0.0, 0.0]),
            (j("ForeArm"), Some(j("Arm")), [s * 5.0, 0.0, 0.0]),
            (j("Hand"), Some(j("ForeArm")), [s * 4.4, 0.0, 0.0]),
            (j("FingerBase"), Some(j("Hand")), [s * 0.8, 0.0, 0.0]),
            (j("HandIndex1"), Some(j("FingerBase")), [s * 0.7, 0.0, 0.0]),
            (
                format!("{short}Thumb"),
                Some(j("Hand")),
                [s * 0.4, 0.0, 0.6],
            ),
        ]);
    }
    let children = |name: &str| -> Vec<usize> {
        (0..joints.len())
            .filter(|&k| joints[k].1.as_deref() == Some(name))
            .collect()
    };
    fn write(
        out: &mut String,
        joints: &[(String, Option<String>, [f64; 3])],
        children: &dyn Fn(&str) -> Vec<usize>,
        k: usize,
        order: &mut Vec<usize>,
    ) {
        let (name, parent, o) = &joints[k];
        order.push(k);
        let kind = if parent.is_none() { "ROOT" } else { "JOINT" };
        out.push_str(&format!(
            "{kind} {name}\n{{\nOFFSET {} {} {}\n",
            o[0], o[1], o[2]
        ));
        if parent.is_none() {
            out.push_str(
                "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n",
            );
        } else {
            out.push_str("CHANNELS 3 Zrotation Yrotation Xrotation\n");
        }
        let kids = children(name);
        if kids.is_empty() {
            out.push_str("End Site\n{\nOFFSET 0 1.0 0\n}\n");
        }
        for c in kids {
            write(out, joints, children, c, order);
        }
        out.push_str("}\n");
    }
    let mut text = String::from("HIERARCHY\n");
    let mut order = Vec::new();
    write(&mut text, &joints, &children, 0, &mut order);
    text.push_str(&format!("MOTION\nFrames: {frames}\nFrame Time: 0.008333\n"));
    for f in 0..frames {
        let mut row = vec![0.0, 17.0, f as f64 * 0.1, 0.0, 0.0, 0.0];
        row.extend(std::iter::repeat_n(0.0, 3 * (joints.len() - 1)));
        let row: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        text.push_str(&row.join(" "));
        text.push('\n');
    }
    text
}

#[test]
fn a_cmu_capture_in_cmu_units_at_120_fps() {
    let input = fresh("cmu-in");
    let out = fresh("cmu-out");
    std::fs::write(input.join("DANCE_R_901.bvh"), cmu_bvh(121)).unwrap();
    // The loader reads audio.mp3 only: an MP3 song from the dataset.
    std::fs::copy(
        common::dataset_song("DANCE_R_5"),
        input.join("DANCE_R_901.mp3"),
    )
    .unwrap();
    let (code, stdout, stderr) = run_import(&input, &out, &["--style", "rumba"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(
        stdout.contains(
            "121 frames at 120.0000 fps -> 26 at 25 fps, CMU names, unit CMU (in / 0.45), Y up"
        ),
        "{stdout}"
    );
    let (seq, joints) = imported(&out, "DANCE_R_901");
    assert_eq!(seq.frames(), 26);
    let unit = 2.54 / 0.45;
    // In the armature's axes (X negated back): the left knee at rest, the
    // root 17 units up and walking 0.1 units a 120 fps frame along +Z.
    for (k, frame) in joints.iter().enumerate() {
        let z = (k as f64 / 25.0 * 120.0 * 0.1) as f32;
        let knee = Vec3::new(1.6, 17.0 - 1.0 - 7.3, z) * unit as f32;
        assert!(
            frame[8].distance(knee) < 1e-3,
            "frame {k}: {} vs {knee}",
            frame[8]
        );
        // The hand ends at the finger base, not the thumb or the mean.
        let hand = Vec3::new(0.3 + 2.8 + 5.0 + 4.4 + 0.8, 17.0 + 4.0 + 3.6, z) * unit as f32;
        assert!(
            frame[6].distance(hand) < 1e-3,
            "frame {k}: {} vs {hand}",
            frame[6]
        );
    }
}
