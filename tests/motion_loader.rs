//! The loader and `dance2gltf dataset` on small made-up datasets: what they
//! read, and how they report missing or malformed files.

use std::fs;
use std::path::Path;

use assert_cmd::Command;
use dance2gltf::motion::{self, DatasetError, Style};
use serde_json::json;

/// A made-up frame: 23 points spread around the centre, shifted by `t`.
fn frame(t: usize) -> Vec<[f64; 3]> {
    (0..23)
        .map(|j| {
            [
                j as f64 - 11.0 + t as f64,
                100.0 - 4.0 * j as f64,
                0.5 * j as f64,
            ]
        })
        .collect()
}

fn write_sequence(dir: &Path, name: &str, frames: usize, start: usize) {
    let folder = dir.join(name);
    fs::create_dir_all(&folder).unwrap();
    fs::write(folder.join("audio.mp3"), b"not decoded by the loader").unwrap();
    let config = json!({"start_position": start, "end_position": start + frames + 3});
    fs::write(folder.join("config.json"), config.to_string()).unwrap();
    let skeletons = json!({
        "length": frames,
        "center": (0..frames).map(|t| [2.0 * t as f64, 95.0, -(t as f64)]).collect::<Vec<_>>(),
        "skeletons": (0..frames).map(frame).collect::<Vec<_>>(),
    });
    fs::write(folder.join("skeletons.json"), skeletons.to_string()).unwrap();
}

fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut value: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut value);
    fs::write(path, value.to_string()).unwrap();
}

#[test]
fn loads_a_sequence_and_aligns_it_from_start_position() {
    let dir = tempfile::tempdir().unwrap();
    write_sequence(dir.path(), "DANCE_R_2", 12, 40);
    write_sequence(dir.path(), "DANCE_W_10", 5, 0);
    write_sequence(dir.path(), "DANCE_W_9", 5, 0);
    fs::create_dir(dir.path().join("notes")).unwrap();
    fs::write(dir.path().join("DANCE_W_3"), "a file, not a sequence").unwrap();

    let names = motion::sequence_names(dir.path()).unwrap();
    assert_eq!(names, ["DANCE_W_9", "DANCE_W_10", "DANCE_R_2"]);

    let seq = motion::load_sequence(dir.path(), "DANCE_R_2").unwrap();
    assert_eq!(seq.style, Style::RUMBA);
    assert_eq!((seq.start_position, seq.end_position), (40, 55));
    assert_eq!(seq.frames(), 12);
    let world = seq.world_joints();
    assert_eq!(world[3][5], [-6.0 + 3.0 + 6.0, 80.0 + 95.0, 2.5 - 3.0]);
    assert_eq!(seq.audio, dir.path().join("DANCE_R_2").join("audio.mp3"));
}

#[test]
fn styles_come_from_names_and_letters() {
    let letters = ['W', 'T', 'C', 'R'];
    for (style, letter) in Style::DATASET.into_iter().zip(letters) {
        assert_eq!(Style::new(style.name()), Ok(style));
        assert_eq!(style.letter(), Some(letter));
        assert_eq!(Style::from_letter(letter), Some(style));
    }
    assert_eq!(Style::new("Cha-Cha"), Ok(Style::CHA_CHA));
    assert_eq!(Style::from_letter('t'), Some(Style::TANGO));
    assert_eq!(Style::new("salsa").unwrap().letter(), None);
    assert_eq!(Style::from_letter('X'), None);
}

fn load_error(dir: &Path, name: &str) -> (DatasetError, String) {
    let err = motion::load_sequence(dir, name).unwrap_err();
    let message = err.to_string();
    (err, message)
}

#[test]
fn a_missing_dataset_folder_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nowhere");
    let err = motion::sequence_names(&missing).unwrap_err();
    assert!(matches!(err, DatasetError::DirMissing(_)));
    let message = err.to_string();
    assert!(
        message.contains("nowhere") && message.contains("not found"),
        "{message}"
    );
    assert!(message.contains("DANCE2GLTF_DATA"), "{message}");
}

