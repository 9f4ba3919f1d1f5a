//! Plans as files (`--plan-out`, `--plan`, `--again`, `--keep`): a plan
//! danced gives the same bytes as the dance it came from, for six songs, and
//! the plan a .glb carries is the same plan; a plan edited by hand (a unit
//! swapped, a bar mirrored, a bar marked again) dances as edited and
//! validator-clean; each bad plan is one line naming what is wrong (the bar,
//! where there is one), exit 1, nothing written; re-dancing bars takes a
//! plan, not the music.

mod common;

use std::path::{Path, PathBuf};

use dance2gltf::choreo::Library;
use dance2gltf::pipeline::Plan;
use serde_json::Value;

fn demo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo.ogg")
}

fn run(dir: &Path, args: &[&str]) -> (i32, String, String) {
    common::run_cli(dir, args)
}

fn ok(dir: &Path, args: &[&str]) {
    let (code, _, err) = run(dir, args);
    assert_eq!(code, 0, "{args:?}: {err}");
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_plan_dances_the_same_bytes_and_a_glb_carries_its_plan() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut songs = vec![demo()];
    for name in [
        "DANCE_C_2",
        "DANCE_R_2",
        "DANCE_T_5",
        "DANCE_W_1",
        "DANCE_W_10",
    ] {
        songs.push(common::dataset_song(name));
    }
    for (k, song) in songs.iter().enumerate() {
        let song = song.to_str().unwrap();
        let (a, a_plan) = (format!("a{k}.glb"), format!("a{k}.json"));
        let (b, b_plan, c) = (
            format!("b{k}.glb"),
            format!("b{k}.json"),
            format!("c{k}.gltf"),
        );
        ok(d, &[song, "-o", &a, "--plan-out", &a_plan, "--quiet"]);
        ok(
            d,
            &[
                song,
                "-o",
                &b,
                "--plan",
                &a_plan,
                "--plan-out",
                &b_plan,
                "--quiet",
            ],
        );
        assert!(
            bytes(&d.join(&a)) == bytes(&d.join(&b)),
            "{song}: the plan danced other bytes"
        );
        assert_eq!(
            bytes(&d.join(&a_plan)),
            bytes(&d.join(&b_plan)),
            "{song}: another plan"
        );
        // The plan the .glb carries, danced again, into a .gltf too.
        ok(d, &[song, "-o", &c, "--plan", &a, "--quiet"]);
        let from_json = Plan::read(&d.join(&a_plan)).unwrap();
        assert_eq!(Plan::read(&d.join(&a)).unwrap(), from_json, "{song}");
        assert_eq!(Plan::read(&d.join(&c)).unwrap(), from_json, "{song}");
        println!(
            "{song}: {} bars, the same bytes from the plan and from the .glb",
            from_json.bars.len()
        );
    }
}

/// The demo's plan, written to `plan.json` in `dir`, as JSON.
fn demo_plan(dir: &Path) -> Value {
    ok(
        dir,
        &[
            demo().to_str().unwrap(),
            "-o",
            "plain.glb",
            "--plan-out",
            "plan.json",
            "--quiet",
        ],
    );
    serde_json::from_slice(&bytes(&dir.join("plan.json"))).unwrap()
}

fn write_plan(dir: &Path, name: &str, plan: &Value) -> String {
    std::fs::write(dir.join(name), serde_json::to_vec_pretty(plan).unwrap()).unwrap();
    name.to_string()
}

/// A unit of `style` with `beats` beats a bar other than `not`: (index,
/// source, bar from 1).
fn another_unit(style: &str, beats: usize, not: usize) -> (usize, String, usize) {
    let library = Library::embedded().unwrap();
    let i = (0..library.units.len())
        .find(|&i| {
            let u = &library.units[i];
            i != not && u.style.name() == style && u.beats_per_bar() == beats
        })
        .expect("another unit");
    let u = &library.units[i];
    (i, library.sources[u.source].name.clone(), u.bar + 1)
}

fn set_unit(plan: &mut Value, bar: usize, unit: (usize, String, usize)) {
    let b = &mut plan["bars"][bar - 1];
    b["unit"] = unit.0.into();
    b["source"] = unit.1.into();
    b["source_bar"] = unit.2.into();
}

#[test]
fn hand_edits_dance_as_edited() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let plan = demo_plan(d);
    let song = demo();
    let song = song.to_str().unwrap();
    let style = plan["style"].as_str().unwrap().to_string();
    let beats = plan["beats_per_bar"].as_u64().unwrap() as usize;
    let before = Plan::read(&d.join("plan.json")).unwrap();

    let mut swapped = plan.clone();
    let unit = another_unit(&style, beats, before.bars[4].unit);
    set_unit(&mut swapped, 5, unit.clone());
    let mut mirrored = plan.clone();
    mirrored["bars"][5]["mirrored"] = true.into();
    let mut again = plan.clone();
    again["bars"][6]["again"] = true.into();
    let validator = common::validator_dir();
    for (name, edited, bar) in [
        ("swapped", swapped, 5),
        ("mirrored", mirrored, 6),
        ("again", again, 7),
    ] {
        let file = write_plan(d, &format!("{name}.json"), &edited);
        let out = format!("{name}.glb");
        ok(d, &[song, "-o", &out, "--plan", &file, "--quiet"]);
        let danced = Plan::read(&d.join(&out)).unwrap();
        // Only the edited bar differs from the plan before.
        for (k, (a, b)) in before.bars.iter().zip(&danced.bars).enumerate() {
            if k + 1 != bar {
                assert_eq!(a, b, "{name}: bar {} changed", k + 1);
            }
        }
        let b = &danced.bars[bar - 1];
        match name {
            "swapped" => assert_eq!(b.unit, unit.0),
            "mirrored" => assert!(b.mirrored && b.unit == before.bars[5].unit),
            _ => assert!(
                !b.again && b.unit != before.bars[6].unit && b.seed == 1,
                "{b:?}"
            ),
        }
        assert!(
            bytes(&d.join(&out)) != bytes(&d.join("plain.glb")),
            "{name}: the same dance"
        );
        let report = common::validate(&validator, &d.join(&out));
        assert_eq!(report["issues"]["numErrors"], 0, "{name}: {report}");
        assert_eq!(report["issues"]["numWarnings"], 0, "{name}: {report}");
        println!("{name} bar {bar}: danced, validator clean");
    }
}

