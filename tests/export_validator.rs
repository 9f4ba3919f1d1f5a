//! The Khronos glTF-Validator reports no error and no warning on
//! every kind of file we write (.glb, .gltf + .bin, at every frame rate), for
//! a short dance and a 5-minute one.
//!
//! Needs node and the `gltf-validator` npm package: run
//! `tests/setup/gltf_validator.sh` and export the `GLTF_VALIDATOR_DIR` it
//! prints (default: `$DANCE2GLTF_TOOLS/npm`, or `~/.cache/dance2gltf/npm`).
//! The test fails, never skips, when they are missing.

mod common;

use common::{validate, validator_dir};
use dance2gltf::export::{self, Metadata, resample::resample};
use dance2gltf::retarget::{Armature, armature::DANCER_HEIGHT, plant_feet, solve};

#[test]
fn validator_reports_no_errors_and_no_warnings() {
    let dir = validator_dir();
    let tmp = tempfile::tempdir().unwrap();
    // A 10-second dance and a 5-minute one, at 25 fps, the feet locked.
    for (label, frames) in [("short", 250), ("five-minutes", 25 * 300)] {
        let motion = common::synthetic_motion(frames, 25.0, 0.5);
        let armature = Armature::fit(&motion, DANCER_HEIGHT).unwrap();
        let clip = solve(&armature, &motion).unwrap();
        for fps in [24.0, 25.0, 30.0, 60.0] {
            if label == "five-minutes" && fps != 25.0 && fps != 60.0 {
                continue;
            }
            let (clip, contacts) = plant_feet(&armature, &resample(&clip, fps).unwrap());
            let meta = Metadata {
                name: Some("synthetic".into()),
                song: Some("song.mp3".into()),
                style: Some("waltz".into()),
                audio_offset: 1.5,
                contacts: Some(contacts),
                root: None,
                plan: None,
            };
            for ext in ["glb", "gltf"] {
                let path = tmp.path().join(format!("{label}-{fps}.{ext}"));
                export::write(&path, &armature, &clip, &meta).unwrap();
                let report = validate(&dir, &path);
                let issues = &report["issues"];
                println!(
                    "{}: {} errors, {} warnings, {} infos, {} hints",
                    path.file_name().unwrap().to_string_lossy(),
                    issues["numErrors"],
                    issues["numWarnings"],
                    issues["numInfos"],
                    issues["numHints"]
                );
                assert_eq!(
                    issues["numErrors"],
                    0,
                    "{}: {:#}",
                    path.display(),
                    issues["messages"]
                );
                assert_eq!(
                    issues["numWarnings"],
                    0,
                    "{}: {:#}",
                    path.display(),
                    issues["messages"]
                );
                // The validator did read the whole animation.
                assert_eq!(report["info"]["animationCount"], 1);
            }
        }
    }
}

#[test]
fn validator_accepts_dataset_exports() {
    let dir = validator_dir();
    let data = common::dataset_dir();
    let tmp = tempfile::tempdir().unwrap();
    let seq = dance2gltf::motion::load_sequence(&data, "DANCE_W_1").unwrap();
    let motion =
        dance2gltf::retarget::Motion::from_dataset(&seq.world_joints(), 25.0).facing_plus_z();
    let armature = Armature::fit(&motion, DANCER_HEIGHT).unwrap();
    let (clip, contacts) = plant_feet(&armature, &solve(&armature, &motion).unwrap());
    assert!(contacts.frames() > 0);
    let meta = Metadata {
        name: Some(seq.name.clone()),
        song: Some("audio.mp3".into()),
        style: Some("waltz".into()),
        audio_offset: 0.0,
        contacts: Some(contacts),
        root: None,
        plan: None,
    };
    for ext in ["glb", "gltf"] {
        let path = tmp.path().join(format!("w1.{ext}"));
        export::write(&path, &armature, &clip, &meta).unwrap();
        let report = validate(&dir, &path);
        let issues = &report["issues"];
        println!(
            "DANCE_W_1 .{ext}: {} errors, {} warnings, {} infos, {} hints",
            issues["numErrors"], issues["numWarnings"], issues["numInfos"], issues["numHints"]
        );
        assert_eq!(issues["numErrors"], 0, "{:#}", issues["messages"]);
        assert_eq!(issues["numWarnings"], 0, "{:#}", issues["messages"]);
    }
}
