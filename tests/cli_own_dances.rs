//! Bring your own dances, end to end, through the command line: a capture
//! folder of BVH files with their songs and sidecars is imported, a model is
//! trained on it and a unit library built from it, and a generated song is
//! danced with `--model` and `--library` into a validator-clean glTF. The
//! styles (`foxtrot`, `slow-waltz`) come from the sidecars alone.
//!
//! The captures are three dataset dances written as BVH by our own writer
//! (`export-dataset`), their songs beside them. The model, the library and
//! the songs are kept in `own-dances/` of the test scratch folder, where the
//! Blender tests (the Python module and the add-on) dance with them too.
#![cfg(feature = "train")]

mod common;

use std::fs;
use std::path::Path;

use common::{run_cli, validate, validator_dir};

/// The captures: a take's name, the dataset sequence it is, and the style
/// and beats per bar its sidecar gives it.
const CAPTURES: [(&str, &str, &str, usize); 3] = [
    ("studio take 1", "DANCE_R_2", "foxtrot", 4),
    ("studio take 2", "DANCE_C_2", "foxtrot", 4),
    ("studio take 3", "DANCE_W_1", "slow-waltz", 3),
];

/// Training steps: enough for a model that dances, few enough for a test.
const STEPS: &str = "300";

/// Writes the capture folder: `<name>.bvh`, `<name>.mp3` and `<name>.json`.
fn capture_folder(dir: &Path) {
    let data = common::dataset_dir();
    fs::create_dir_all(dir).unwrap();
    for (take, name, style, beats) in CAPTURES {
        let bvh = dir.join(format!("{take}.bvh"));
        let (code, _, err) = run_cli(
            dir,
            &[
                "export-dataset",
                name,
                "--data",
                data.to_str().unwrap(),
                "-o",
                bvh.to_str().unwrap(),
            ],
        );
        assert_eq!(code, 0, "{err}");
        fs::copy(
            data.join(name).join("audio.mp3"),
            dir.join(format!("{take}.mp3")),
        )
        .unwrap();
        let config: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(data.join(name).join("config.json")).unwrap())
                .unwrap();
        let offset = config["start_position"].as_f64().unwrap() / 25.0;
        let sidecar = serde_json::json!({"style": style, "offset": offset, "beats_per_bar": beats});
        fs::write(dir.join(format!("{take}.json")), sidecar.to_string()).unwrap();
    }
}

/// Writes a generated song of `beats_per_bar` at `bpm`.
fn song(dir: &Path, name: &str, bpm: &str, beats_per_bar: &str) {
    let (code, _, err) = run_cli(
        dir,
        &[
            "demo-song",
            "-o",
            name,
            "--bpm",
            bpm,
            "--beats-per-bar",
            beats_per_bar,
            "--seconds",
            "20",
        ],
    );
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_capture_folder_becomes_a_model_a_library_and_dances() {
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    capture_folder(&dir.join("capture"));

    // Import: one folder per capture, the styles from the sidecars.
    let (code, out, err) = run_cli(dir, &["import-capture", "capture", "-o", "data"]);
    assert_eq!(code, 0, "{out}{err}");
    print!("{out}");
    for i in 1..=3 {
        assert!(
            dir.join(format!("data/studio_take_{i}/skeletons.json"))
                .is_file()
        );
    }
    let (code, out, err) = run_cli(dir, &["dataset", "--data", "data"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("foxtrot") && out.contains("slow-waltz"),
        "{out}"
    );

    // Train and build: both read the imported folder.
    let (code, _, err) = run_cli(
        dir,
        &[
            "train", "--data", "data", "--steps", STEPS, "--out", "own.d2g", "--quiet",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let model = dance2gltf::model::ModelFile::load(&dir.join("own.d2g")).unwrap();
    assert_eq!(model.header.styles, ["foxtrot", "slow-waltz"]);
    let (code, out, err) = run_cli(
        dir,
        &[
            "build-library",
            "--data",
            "data",
            "--model",
            "own.d2g",
            "-o",
            "own.d2u",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("foxtrot:") && out.contains("slow-waltz:"),
        "{out}"
    );
    print!("{out}");

    // The styles they offer, as --style takes them.
    let (code, out, err) = run_cli(
        dir,
        &["styles", "--model", "own.d2g", "--library", "own.d2u"],
    );
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2, "{out}");
    assert!(lines[0].starts_with("foxtrot: 4 beats a bar, "), "{out}");
    assert!(lines[1].starts_with("slow-waltz: 3 beats a bar, "), "{out}");
    let (code, _, err) = run_cli(dir, &["styles", "--model", "own.d2g"]);
    assert_eq!(code, 1);
    assert!(err.contains("build-library --model"), "{err}");

    // Dance generated songs with them.
    song(dir, "four.wav", "120", "4");
    song(dir, "three.wav", "90", "3");
    let own = ["--model", "own.d2g", "--library", "own.d2u"];
    let dance = |song: &str, out: &str, extra: &[&str]| {
        let mut args = vec![song, "-o", out];
        args.extend_from_slice(&own);
        args.extend_from_slice(extra);
        run_cli(dir, &args)
    };
    let (code, _, err) = dance("four.wav", "foxtrot.gltf", &["--style", "foxtrot"]);
    assert_eq!(code, 0, "{err}");
    let report = validate(&validator_dir(), &dir.join("foxtrot.gltf"));
    let issues = &report["issues"];
    assert_eq!(issues["numErrors"], 0, "{report:#}");
    assert_eq!(issues["numWarnings"], 0, "{report:#}");
    // Auto picks among the offered styles, by the song's metre.
    for (song, style) in [("four.wav", "foxtrot"), ("three.wav", "slow-waltz")] {
        let (code, out, err) = dance(song, "auto.glb", &["--style", "auto", "--force"]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains(&format!("style: {style} ")), "{song}: {out}");
        let reason = out.lines().find(|l| l.starts_with("style:"));
        println!("{song}: {}", reason.unwrap_or_default());
    }
    // The model engine dances from the model alone.
    let (code, _, err) = dance(
        "three.wav",
        "model.glb",
        &["--style", "slow-waltz", "--engine", "model"],
    );
    assert_eq!(code, 0, "{err}");
    // A style the files do not offer, and the built-in library with our
    // model: one clear error each, no file.
    let (code, _, err) = dance("four.wav", "waltz.glb", &["--style", "waltz"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("does not dance waltz") && err.contains("foxtrot, slow-waltz"),
        "{err}"
    );
    let (code, _, err) = run_cli(
        dir,
        &[
            "four.wav",
            "-o",
            "mixed.glb",
            "--model",
            "own.d2g",
            "--style",
            "foxtrot",
        ],
    );
    assert_eq!(code, 1);
    assert!(err.contains("build-library --model"), "{err}");
    assert!(!dir.join("waltz.glb").exists() && !dir.join("mixed.glb").exists());

    keep_for_blender(dir);
}

/// Copies the model, the library and the songs to `own-dances/` of the
/// scratch folder (replacing an older copy whole), for the Blender tests.
fn keep_for_blender(dir: &Path) {
    let kept = common::scratch("own-dances");
    let staged = common::scratch("own-dances.part");
    for name in ["own.d2g", "own.d2u", "four.wav", "three.wav"] {
        fs::copy(dir.join(name), staged.join(name)).unwrap();
    }
    fs::remove_dir_all(&kept).unwrap();
    fs::rename(&staged, &kept).unwrap();
}
