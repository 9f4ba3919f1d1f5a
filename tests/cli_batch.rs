//! `dance2gltf batch`: a folder of songs to a folder of dances, with the
//! songs that fail reported and the rest danced, the summary table, resuming
//! (a second run skips what is there, `--force` redoes it, a killed run
//! leaves no partial file), the inputs it takes and its errors.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

use dance2gltf::audio::synth::Tune;

fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("dance2gltf")
}

/// Runs the binary in `dir` ([`common::run_cli`]).
fn run(dir: &Path, args: &[&str]) -> (i32, String, String) {
    common::run_cli(dir, args)
}

/// Writes a generated song of `seconds` at `bpm` (in 3/4 when `waltz`).
fn song(path: &Path, bpm: f64, seconds: f64, waltz: bool) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let tune = Tune {
        bpm,
        beats_per_bar: if waltz { 3 } else { 4 },
        seconds,
        sample_rate: 22_050,
    };
    common::write_tune(path, &tune, 1);
}

/// A music folder: six songs (two in a subfolder), an empty file and a
/// file of random bytes, both named as songs.
fn music(dir: &Path, seconds: f64) -> PathBuf {
    let music = dir.join("music");
    for (i, name) in [
        "a.wav",
        "b.wav",
        "c.wav",
        "d.wav",
        "live/e.wav",
        "live/f.wav",
    ]
    .iter()
    .enumerate()
    {
        song(
            &music.join(name),
            96.0 + 8.0 * i as f64,
            seconds,
            i % 3 == 0,
        );
    }
    std::fs::write(music.join("empty.mp3"), b"").unwrap();
    std::fs::write(music.join("live/noise.wav"), common::noise_bytes(7, 20_000)).unwrap();
    music
}

/// The summary table: one map of column to value per row, keyed by the
/// song's path.
fn summary(out: &Path) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(out.join("summary.csv")).expect("summary.csv");
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, dance2gltf::batch::COLUMNS);
    reader
        .records()
        .map(|r| {
            let row: BTreeMap<String, String> = header
                .iter()
                .cloned()
                .zip(r.unwrap().iter().map(String::from))
                .collect();
            (row["path"].clone(), row)
        })
        .collect()
}

/// Every file under `dir` (relative, sorted), none of them temporary.
fn files(dir: &Path) -> Vec<String> {
    let mut found: Vec<String> = walk(dir)
        .iter()
        .map(|p| p.strip_prefix(dir).unwrap().display().to_string())
        .collect();
    found.sort();
    assert!(
        found.iter().all(|n| !n.contains(".part")),
        "temporary files left: {found:?}"
    );
    found
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            out.extend(walk(&path));
        } else {
            out.push(path);
        }
    }
    out
}

fn modified(path: &Path) -> SystemTime {
    std::fs::metadata(path).unwrap().modified().unwrap()
}

const DANCES: [&str; 6] = [
    "a.glb",
    "b.glb",
    "c.glb",
    "d.glb",
    "live/e.glb",
    "live/f.glb",
];