#[test]
fn malformed_files_name_the_file_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("DANCE_C_1");

    write_sequence(dir.path(), "DANCE_C_1", 4, 10);
    edit_json(&seq.join("config.json"), |v| {
        v.as_object_mut().unwrap().remove("end_position");
    });
    let (_, message) = load_error(dir.path(), "DANCE_C_1");
    assert!(
        message.contains("config.json") && message.contains("end_position"),
        "{message}"
    );

    write_sequence(dir.path(), "DANCE_C_1", 4, 10);
    edit_json(&seq.join("config.json"), |v| v["end_position"] = json!(3));
    let (_, message) = load_error(dir.path(), "DANCE_C_1");
    assert!(
        message.contains("config.json") && message.contains("end_position"),
        "{message}"
    );

    write_sequence(dir.path(), "DANCE_C_1", 4, 10);
    edit_json(&seq.join("skeletons.json"), |v| {
        v["skeletons"][2].as_array_mut().unwrap().pop();
    });
    let (err, message) = load_error(dir.path(), "DANCE_C_1");
    assert!(matches!(err, DatasetError::Json { .. }), "{err:?}");
    assert!(
        message.contains("skeletons.json") && message.contains("skeletons[2]"),
        "{message}"
    );

    write_sequence(dir.path(), "DANCE_C_1", 4, 10);
    edit_json(&seq.join("skeletons.json"), |v| {
        v["center"][1][2] = json!("far")
    });
    let (_, message) = load_error(dir.path(), "DANCE_C_1");
    assert!(
        message.contains("skeletons.json") && message.contains("center[1][2]"),
        "{message}"
    );

    write_sequence(dir.path(), "DANCE_C_1", 4, 10);
    edit_json(&seq.join("skeletons.json"), |v| v["length"] = json!(5));
    let (err, message) = load_error(dir.path(), "DANCE_C_1");
    assert!(matches!(err, DatasetError::Invalid { .. }), "{err:?}");
    assert!(
        message.contains("skeletons.json") && message.contains("`center`"),
        "{message}"
    );

    write_sequence(dir.path(), "DANCE_C_1", 4, 10);
    fs::write(seq.join("skeletons.json"), "{\"length\": 4, \"center\": [").unwrap();
    let (_, message) = load_error(dir.path(), "DANCE_C_1");
    assert!(message.contains("skeletons.json"), "{message}");

    write_sequence(dir.path(), "DANCE_C_1", 4, 10);
    fs::remove_file(seq.join("audio.mp3")).unwrap();
    let (_, message) = load_error(dir.path(), "DANCE_C_1");
    assert!(message.contains("audio.mp3"), "{message}");

    write_sequence(dir.path(), "DANCE_C_1", 4, 10);
    fs::remove_file(seq.join("config.json")).unwrap();
    let (err, message) = load_error(dir.path(), "DANCE_C_1");
    assert!(matches!(err, DatasetError::Io { .. }), "{err:?}");
    assert!(message.contains("config.json"), "{message}");

    let (err, _) = load_error(dir.path(), "DANCE_X_1");
    assert!(matches!(err, DatasetError::BadName(_)), "{err:?}");
}

