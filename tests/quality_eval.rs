//! `dance2gltf eval` end to end: on the dataset, the JSON has every number
//! for every validation song and the numbers make sense (scores in range,
//! the real validation dances far nearer the training dances than the
//! generated ones), and the report and its figures are written; user errors
//! are one clear message and exit code 1.

mod common;

use assert_cmd::Command;
use serde_json::Value;

use dance2gltf::motion::split::VALIDATION;

fn cli() -> Command {
    Command::cargo_bin("dance2gltf").unwrap()
}

fn number(v: &Value, path: &str) -> f64 {
    let mut at = v;
    for key in path.split('.') {
        at = &at[key];
    }
    at.as_f64()
        .unwrap_or_else(|| panic!("{path} is not a number: {at}"))
}

const MEASURES: [&str; 11] = [
    "joint_speed_cm_s",
    "kinematic_beats_per_min",
    "bas_bailando",
    "bas_fact",
    "speed_at_beats",
    "pfc",
    "planted_share",
    "skating_ratio",
    "bone_std_cm",
    "bone_cv_percent",
    "jerk_m_s3",
];

#[test]
fn eval_reports_every_metric_generated_next_to_real() {
    let data = common::dataset_dir();
    let out = common::scratch("quality-eval");
    let output = cli()
        .env("DANCE2GLTF_DATA", &data)
        .args(["eval", "--json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "eval failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json: Value = serde_json::from_slice(&output.stdout).expect("stdout is JSON");

    let songs = json["songs"].as_array().expect("songs");
    let names: Vec<&str> = songs.iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, VALIDATION);
    for song in songs {
        assert!(song["frames"].as_u64().unwrap() > 500);
        assert!(number(song, "eq10_cm") > 0.0 && number(song, "mean_pose_cm") > 0.0);
        // A real dance out of step with its music is no closer than the
        // still mean pose: the reason Eq. 10 alone rewards a collapse.
        assert!(number(song, "out_of_step_cm") > number(song, "mean_pose_cm"));
        assert!(number(song, "music_beats_per_min") > 40.0);
        for who in ["generated", "real"] {
            for m in MEASURES {
                let v = number(song, &format!("{who}.{m}"));
                assert!(v.is_finite() && v >= 0.0, "{}: {who}.{m} = {v}", names[0]);
            }
            for m in ["bas_bailando", "bas_fact", "planted_share", "skating_ratio"] {
                let v = number(song, &format!("{who}.{m}"));
                assert!((0.0..=1.0).contains(&v), "{who}.{m} = {v}");
            }
        }
        // The real dances do align with their music somewhat, and the
        // captured markers are not rigid.
        assert!(number(song, "real.bas_bailando") > 0.05);
        assert!(number(song, "real.bone_std_cm") > 0.0);
    }
    for who in ["generated", "real"] {
        for m in MEASURES {
            assert!(number(&json, &format!("{who}.{m}")).is_finite());
        }
    }
    assert!(number(&json, "eq10_cm") > 0.0);
    let profile = &json["beat_profile"];
    assert_eq!(profile["offsets"].as_array().unwrap().len(), 13);
    for who in ["generated", "real"] {
        let values = profile[who].as_array().unwrap();
        assert_eq!(values.len(), 13);
        assert!(values.iter().all(|v| v.as_f64().unwrap() > 0.0));
    }

    // The real validation dances are far nearer the training dances than
    // anything else: FID of real against the reference a small fraction of
    // the generated dances'.
    let d = &json["distribution"];
    assert!(number(d, "reference_clips") > 100.0);
    assert!(number(d, "clips") >= 20.0);
    for fid in ["fid_k", "fid_g"] {
        let (generated, real) = (
            number(d, &format!("{fid}.generated")),
            number(d, &format!("{fid}.real")),
        );
        assert!(real >= 0.0 && generated >= 0.0);
        assert!(
            real < 0.5 * generated,
            "{fid}: real {real} not far below generated {generated}"
        );
    }
    for div in ["div_k", "div_g"] {
        assert!(number(d, &format!("{div}.real")) > 0.0);
        assert!(number(d, &format!("{div}.generated")) >= 0.0);
    }

    let m = &json["matching"];
    assert!(number(m, "pairs") >= 30.0);
    for share in ["generated_share", "real_share"] {
        assert!((0.0..=1.0).contains(&number(m, share)));
    }
    // Real dances are matched to their own music more often than not.
    assert!(number(m, "real_share") > 0.5);

    // The report and its figures.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for text in [
        "| BAS, Bailando",
        "| BAS, FACT",
        "| FID_k",
        "| PFC",
        "](bas.png)",
    ] {
        assert!(report.contains(text), "report lacks {text:?}");
    }
    let mut figures = vec!["bas.png".to_string(), "speed.png".to_string()];
    figures.extend(VALIDATION.iter().map(|n| format!("speed-{n}.png")));
    for f in figures {
        let bytes = std::fs::read(out.join(&f)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f}");
        assert!(
            report.contains(&format!("]({f})")),
            "report does not show {f}"
        );
    }
}

/// Runs `eval` expecting failure: exit code 1 and one line on stderr.
fn fails(cmd: &mut Command) -> String {
    let output = cmd.output().unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| !l.starts_with("eval: "))
        .collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(lines[0].starts_with("dance2gltf: error: "), "{stderr}");
    lines[0].to_string()
}

#[test]
fn a_missing_dataset_is_one_clear_error() {
    let out = common::scratch("quality-missing");
    let missing = out.join("no-dataset-here");
    let msg = fails(
        cli()
            .env("DANCE2GLTF_DATA", &missing)
            .args(["eval", "--out"])
            .arg(out.join("report")),
    );
    assert!(
        msg.contains("dataset folder") && msg.contains("not found"),
        "{msg}"
    );
    assert!(msg.contains("no-dataset-here"), "{msg}");
}

#[test]
fn a_bad_model_file_and_an_unusable_out_folder_are_clear_errors() {
    let out = common::scratch("quality-bad");
    let bad = out.join("bad.d2g");
    std::fs::write(&bad, b"not a model").unwrap();
    let msg = fails(
        cli()
            .env("DANCE2GLTF_DATA", common::dataset_dir())
            .args(["eval", "--model"])
            .arg(&bad)
            .arg("--out")
            .arg(out.join("report")),
    );
    assert!(
        msg.contains("model file") && msg.contains("bad.d2g"),
        "{msg}"
    );

    // An output folder that cannot exist: a file stands in its path.
    let msg = fails(
        cli()
            .env("DANCE2GLTF_DATA", common::dataset_dir())
            .args(["eval", "--out"])
            .arg(bad.join("sub")),
    );
    assert!(msg.contains("output folder"), "{msg}");
}
