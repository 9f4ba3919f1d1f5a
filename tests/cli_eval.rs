//! `dance2gltf eval` end to end: on the dataset, the JSON has every number
//! for every validation song and both engines, the numbers make sense
//! (scores in range, the real validation dances far nearer the training
//! dances than the model's), the choreography engine meets the quality it
//! is held to next to the real dances, the report and its figures are
//! written, and `--seeds` sets the judged rows of each seed side by side;
//! user errors are one clear message and exit code 1.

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
        at = match key.parse::<usize>() {
            Ok(i) => &at[i],
            Err(_) => &at[key],
        };
    }
    at.as_f64()
        .unwrap_or_else(|| panic!("{path} is not a number: {at}"))
}

const MEASURES: [&str; 13] = [
    "joint_speed_cm_s",
    "kinematic_beats_per_min",
    "bas_bailando",
    "bas_fact",
    "speed_at_beats",
    "bar_lock",
    "lodge_skating_ratio",
    "pfc",
    "planted_share",
    "skating_ratio",
    "bone_std_cm",
    "bone_cv_percent",
    "jerk_m_s3",
];

#[test]
fn eval_reports_both_engines_next_to_real() {
    let data = common::dataset_dir();
    let out = common::scratch("quality-eval");
    let output = cli()
        .env("DANCE2GLTF_DATA", &data)
        .args(["eval", "--json", "--seeds", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "eval failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json: Value = serde_json::from_slice(&output.stdout).expect("stdout is JSON");
    let methods: Vec<&str> = json["methods"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(methods, ["model", "choreo"]);

    let songs = json["songs"].as_array().expect("songs");
    let names: Vec<&str> = songs.iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, VALIDATION);
    for song in songs {
        assert!(song["frames"].as_u64().unwrap() > 500);
        assert!(number(song, "mean_pose_cm") > 0.0);
        // A real dance out of step with its music is no closer than the
        // still mean pose: the reason Eq. 10 alone rewards a collapse.
        assert!(number(song, "out_of_step_cm") > number(song, "mean_pose_cm"));
        assert!(number(song, "music_beats_per_min") > 40.0);
        let mut sets: Vec<String> = vec!["real".into()];
        sets.extend((0..2).map(|k| format!("methods.{k}.quality")));
        for who in &sets {
            for m in MEASURES {
                let v = number(song, &format!("{who}.{m}"));
                assert!(v.is_finite() && v >= 0.0, "{}: {who}.{m} = {v}", names[0]);
            }
            for m in [
                "bas_bailando",
                "bas_fact",
                "bar_lock",
                "planted_share",
                "skating_ratio",
            ] {
                let v = number(song, &format!("{who}.{m}"));
                assert!((0.0..=1.0).contains(&v), "{who}.{m} = {v}");
            }
        }
        for k in 0..2 {
            assert!(number(song, &format!("methods.{k}.eq10_cm")) > 0.0);
        }
        // The model's dance has no runs; the choreography's bars cover the
        // song (a bar lasts well under 4 s).
        assert!(song["methods"][0]["runs"].as_array().unwrap().is_empty());
        let bars: u64 = song["methods"][1]["runs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_u64().unwrap())
            .sum();
        assert!(bars as f64 * 100.0 >= number(song, "frames"), "{bars} bars");
        // The real dances do align with their music somewhat, and the
        // captured markers are not rigid.
        assert!(number(song, "real.bas_bailando") > 0.05);
        assert!(number(song, "real.bone_std_cm") > 0.0);
    }
    assert_eq!(number(&json, "profile_offsets.0"), -6.0);
    for who in ["methods.0", "methods.1", "real"] {
        let set = {
            let mut at = &json;
            for key in who.split('.') {
                at = match key.parse::<usize>() {
                    Ok(i) => &at[i],
                    Err(_) => &at[key],
                };
            }
            at
        };
        let profile = set["beat_profile"].as_array().unwrap();
        assert_eq!(profile.len(), 13);
        assert!(profile.iter().all(|v| v.as_f64().unwrap() > 0.0));
        for m in MEASURES {
            assert!(number(set, &format!("quality.{m}")).is_finite());
        }
        assert!((0.0..=1.0).contains(&number(set, "matching_share")));
        // The foot lock on the exported armature: the locked feet keep their
        // contacts within 1 cm (p99) and no foot goes 1 cm below the floor
        // (p99).
        let lock = |m: &str| number(set, &format!("quality.foot_lock.{m}"));
        assert!((0.0..=1.0).contains(&lock("held_share")) && lock("held_share") > 0.0);
        assert!(
            lock("drift_p99_cm") <= 1.0,
            "{who}: {}",
            lock("drift_p99_cm")
        );
        assert!(
            lock("below_p99_cm") <= 1.0,
            "{who}: {}",
            lock("below_p99_cm")
        );
    }
    let d = &json["distribution"];
    assert!(number(d, "reference_clips") > 100.0);
    assert!(number(d, "clips") >= 20.0);
    assert!(number(&json, "matching_pairs") >= 30.0);

    let (model, choreo, real) = (&json["methods"][0], &json["methods"][1], &json["real"]);
    // The real validation dances are far nearer the training dances than
    // the model's dances, and real dances are matched to their own music
    // more often than not.
    for fid in ["fid_k", "fid_g"] {
        assert!(number(real, fid) < 0.5 * number(model, fid), "{fid}");
    }
    assert!(number(real, "matching_share") > 0.5);

    // The choreography, next to the real dances: distributions within 1.5 times the real dances' distance to
    // the training dances, matched to its own song and on the beat at least
    // as often, feet that slide no more, jerk within 1.2 times, joint speed
    // within 0.8 to 1.2 times, the waltz at least as locked to the bar, and
    // composed: runs of one source of median 2 bars or less, 8 at most.
    let ratio = |key: &str| number(choreo, key) / number(real, key);
    assert!(ratio("fid_k") <= 1.5, "FID_k {:.2}x real", ratio("fid_k"));
    assert!(ratio("fid_g") <= 1.5, "FID_g {:.2}x real", ratio("fid_g"));
    assert!(
        ratio("matching_share") >= 1.0,
        "matching {:.2}x",
        ratio("matching_share")
    );
    let q = |set: &Value, m: &str| number(set, &format!("quality.{m}"));
    assert!(q(choreo, "bas_bailando") >= q(real, "bas_bailando"));
    assert!(q(choreo, "skating_ratio") <= q(real, "skating_ratio"));
    assert!(q(choreo, "jerk_m_s3") <= 1.2 * q(real, "jerk_m_s3"));
    let speed = q(choreo, "joint_speed_cm_s") / q(real, "joint_speed_cm_s");
    assert!((0.8..=1.2).contains(&speed), "joint speed {speed:.2}x real");
    let waltz = |k: Option<usize>| {
        let w: Vec<&Value> = songs.iter().filter(|s| s["style"] == "waltz").collect();
        let lock = |s: &Value| match k {
            Some(k) => number(s, &format!("methods.{k}.quality.bar_lock")),
            None => number(s, "real.bar_lock"),
        };
        w.iter().map(|s| lock(s)).sum::<f64>() / w.len() as f64
    };
    assert!(
        waltz(Some(1)) >= waltz(None),
        "waltz bar lock {} vs {}",
        waltz(Some(1)),
        waltz(None)
    );
    assert!(
        waltz(Some(0)) < waltz(None),
        "the model's waltz is not bar-locked"
    );
    assert!(number(choreo, "composition.median") <= 2.0);
    assert!(number(choreo, "composition.max") <= 8.0);

    // The foot lock takes skating away from both engines' dances, and
    // the default engine's, locked, skate no more than the real dances do
    // unlocked; the default engine's knees and the real dances' turn at
    // most 1.1 times as fast locked (p99; the model's do not, see
    // docs/export.md).
    let lock = |set: &Value, m: &str| number(set, &format!("quality.foot_lock.{m}"));
    for set in [model, choreo] {
        assert!(lock(set, "skating_locked") < lock(set, "skating_free"));
    }
    assert!(lock(choreo, "skating_locked") <= lock(real, "skating_free"));
    // Per song, printed (docs/export.md says where the engine falls short).
    let engine = methods.iter().position(|&m| m == "choreo").unwrap();
    for song in json["songs"].as_array().unwrap() {
        let ours = &song["methods"][engine]["quality"]["foot_lock"];
        let theirs = &song["real"]["foot_lock"];
        let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
        println!(
            "{}: choreo skating on the armature {:.3} -> {:.3}, real {:.3}",
            song["name"].as_str().unwrap(),
            f(ours, "skating_free"),
            f(ours, "skating_locked"),
            f(theirs, "skating_free"),
        );
    }
    for set in [choreo, real] {
        let (free, locked) = (lock(set, "knee_p99_free"), lock(set, "knee_p99_locked"));
        assert!(
            locked <= 1.1 * free,
            "knee speed p99 {free:.0} -> {locked:.0}"
        );
    }

    // The report and its figures.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for text in [
        "| metric | model | choreo | real |",
        "| BAS, Bailando",
        "| BAS, FACT",
        "| bar lock R",
        "| FID_k",
        "| PFC",
        "| runs of one source dance",
        "| exported armature: contact drift p99 (cm)",
        "](bas.png)",
    ] {
        assert!(report.contains(text), "report lacks {text:?}");
    }
    // At two seeds: seed 0's rows are the report's, seed 1 dances other
    // dances, and the report shows both.
    let across = &json["across_seeds"];
    assert_eq!(across["seeds"], serde_json::json!([0, 1]));
    let pairs = number(&json, "matching_pairs");
    for (k, set) in [model, choreo].into_iter().enumerate() {
        let m = &across["methods"][k];
        assert_eq!(m["name"], set["name"]);
        assert_eq!(number(m, "bas_bailando.0"), q(set, "bas_bailando"));
        assert_eq!(number(m, "skating_ratio.0"), q(set, "skating_ratio"));
        assert_eq!(number(m, "fid_g.0"), number(set, "fid_g"));
        assert_eq!(
            number(m, "matching_wins.0"),
            (number(set, "matching_share") * pairs).round()
        );
        assert!(number(m, "matching_wins.1") <= pairs);
    }
    // Song by song: the validation songs, their wins adding up to the
    // method's at each seed, seed 0's values the per-song table's.
    for (k, set) in [model, choreo].into_iter().enumerate() {
        let m = &across["methods"][k];
        let per_song = m["songs"].as_array().unwrap();
        let names: Vec<&str> = per_song
            .iter()
            .map(|s| s["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, VALIDATION, "{}", set["name"]);
        for seed in 0..2 {
            let won: f64 = per_song
                .iter()
                .map(|s| number(s, &format!("matching_wins.{seed}")))
                .sum();
            assert_eq!(won, number(m, &format!("matching_wins.{seed}")));
        }
        for (s, song) in per_song.iter().zip(songs) {
            let at = format!("methods.{k}.quality.bar_lock");
            assert_eq!(number(s, "bar_lock.0"), number(song, &at));
            assert_eq!(number(s, "matching_pairs"), number(song, "matching_others"));
        }
    }
    let bas = |seed: usize| number(&across["methods"][1], &format!("bas_bailando.{seed}"));
    assert_ne!(
        bas(0),
        bas(1),
        "the choreography danced the same at both seeds"
    );
    for text in [
        "## Across seeds",
        "| method | metric | seed 0 | seed 1 | all seeds | better |",
        "| choreo | matching, pairs won of",
        "The choreo engine song by song at each seed:",
        "| song | metric | seed 0 | seed 1 | all seeds | better |",
    ] {
        assert!(report.contains(text), "report lacks {text:?}");
    }

    // The real-or-generated test is a real test: the model's own dance
    // (nothing like a dancer's) is told from the real one nearly always,
    // real clips dealt into two random halves about as often as chance;
    // real clips with white noise are called generated more often than
    // clean ones, by both classifiers. The default engine's figures,
    // printed.
    let told = |set: &Value, who: &str| number(&set["detection"][who], "pooled");
    for who in ["linear", "forest"] {
        assert!(
            told(model, who) >= 0.85,
            "model, {who}: {}",
            told(model, who)
        );
        let halves = told(real, who);
        assert!(
            (0.35..=0.65).contains(&halves),
            "random halves, {who}: {halves}"
        );
    }
    for set in [model, choreo] {
        let noise = set["detection"]["noise"].as_array().unwrap();
        for (who, n) in ["linear", "forest"].iter().zip(noise) {
            assert!(
                number(n, "noisy") > number(n, "clean"),
                "{}, {who}: noise called generated less often: {n}",
                set["name"]
            );
        }
    }
    let pooled = &across["methods"][engine]["real_or_generated"];
    println!("choreo, real or generated at seeds 0 and 1: {pooled}");
    for s in across["methods"][engine]["songs"].as_array().unwrap() {
        println!(
            "  {}: {}",
            s["name"].as_str().unwrap(),
            s["real_or_generated"]
        );
    }
    for t in choreo["detection"]["tells"].as_array().unwrap() {
        println!(
            "  {}: real {:.4}, choreo {:.4}",
            t["name"].as_str().unwrap(),
            number(t, "real"),
            number(t, "generated")
        );
    }
    for text in [
        "## Real or generated",
        "| real (random halves) |",
        "What gives the choreo engine's dances away",
        "| heels planted, share of frames |",
    ] {
        assert!(report.contains(text), "report lacks {text:?}");
    }

    let mut figures = vec!["bas.png".to_string(), "speed.png".to_string()];
    figures.extend(VALIDATION.iter().map(|n| format!("speed-{n}.png")));
    // Contact sheets of three songs, each of its own style.
    figures.extend(["DANCE_W_6", "DANCE_C_6", "DANCE_R_5"].map(|n| format!("sheet-{n}.png")));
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

#[test]
fn seeds_past_the_largest_are_one_clear_error_before_any_work() {
    let out = common::scratch("quality-seeds").join("report");
    let msg = fails(cli().args([
        "eval",
        "--seed",
        &u64::MAX.to_string(),
        "--seeds",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        msg.contains("--seeds 2 runs past the largest seed"),
        "{msg}"
    );
    assert!(!out.exists(), "the output folder was made");
}