#[test]
fn bad_plans_are_one_line_naming_the_bar_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let plan = demo_plan(d);
    let song = demo();
    let song = song.to_str().unwrap();
    let bars = plan["bars"].as_array().unwrap().len();
    let style = plan["style"].as_str().unwrap().to_string();
    let other = if style == "waltz" { "tango" } else { "waltz" };
    let other_beats = if other == "waltz" { 3 } else { 4 };

    let mut foreign = plan.clone();
    set_unit(
        &mut foreign,
        3,
        another_unit(other, other_beats, usize::MAX),
    );
    let mut past = plan.clone();
    past["bars"][3]["unit"] = 99_999.into();
    let mut short = plan.clone();
    short["bars"].as_array_mut().unwrap().truncate(bars - 2);
    let mut long = plan.clone();
    long["song"]["frames"] = 10_000_000_000_u64.into();
    let mut long = plan.clone();
    long["song"]["frames"] = 10_000_000_000_u64.into();
    let mut numbered = plan.clone();
    numbered["bars"].as_array_mut().unwrap().remove(4);
    std::fs::write(
        d.join("broken.json"),
        "{\"format\": \"dance2gltf plan\", \"bars\": [",
    )
    .unwrap();
    // Another song: 20 s of another tune.
    let tune = dance2gltf::audio::synth::Tune {
        seconds: 20.0,
        bpm: 100.0,
        ..Default::default()
    };
    common::write_tune(&d.join("other.wav"), &tune, 1);
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![write_plan(d, "foreign.json", &foreign)],
            "bar 3 of the plan: unit",
        ),
        (
            vec![write_plan(d, "past.json", &past)],
            "bar 4 of the plan: unit 99999 is past the library",
        ),
        (
            vec![write_plan(d, "numbered.json", &numbered)],
            "bar 5 of the plan: it is numbered 6",
        ),
        (
            vec![write_plan(d, "long.json", &long)],
            "the plan's song has 10000000000 frames",
        ),
        (
            vec!["broken.json".into()],
            "not a dance plan: malformed JSON",
        ),
        (
            vec![
                "plan.json".into(),
                "--again".into(),
                format!("{}-{}", bars, bars + 3),
            ],
            "is past the plan",
        ),
        (
            vec!["plan.json".into(), "--again".into(), "4-2".into()],
            "runs backwards",
        ),
        (
            vec!["plan.json".into(), "--keep".into(), "0".into()],
            "not a bar number",
        ),
    ];
    let (code, _, err) = run(
        d,
        &[
            song,
            "-o",
            "out.glb",
            "--plan",
            &write_plan(d, "short.json", &short),
        ],
    );
    assert_eq!(code, 1);
    println!(
        "a plan of {} bars on the demo: {}",
        bars - 2,
        err.lines().last().unwrap()
    );
    assert!(
        err.lines().last().unwrap().contains("the song has"),
        "{err}"
    );
    let (code, _, err) = run(d, &["other.wav", "-o", "out.glb", "--plan", "plan.json"]);
    assert_eq!(code, 1);
    println!(
        "the demo's plan on another song: {}",
        err.lines().last().unwrap()
    );
    assert!(
        err.lines()
            .last()
            .unwrap()
            .contains("is not the plan's song"),
        "{err}"
    );
    for (args, expect) in &cases {
        let mut all = vec![song, "-o", "out.glb", "--plan-out", "out.json", "--plan"];
        all.extend(args.iter().map(String::as_str));
        let (code, _, err) = run(d, &all);
        assert_eq!(code, 1, "{args:?}: {err}");
        let last = err.lines().last().unwrap();
        println!("{}: {last}", args.join(" "));
        assert!(last.contains(expect), "{args:?}: {err}");
        assert_eq!(
            err.lines().filter(|l| !l.trim().is_empty()).count(),
            1,
            "{err}"
        );
    }
    assert!(
        !d.join("out.glb").exists() && !d.join("out.json").exists(),
        "a file was written"
    );
    // Nothing to re-dance in a loop or the model's own dance.
    for extra in [["--loop", "4"], ["--engine", "model"]] {
        let (code, _, err) = run(
            d,
            &[
                song,
                "-o",
                "out.glb",
                "--plan-out",
                "out.json",
                extra[0],
                extra[1],
            ],
        );
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("--plan-out"), "{err}");
    }
    assert!(!d.join("out.glb").exists());
}
