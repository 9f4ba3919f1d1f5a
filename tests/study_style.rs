//! `--style auto` on the dataset's songs: `dance2gltf analyze-styles`, each
//! song classified by a classifier that never heard it, next to the tempo
//! and metre rules; and the shipped table is what the command makes.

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
    // docs/features.md: 35 of 40 learned (the one tango cannot be learned
    // without itself), 32 by the rules fitted on these songs.
    assert!(learned >= 35, "learned {learned} of 40");
    assert!(rules >= 30, "rules {rules} of 40");
    let waltzes_right = songs
        .iter()
        .filter(|s| s["style"] == "waltz" && s["learned"] == "waltz")
        .count();
    assert_eq!(waltzes_right, 29, "every waltz told from its rhythm");
    // The table the binary ships is the one the command writes today.
    let made = dance2gltf::hearing::songs::read(&std::fs::read_to_string(&table).unwrap()).unwrap();
    let shipped = dance2gltf::hearing::songs::shipped();
    assert_eq!(made.len(), shipped.len());
    for (a, b) in made.iter().zip(shipped) {
        assert_eq!((&a.name, a.example.style), (&b.name, b.example.style));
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