#[test]
fn the_dataset_command_summarises_per_style() {
    let dir = tempfile::tempdir().unwrap();
    write_sequence(dir.path(), "DANCE_W_1", 30, 0);
    write_sequence(dir.path(), "DANCE_W_2", 20, 5);
    write_sequence(dir.path(), "DANCE_C_6", 10, 5);
    let out = Command::cargo_bin("dance2gltf")
        .unwrap()
        .args(["dataset", "--data"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let row = |style: &str| -> Vec<String> {
        text.lines()
            .find(|l| l.starts_with(style))
            .unwrap_or_else(|| panic!("no {style} row in\n{text}"))
            .split_whitespace()
            .map(String::from)
            .collect()
    };
    // Every point moves 1 cm a frame relative to the centre, the centre
    // sqrt(5) cm a frame: 25 fps · |(3, 0, -1)| cm/s.
    let speed = format!("{:.1}", 25.0 * 10f64.sqrt());
    assert_eq!(row("waltz")[1..4], ["2", "50", "0.0"]);
    assert_eq!(row("waltz").last().unwrap(), &speed);
    assert_eq!(row("cha-cha")[1..3], ["1", "10"]);
    assert!(!text.lines().any(|l| l.starts_with("tango")), "{text}");
    assert!(text.contains("validation split: DANCE_C_6"), "{text}");
}

#[test]
fn the_dataset_command_fails_clearly_without_a_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::cargo_bin("dance2gltf")
        .unwrap()
        .args(["dataset", "--data"])
        .arg(dir.path().join("nowhere"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("nowhere") && err.contains("not found"),
        "{err}"
    );
}

#[test]
fn a_folder_of_ones_own_names_its_style_in_its_config() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let style_of = |name: &str, style: &str, beats: Option<usize>| {
        edit_json(&root.join(name).join("config.json"), |c| {
            c["style"] = json!(style);
            if let Some(beats) = beats {
                c["beats_per_bar"] = json!(beats);
            }
        });
    };
    write_sequence(root, "studio_take_1", 6, 0);
    style_of("studio_take_1", "foxtrot", None);
    fs::rename(
        root.join("studio_take_1/audio.mp3"),
        root.join("studio_take_1/audio.wav"),
    )
    .unwrap();
    write_sequence(root, "DANCE_W_2", 5, 0);
    // The config's style wins over the name's letter.
    write_sequence(root, "DANCE_R_3", 5, 0);
    style_of("DANCE_R_3", "Bolero", Some(3));
    fs::create_dir(root.join("notes")).unwrap();

    let names = motion::sequence_names(root).unwrap();
    assert_eq!(names, ["DANCE_W_2", "DANCE_R_3", "studio_take_1"]);
    let take = motion::load_sequence(root, "studio_take_1").unwrap();
    assert_eq!(take.style, Style::new("foxtrot").unwrap());
    assert_eq!(take.beats_per_bar, 4);
    assert_eq!(take.audio, root.join("studio_take_1/audio.wav"));
    let bolero = motion::load_sequence(root, "DANCE_R_3").unwrap();
    assert_eq!((bolero.style.name(), bolero.beats_per_bar), ("bolero", 3));
    let waltz = motion::load_sequence(root, "DANCE_W_2").unwrap();
    assert_eq!((waltz.style, waltz.beats_per_bar), (Style::WALTZ, 3));

    // What cannot be read is named.
    style_of("studio_take_1", "two words", None);
    let (_, message) = load_error(root, "studio_take_1");
    assert!(
        message.contains("config.json") && message.contains("`style`"),
        "{message}"
    );
    style_of("studio_take_1", "foxtrot", Some(1));
    let (_, message) = load_error(root, "studio_take_1");
    assert!(
        message.contains("`beats_per_bar`: 1 is not 2 to 12"),
        "{message}"
    );
    edit_json(&root.join("studio_take_1/config.json"), |c| {
        c.as_object_mut().unwrap().remove("style");
        c.as_object_mut().unwrap().remove("beats_per_bar");
    });
    let (err, message) = load_error(root, "studio_take_1");
    assert!(matches!(err, DatasetError::BadName(_)), "{err:?}");
    assert!(message.contains("has no style"), "{message}");
    edit_json(&root.join("DANCE_W_2/config.json"), |c| {
        c["tempo"] = json!(90)
    });
    let (_, message) = load_error(root, "DANCE_W_2");
    assert!(message.contains("unknown field `tempo`"), "{message}");
}

#[cfg(feature = "train")]
#[test]
fn a_model_holds_at_most_four_styles() {
    use dance2gltf::model::train::{TrainError, prepare_data};

    let dir = tempfile::tempdir().unwrap();
    for (i, style) in ["foxtrot", "bolero", "samba", "jive", "polka"]
        .iter()
        .enumerate()
    {
        let name = format!("take_{i}");
        write_sequence(dir.path(), &name, 5, 0);
        edit_json(&dir.path().join(&name).join("config.json"), |c| {
            c["style"] = json!(style)
        });
    }
    let Err(err) = prepare_data(dir.path(), &[]) else {
        panic!("five styles were taken");
    };
    assert!(matches!(err, TrainError::TooManyStyles(_)), "{err:?}");
    let message = err.to_string();
    assert!(
        message.contains("5 styles (bolero, foxtrot, jive, polka, samba)")
            && message.contains("one model per group"),
        "{message}"
    );
}
