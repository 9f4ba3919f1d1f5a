//! `--style auto` on the dataset's songs: `dance2gltf analyze-styles`, each
//! song classified by a classifier that never heard it, next to the tempo
//! and metre rules; the shipped table is what the command makes; and the
//! tempo each song is danced at, checked against the dancers' own bar in
//! its capture.

mod common;

#[test]
fn each_song_left_out_is_told_its_style_and_the_table_is_the_commands() {
    let dir = tempfile::tempdir().unwrap();
    let data = common::dataset_dir();
    let table = dir.path().join("songs.csv");
    let (code, stdout, stderr) = common::run_cli(
        dir.path(),
        &[
            "analyze-styles",
            "--data",
            data.to_str().unwrap(),
            "--write",
            table.to_str().unwrap(),
            "--json",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let songs = report["songs"].as_array().unwrap();
    assert_eq!(songs.len(), 40);
    for s in songs {
        println!(
            "{:12} {:8} learned {:8} ({:.2})  rules {}",
            s["song"].as_str().unwrap(),
            s["style"].as_str().unwrap(),
            s["learned"].as_str().unwrap(),
            s["probability"].as_f64().unwrap(),
            s["rules"].as_str().unwrap()
        );
    }
    let learned = report["learned_right"].as_u64().unwrap();
    let rules = report["rules_right"].as_u64().unwrap();
    println!("learned {learned} of 40 right, rules {rules} of 40");
    // docs/features.md: the metre heard is the style's on all 40; within
    // it, 38 of 40 learned (the one tango cannot be learned without
    // itself), 38 by the rules.
    assert_eq!(report["metre_right"].as_u64(), Some(40));
    for s in songs {
        let heard = s["metre"].as_u64();
        assert_eq!(heard, s["beats_per_bar"].as_u64(), "{}", s["song"]);
    }
    assert!(learned >= 38, "learned {learned} of 40");
    assert!(rules >= 34, "rules {rules} of 40");
    // The probabilities mean what they say: of the picks at 0.8 or more,
    // at least 80 % right, and no pick wrong at 0.9 or more.
    let calibration = &report["calibration"];
    let sure = calibration["called_sure"].as_u64().unwrap();
    let right = calibration["called_sure_right"].as_u64().unwrap();
    println!("calibration: {right} of {sure} picked at 0.8 or more right: {calibration}");
    assert!(sure >= 30 && right * 5 >= sure * 4, "{right} of {sure}");
    for p in calibration["wrong_at"].as_array().unwrap() {
        assert!(p.as_f64().unwrap() < 0.9, "a wrong pick at {p}");
    }
    // Each song played 5 % slower and 5 % faster, still left out: 32 and
    // 33 of 40 (a classifier that learned each song at its own tempo alone
    // gets 31 and 28, tests/reference/style_loso.py).
    for at in report["learned_right_played_at"].as_array().unwrap() {
        let (rate, right) = (
            at["played_at"].as_f64().unwrap(),
            at["right"].as_u64().unwrap(),
        );
        println!("played at {rate}: {right} of 40 right");
        assert!(right >= 32, "played at {rate}: {right} of 40");
    }
    let waltzes_right = songs
        .iter()
        .filter(|s| s["style"] == "waltz" && s["learned"] == "waltz")
        .count();
    assert_eq!(waltzes_right, 29, "every waltz told from its rhythm");
    dance_tempos_keep_to_the_dancers_bars(songs, &report);
    the_waltzers_keep_to_the_bars_found_in_their_music(songs, &report);
    // The table the binary ships is the one the command writes today.
    let made = dance2gltf::hearing::songs::read(&std::fs::read_to_string(&table).unwrap()).unwrap();
    let shipped = dance2gltf::hearing::songs::shipped();
    assert_eq!(made.len(), shipped.len());
    for (a, b) in made.iter().zip(shipped) {
        assert_eq!(
            (&a.name, a.example.style, a.played_at),
            (&b.name, b.example.style, b.played_at)
        );
        let worst = a
            .example
            .features
            .iter()
            .zip(&b.example.features)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-6,
            "{}: the shipped signature is off by {worst}",
            a.name
        );
    }
}

/// The dancers' bar read from each capture spans the style's beats a bar at
/// the counted tempo (docs/features.md, "Against the dancers' own bar"): on
/// every waltz, on at least 34 of the 40 songs, and on every song whose
/// beats are tracked again, where the tracker's tempo does not.
fn dance_tempos_keep_to_the_dancers_bars(songs: &[serde_json::Value], report: &serde_json::Value) {
    let per_bar = |s: &serde_json::Value| s["beats_per_bar"].as_u64().unwrap();
    let agrees = |s: &serde_json::Value, key: &str| s[key].as_u64() == Some(per_bar(s));
    for s in songs {
        println!(
            "{:12} dancers' bar {:?} s: {:?} beats of the tracker's {:.1} BPM, {:?} of the dance's {:.1}",
            s["song"].as_str().unwrap(),
            s["dancers_bar"].as_f64(),
            s["tracker_beats_a_bar"].as_u64(),
            s["tempo"].as_f64().unwrap(),
            s["dance_beats_a_bar"].as_u64(),
            s["dance_tempo"].as_f64().unwrap(),
        );
    }
    let dance = report["dance_tempo_agrees"].as_u64().unwrap();
    let tracker = report["tracker_tempo_agrees"].as_u64().unwrap();
    println!(
        "the dancers' bar is the style's at the dance tempo on {dance} of 40, at the tracker's on {tracker}"
    );
    assert_eq!(
        dance as usize,
        songs
            .iter()
            .filter(|s| agrees(s, "dance_beats_a_bar"))
            .count()
    );
    assert!(dance >= 34, "{dance} of 40 at the dance tempo");
    assert!(
        tracker < dance,
        "the tracker's tempo agrees as often ({tracker})"
    );
    for s in songs.iter().filter(|s| s["style"] == "waltz") {
        assert!(agrees(s, "dance_beats_a_bar"), "{}", s["song"]);
    }
    let tracked_again: Vec<_> = songs
        .iter()
        .filter(|s| {
            let tracker = s["tempo"].as_f64().unwrap();
            let halves = tracker > dance2gltf::hearing::count::HALVE_ABOVE;
            let counted = if halves { tracker / 2.0 } else { tracker };
            (counted - s["dance_tempo"].as_f64().unwrap()).abs() > 0.05
        })
        .collect();
    assert!(
        tracked_again.len() >= 5,
        "{} songs tracked again",
        tracked_again.len()
    );
    for s in tracked_again {
        assert!(
            agrees(s, "dance_beats_a_bar") && !agrees(s, "tracker_beats_a_bar"),
            "{}: the dancers' bar spans {} beats of the dance tempo, {} of the tracker's",
            s["song"],
            s["dance_beats_a_bar"],
            s["tracker_beats_a_bar"]
        );
    }
}

/// Per waltz, where the dancer's hips sink in the bars the dance grid finds
/// in its music: over the dances that keep to those bars (phase-locking 0.4
/// or more), the mean phases must agree from song to song.
fn the_waltzers_keep_to_the_bars_found_in_their_music(
    songs: &[serde_json::Value],
    report: &serde_json::Value,
) {
    for s in songs.iter().filter(|s| s["style"] == "waltz") {
        let lock = &s["bar_lock"];
        println!(
            "{}: hips low at {:.2} of the bar, R {:.2} ({} lows)",
            s["song"].as_str().unwrap(),
            lock["mean"].as_f64().unwrap(),
            lock["r"].as_f64().unwrap(),
            lock["n"]
        );
    }
    let locked = report["waltzes_keep_to_their_bars"].as_u64().unwrap();
    let across = &report["waltzes_mean_phases"];
    let r = across["r"].as_f64().unwrap();
    let spread = (-2.0 * r.ln()).sqrt() / std::f64::consts::TAU;
    println!(
        "{locked} of 29 waltzes keep to their bars; their mean phases agree with R {r:.2}, spread {spread:.3} of a bar"
    );
    // docs/choreography.md: 22 of 29 on the dance grid (17 on the tracker's).
    assert!(locked >= 22, "{locked} locked");
    assert_eq!(across["n"].as_u64(), Some(locked));
    // A spread of a tenth of a bar (a third of a beat); a downbeat a beat
    // off in every other song would give R 0.5.
    assert!(r >= 0.7 && spread <= 0.15, "R {r}, spread {spread}");

    // Read with each capture spread over its song's span, more keep to
    // their bars, and as much in phase (docs/choreography.md: 25).
    let spread_locked = report["waltzes_keep_to_their_bars_over_span"]
        .as_u64()
        .unwrap();
    let across = &report["waltzes_mean_phases_over_span"];
    let r = across["r"].as_f64().unwrap();
    let spread = (-2.0 * r.ln()).sqrt() / std::f64::consts::TAU;
    println!(
        "over each capture's span: {spread_locked} of 29 keep to their bars, R {r:.2}, spread {spread:.3}"
    );
    assert!(
        spread_locked >= 24 && spread_locked > locked,
        "{spread_locked}"
    );
    assert!(r >= 0.7 && spread <= 0.15, "R {r}, spread {spread}");
}