#[test]
fn a_folder_of_songs_becomes_a_folder_of_dances_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    music(root, 8.0);
    let (code, stdout, stderr) = run(root, &["batch", "music", "-o", "out", "--jobs", "2"]);

    // Six dances, two failures with their reasons, a non-zero exit.
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stdout.contains("danced 6 songs, skipped 0 (already there), failed 2"),
        "{stdout}"
    );
    assert!(
        stderr.contains("2 of 8 songs failed (see out/summary.csv)"),
        "{stderr}"
    );
    let failures: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("dance2gltf: failed: "))
        .collect();
    assert_eq!(failures.len(), 2, "{stderr}");
    let mut expected: Vec<String> = DANCES.iter().map(|s| s.to_string()).collect();
    expected.extend([".dance2gltf-batch.lock".into(), "summary.csv".into()]);
    expected.sort();
    let out = root.join("out");
    assert_eq!(files(&out), expected);
    let rows = summary(&out);
    assert_eq!(rows.len(), 8);
    for (path, row) in &rows {
        let failed = path == "music/empty.mp3" || path == "music/live/noise.wav";
        assert_eq!(
            row["status"],
            if failed { "failed" } else { "done" },
            "{row:?}"
        );
        if failed {
            assert!(
                row["error"].starts_with(&row["path"]),
                "the reason names the song: {row:?}"
            );
            assert!(row["error"].len() > row["path"].len() + 5, "{row:?}");
            assert!(
                row["style"].is_empty()
                    && row["style_probability"].is_empty()
                    && row["frames"].is_empty(),
                "{row:?}"
            );
            continue;
        }
        assert!(row["error"].is_empty(), "{row:?}");
        assert_eq!(row["duration"], "8.0");
        assert_eq!(row["frames"], "201");
        assert!(
            dance2gltf::motion::Style::DATASET
                .iter()
                .any(|s| s.name() == row["style"]),
            "{row:?}"
        );
        let tempo: f64 = row["tempo"].parse().unwrap();
        assert!((80.0..200.0).contains(&tempo), "{row:?}");
        // `--style auto`: the classifier's probability of the style danced,
        // and the tempo it is danced at.
        let sure: f64 = row["style_probability"].parse().unwrap();
        assert!(sure > 0.0 && sure <= 1.0, "{row:?}");
        let danced: f64 = row["dance_tempo"].parse().unwrap();
        assert!((40.0..200.0).contains(&danced), "{row:?}");
        assert!(row["seconds"].parse::<f64>().unwrap() > 0.0, "{row:?}");
        // The dance is a whole glTF file of the song's length.
        let gltf = common::read_gltf(Path::new(&root.join(&row["output"])));
        assert_eq!(gltf.times.len(), 201);
        let name = Path::new(path).file_name().unwrap().to_str().unwrap();
        assert_eq!(gltf.extras["song"], name);
    }
    assert_eq!(
        rows["music/live/e.wav"]["output"], "out/live/e.glb",
        "folders are mirrored"
    );

    // A second run skips all six (their files untouched) and fails the
    // two again.
    let before: Vec<(Vec<u8>, SystemTime)> = DANCES
        .iter()
        .map(|d| (std::fs::read(out.join(d)).unwrap(), modified(&out.join(d))))
        .collect();
    let (code, stdout, _) = run(root, &["batch", "music", "-o", "out", "--jobs", "2"]);
    assert_eq!(code, 1);
    assert!(
        stdout.contains("danced 0 songs, skipped 6 (already there), failed 2"),
        "{stdout}"
    );
    let rows = summary(&out);
    assert_eq!(
        rows.values().filter(|r| r["status"] == "skipped").count(),
        6
    );
    for (d, (_, time)) in DANCES.iter().zip(&before) {
        assert_eq!(modified(&out.join(d)), *time, "{d} was rewritten");
    }

    // --force dances them again, to the same bytes; --json says so too.
    let (code, stdout, _) = run(root, &["batch", "music", "-o", "out", "--force", "--json"]);
    assert_eq!(code, 1);
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("JSON on stdout");
    assert_eq!(
        (
            json["danced"].as_u64(),
            json["skipped"].as_u64(),
            json["failed"].as_u64()
        ),
        (Some(6), Some(0), Some(2))
    );
    assert_eq!(json["songs"].as_array().unwrap().len(), 8);
    let failed: Vec<&serde_json::Value> = json["songs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["status"] == "failed")
        .collect();
    assert!(
        failed
            .iter()
            .all(|s| s["error"].as_str().is_some_and(|e| !e.is_empty()))
    );
    for (d, (bytes, time)) in DANCES.iter().zip(&before) {
        let path = out.join(d);
        assert_ne!(modified(&path), *time, "{d} was not redone");
        assert!(
            std::fs::read(&path).unwrap() == *bytes,
            "{d} differs when redone"
        );
    }
    assert_eq!(
        summary(&out)
            .values()
            .filter(|r| r["status"] == "done")
            .count(),
        6
    );
}

