//! The metre heard ([`dance2gltf::hearing::metre`]) against a published
//! downbeat tracker: madmom 0.17's RNN downbeat activations and its DBN
//! bar tracker, allowed 3 or 4 beats a bar, on the first 60 s of each song
//! (tests/reference/madmom_metre.py wrote tests/reference/madmom_metre.csv;
//! it takes minutes, so it is run by hand). Here our metre of the same
//! songs must match the table's on the dataset's 40 and the demo tune. On
//! the synthesised tunes madmom hears every one in 4, the 3/4 ones too (it
//! counts the 90 BPM waltz's eighths at 182 BPM, four to a bar), so there
//! our metre must match the tune's own, which is known by construction.
//! And odd music gets a metre called a guess, or a one-line error, never a
//! panic.

mod common;

use dance2gltf::audio::{Audio, SAMPLE_RATE, synth};
use dance2gltf::features::{analyze, analyze_file};
use dance2gltf::hearing::count::count;
use dance2gltf::hearing::metre::metre;

/// The reference's rows: name and beats a bar.
fn reference() -> Vec<(String, usize)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/reference/madmom_metre.csv"
    );
    let mut reader = csv::Reader::from_path(path).unwrap();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            (r[0].to_string(), r[1].parse().unwrap())
        })
        .collect()
}

/// The audio of a row: a dataset song, the demo tune, or a synthesised tune
/// named `synth-<beats a bar>-<BPM>` (40 s, as `demo-song` writes it).
fn audio_of(name: &str) -> Option<Audio> {
    if let Some(rest) = name.strip_prefix("synth-") {
        let (per_bar, bpm) = rest.split_once('-').unwrap();
        let tune = synth::Tune {
            bpm: bpm.parse().unwrap(),
            beats_per_bar: per_bar.parse().unwrap(),
            seconds: 40.0,
            sample_rate: SAMPLE_RATE,
        };
        return Some(Audio::from_samples(synth::synthesize(&tune)));
    }
    let path = if name == "demo" {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo.ogg")
    } else {
        common::dataset_song(name)
    };
    Some(analyze_file(&path).unwrap().0)
}

#[test]
fn our_metre_is_madmoms_on_every_song_of_the_table() {
    let rows = reference();
    let dataset = rows.iter().filter(|(n, _)| n.starts_with("DANCE_")).count();
    assert_eq!(dataset, 40, "the table covers the dataset");
    assert!(rows.iter().any(|(n, _)| n == "demo"));
    let mut compared = 0;
    for (name, theirs) in &rows {
        let audio = audio_of(name).unwrap();
        let analysis = analyze(&audio).unwrap();
        let heard = count(&analysis, metre(&analysis), None);
        let metre = heard.metre.expect("a metre");
        println!(
            "{name:14} madmom {theirs}, ours {} ({:.2} sure: pulses {:.2} {:.2} {:.2}, recurs {:.2}; bar {:.2} s, counted {:.1} BPM)",
            metre.beats_per_bar(),
            metre.confidence,
            metre.triple,
            metre.duple,
            metre.quintuple,
            metre.recurs,
            metre.bar / dance2gltf::features::FPS,
            heard.tempo
        );
        let expected = match name.strip_prefix("synth-") {
            // The tune's own metre; tunes in 2, 5 or 6 are there to show
            // what each tracker makes of them (docs/features.md), and the
            // odd ones are checked below.
            Some(tune) if tune.starts_with("3-") => Some(3),
            Some(tune) if tune.starts_with("4-") => Some(4),
            Some(_) => None,
            None => Some(*theirs),
        };
        if let Some(expected) = expected {
            assert_eq!(metre.beats_per_bar(), expected, "{name}");
            assert!(metre.sure(), "{name}: {metre:?}");
            compared += 1;
        }
        // No rumba or cha-cha counted above 140 BPM.
        if name.starts_with("DANCE_R") || name.starts_with("DANCE_C") {
            assert!(heard.tempo <= 140.0, "{name} at {}", heard.tempo);
        }
    }
    assert!(compared >= 46, "{compared} songs compared");
}

/// A song as a 16-bit WAV in `dir`, for the command line.
fn write(dir: &std::path::Path, name: &str, samples: &[f32]) -> std::path::PathBuf {
    let path = dir.join(name);
    synth::write_wav(&path, samples, SAMPLE_RATE, 1).unwrap();
    path
}

#[test]
fn odd_music_gets_a_guessed_metre_or_one_line_error() {
    let dir = tempfile::tempdir().unwrap();
    let rate = SAMPLE_RATE as usize;
    // A click track: the same click twice a second for 40 s.
    let click: Vec<f32> = (0..rate * 40)
        .map(|i| if i % (rate / 2) < 200 { 0.8 } else { 0.0 })
        .collect();
    // A rubato melody: one sine note after another, each a little longer
    // or shorter than the one before, no beat to keep.
    let mut rubato = Vec::new();
    let mut length = 0.4f64;
    for k in 0..80 {
        let hz = 220.0 * 2f64.powf(f64::from((k * 7) % 12) / 12.0);
        let n = (length * rate as f64) as usize;
        rubato.extend((0..n).map(|i| {
            let t = i as f64 / rate as f64;
            (0.4 * (-t * 2.0).exp() * (std::f64::consts::TAU * hz * t).sin()) as f32
        }));
        length = (length * if k % 3 == 0 { 1.3 } else { 0.85 }).clamp(0.2, 1.0);
    }
    let tune = |beats_per_bar: usize, seconds: f64| {
        synth::synthesize(&synth::Tune {
            bpm: 120.0,
            beats_per_bar,
            seconds,
            sample_rate: SAMPLE_RATE,
        })
    };
    let songs = [
        ("click.wav", click),
        ("rubato.wav", rubato),
        ("silence.wav", vec![0.0; rate * 20]),
        ("short.wav", tune(4, 3.0)),
        ("five.wav", tune(5, 40.0)),
    ];
    for (name, samples) in &songs {
        let song = write(dir.path(), name, samples);
        let out = dir.path().join(format!("{name}.glb"));
        let (code, stdout, stderr) = common::run_cli(
            dir.path(),
            &[song.to_str().unwrap(), "-o", out.to_str().unwrap()],
        );
        println!("{name}: exit {code}\n{stdout}{stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        if code == 0 {
            let metre = stdout.lines().find(|l| l.starts_with("metre: ")).unwrap();
            let style = stdout.lines().find(|l| l.starts_with("style: ")).unwrap();
            // Music in 5 is neither metre; the others have no bar to hear.
            // Each is called a guess, in the metre's line or in the
            // style's.
            assert!(
                metre.contains("guess") || style.contains("guess"),
                "{name}: {metre} / {style}"
            );
        } else {
            assert_eq!(stderr.trim().lines().count(), 1, "{name}: {stderr}");
            assert!(!out.exists(), "{name}: no half-written output");
        }
    }
}