#[test]
fn a_dance_of_a_batch_is_the_dance_of_the_song_alone() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    song(&root.join("music/tune.wav"), 118.0, 8.0, false);
    for engine in ["choreo", "model"] {
        let options = ["--seed", "4", "--engine", engine, "--fps", "30", "--force"];
        let mut batch = vec!["batch", "music", "-o", "out", "--format", "gltf"];
        batch.extend(options);
        assert_eq!(run(root, &batch).0, 0);
        let mut single = vec!["music/tune.wav", "-o", "tune.gltf"];
        single.extend(options);
        assert_eq!(run(root, &single).0, 0);
        for ext in ["gltf", "bin"] {
            let a = std::fs::read(root.join("out/tune").with_extension(ext)).unwrap();
            let b = std::fs::read(root.join("tune").with_extension(ext)).unwrap();
            assert!(
                a == b,
                "{engine}: .{ext} of the batch differs from the song's alone"
            );
        }
    }
}

#[test]
fn a_batch_of_loops_is_the_loops_of_the_songs_alone_with_their_music() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    song(&root.join("music/tune.wav"), 118.0, 20.0, false);
    let options = ["--loop", "4", "--root-motion", "root"];
    let mut batch = vec!["batch", "music", "-o", "out"];
    batch.extend(options);
    let (code, _, stderr) = run(root, &batch);
    assert_eq!(code, 0, "{stderr}");
    let mut single = vec!["music/tune.wav", "-o", "tune.glb"];
    single.extend(options);
    assert_eq!(run(root, &single).0, 0);
    for ext in ["glb", "wav"] {
        let a = std::fs::read(root.join("out/tune").with_extension(ext)).unwrap();
        let b = std::fs::read(root.join("tune").with_extension(ext)).unwrap();
        assert!(a == b, ".{ext} of the batch differs from the song's alone");
    }
}

#[test]
fn a_batch_on_a_character_is_each_songs_dance_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    song(&root.join("music/tune.wav"), 118.0, 8.0, false);
    song(&root.join("music/live/waltz.wav"), 90.0, 8.0, true);
    let robot = common::rigs::rigs_dir().join("RobotExpressive.glb");
    let robot = robot.to_str().unwrap();
    let (code, _, stderr) = run(
        root,
        &[
            "batch",
            "music",
            "-o",
            "out",
            "--character",
            robot,
            "--seed",
            "4",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(
        files(&root.join("out")),
        [
            ".dance2gltf-batch.lock",
            "live/waltz.glb",
            "summary.csv",
            "tune.glb"
        ]
    );
    let (code, _, stderr) = run(
        root,
        &[
            "music/tune.wav",
            "--character",
            robot,
            "-o",
            "tune.glb",
            "--seed",
            "4",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(
        std::fs::read(root.join("out/tune.glb")).unwrap()
            == std::fs::read(root.join("tune.glb")).unwrap(),
        "the batch's character differs from the song's alone"
    );
    // A file that is no character stops the batch before any song.
    std::fs::write(root.join("not-a-rig.glb"), b"glTF but not really").unwrap();
    let (code, _, stderr) = run(
        root,
        &[
            "batch",
            "music",
            "-o",
            "out2",
            "--character",
            "not-a-rig.glb",
        ],
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("not-a-rig.glb"), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        !root.join("out2").exists(),
        "a batch that cannot start made its folder"
    );
    // A song whose output is the character's own file fails, and the
    // character stays as it was.
    std::fs::create_dir_all(root.join("out3")).unwrap();
    std::fs::copy(robot, root.join("out3/tune.glb")).unwrap();
    let before = std::fs::read(root.join("out3/tune.glb")).unwrap();
    let (code, _, stderr) = run(
        root,
        &[
            "batch",
            "music",
            "-o",
            "out3",
            "--character",
            "out3/tune.glb",
            "--force",
        ],
    );
    assert_ne!(code, 0, "{stderr}");
    assert!(
        stderr.contains("refusing to write over the character file"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(root.join("out3/tune.glb")).unwrap(), before);
    assert!(
        root.join("out3/live/waltz.glb").is_file(),
        "the other song was not danced"
    );
}

#[test]
fn a_batch_of_web_pages_is_the_pages_of_the_songs_alone() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    song(&root.join("music/tune.wav"), 118.0, 8.0, false);
    let (code, _, stderr) = run(
        root,
        &[
            "batch", "music", "-o", "out", "--format", "html", "--seed", "4",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    let (code, _, stderr) = run(root, &["music/tune.wav", "-o", "tune.html", "--seed", "4"]);
    assert_eq!(code, 0, "{stderr}");
    let batch = std::fs::read(root.join("out/tune.html")).unwrap();
    assert!(batch.starts_with(b"<!doctype html>"));
    assert!(
        batch == std::fs::read(root.join("tune.html")).unwrap(),
        "the batch's page differs from the song's alone"
    );
}

#[test]
fn a_killed_batch_leaves_no_partial_file_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let music = music(root, 40.0);
    std::fs::remove_file(music.join("empty.mp3")).unwrap();
    std::fs::remove_file(music.join("live/noise.wav")).unwrap();
    let out = root.join("out");
    let mut child = Command::new(bin())
        .current_dir(root)
        .args(["batch", "music", "-o", "out", "--jobs", "1", "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Killed as soon as the first dance is there.
    let deadline = Instant::now() + Duration::from_secs(120);
    while !out.join("a.glb").exists() {
        assert!(Instant::now() < deadline, "no dance after 120 s");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the batch ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();

    // What is there is whole: each dance reads back as a glTF file, and no
    // summary was written by the killed run.
    let dances: Vec<PathBuf> = walk(&out)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "glb"))
        .collect();
    assert!(
        !dances.is_empty() && dances.len() < 6,
        "killed midway: {dances:?}"
    );
    for dance in &dances {
        assert_eq!(
            common::read_gltf(dance).times.len(),
            1001,
            "{}",
            dance.display()
        );
    }
    assert!(!out.join("summary.csv").exists());
    // A kill while a file is written leaves its temporary file: one is
    // planted here, as such a kill would have left it.
    std::fs::create_dir_all(out.join("live")).unwrap();
    std::fs::write(out.join("live/.dance2gltf-k1ll3d.part"), b"half a dance").unwrap();

    let (code, stdout, stderr) = run(root, &["batch", "music", "-o", "out", "--jobs", "2"]);
    assert_eq!(code, 0, "{stderr}");
    let skipped = dances.len();
    assert!(
        stdout.contains(&format!(
            "danced {} songs, skipped {skipped} (already there), failed 0",
            6 - skipped
        )),
        "{stdout}"
    );
    let mut expected: Vec<String> = DANCES.iter().map(|s| s.to_string()).collect();
    expected.extend([".dance2gltf-batch.lock".into(), "summary.csv".into()]);
    expected.sort();
    assert_eq!(files(&out), expected, "the leftover temporary file is gone");
    for (name, row) in summary(&out) {
        assert!(
            row["status"] == "done" || row["status"] == "skipped",
            "{name}: {row:?}"
        );
    }
}

#[test]
fn inputs_are_songs_folders_and_lists() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    for (name, bpm) in [
        ("lib/x/one.wav", 110.0),
        ("lib/x/two.wav", 120.0),
        ("lib/x/three.v2.wav", 100.0),
        ("lib/y/one.wav", 105.0),
        ("lib/.hidden/secret.wav", 100.0),
        ("loose.wav", 130.0),
    ] {
        song(&root.join(name), bpm, 6.0, false);
    }
    std::fs::write(
        root.join("lib/songs.txt"),
        "# a playlist\n\nx/two.wav\ny\nmissing.ogg\n",
    )
    .unwrap();
    let (code, _, stderr) = run(
        root,
        &[
            "batch",
            "loose.wav",
            "lib/x",
            "lib/x/two.wav",
            "lib/songs.txt",
            "-o",
            "out",
            "--format",
            "bvh",
            "--quiet",
        ],
    );
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(
        stderr.lines().count(),
        1,
        "--quiet: only the error line: {stderr}"
    );
    assert!(stderr.contains("2 of 6 songs failed"), "{stderr}");
    let rows = summary(&root.join("out"));
    let outcome = |path: &str| (rows[path]["output"].as_str(), rows[path]["status"].as_str());
    // A song named directly keeps its relative path; a folder's songs their
    // path in it; a list's paths are relative to the list.
    assert_eq!(outcome("loose.wav"), ("out/loose.bvh", "done"));
    assert_eq!(outcome("lib/x/one.wav"), ("out/one.bvh", "done"));
    assert_eq!(outcome("lib/x/two.wav"), ("out/two.bvh", "done"));
    assert_eq!(outcome("lib/x/three.v2.wav"), ("out/three.v2.bvh", "done"));
    // lib/y/one.wav would write the same dance as lib/x/one.wav.
    assert_eq!(outcome("lib/y/one.wav"), ("out/one.bvh", "failed"));
    assert!(
        rows["lib/y/one.wav"]["error"].contains("rename one of them"),
        "{:?}",
        rows["lib/y/one.wav"]
    );
    assert_eq!(outcome("lib/missing.ogg"), ("out/missing.bvh", "failed"));
    // Songs named twice are danced once; hidden folders are not searched.
    assert_eq!(rows.len(), 6, "{:?}", rows.keys());
    let bvh = std::fs::read_to_string(root.join("out/two.bvh")).unwrap();
    assert_eq!(common::read_bvh(&bvh).frames.len(), 151);
    // The dance of lib/x/one.wav stays its own on a second run.
    let (_, stdout, _) = run(
        root,
        &[
            "batch",
            "loose.wav",
            "lib/x",
            "lib/songs.txt",
            "-o",
            "out",
            "--format",
            "bvh",
        ],
    );
    assert!(
        stdout.contains("danced 0 songs, skipped 4 (already there), failed 2"),
        "{stdout}"
    );
}

#[test]
fn what_cannot_be_a_batch_is_one_error() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    song(&root.join("tune.wav"), 120.0, 4.0, false);
    std::fs::create_dir(root.join("empty")).unwrap();
    std::fs::write(root.join("list.txt"), "tune.txt\n").unwrap();
    std::fs::write(root.join("blob.bin"), common::noise_bytes(3, 4096)).unwrap();
    let cases: [(&[&str], &str); 7] = [
        (
            &["batch", "nowhere", "-o", "out"],
            "nowhere: no such song, folder or list",
        ),
        (&["batch", "empty", "-o", "out"], "no songs found in empty"),
        (
            &["batch", "list.txt", "-o", "out"],
            "list.txt, line 1: tune.txt is not a song (.wav, .mp3",
        ),
        (
            &["batch", "blob.bin", "-o", "out"],
            "blob.bin: not a song (.wav, .mp3",
        ),
        (
            &["batch", "tune.wav", "-o", "tune.wav"],
            "output folder tune.wav: ",
        ),
        (
            &["batch", "tune.wav", "-o", "out", "--style", "polka"],
            "the model does not dance polka (the model knows waltz, tango, cha-cha, rumba)",
        ),
        (
            &["batch", "tune.wav", "-o", "out", "--engine", "disco"],
            "unknown engine \"disco\": use choreo or model",
        ),
    ];
    for (args, message) in cases {
        let (code, _, stderr) = run(root, args);
        assert_eq!(code, 1, "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
    let zero = Command::new(bin())
        .current_dir(root)
        .args(["batch", "tune.wav", "-o", "out", "--jobs", "0"])
        .output()
        .unwrap();
    assert!(!zero.status.success());
    assert!(String::from_utf8_lossy(&zero.stderr).contains("--jobs"));
    assert!(!root.join("out").exists(), "nothing written");
}

#[test]
fn a_folder_another_batch_holds_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    song(&root.join("tune.wav"), 120.0, 4.0, false);
    let held = dance2gltf::batch::OutputFolder::open(&root.join("out")).unwrap();
    let (code, _, stderr) = run(root, &["batch", "tune.wav", "-o", "out"]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("output folder out: another dance2gltf batch is writing into it"),
        "{stderr}"
    );
    assert!(!root.join("out/tune.glb").exists());
    drop(held);
    assert_eq!(run(root, &["batch", "tune.wav", "-o", "out"]).0, 0);
    assert!(root.join("out/tune.glb").is_file());
}
