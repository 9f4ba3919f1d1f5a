//! Songs the choreography engine must survive: too few beats for a bar
//! estimate, very slow and very fast click tracks, a 3 s clip, a tempo
//! change mid-song. Each dances (a finite dance of the song's length, its
//! bars on the song's beats) or refuses with one clear message; never a
//! panic. And two seeds give clearly different dances.

mod common;

use std::path::Path;

use assert_cmd::Command;
use dance2gltf::audio::SAMPLE_RATE;
use dance2gltf::audio::synth::{Tune, write_wav};
use dance2gltf::choreo::slots::Time;
use dance2gltf::choreo::{self, Library, Settings};
use dance2gltf::features::analyze_file;
use dance2gltf::hearing::bars::Downbeat;
use dance2gltf::hearing::count::count;
use dance2gltf::hearing::metre::metre;
use dance2gltf::model::Dancer;
use dance2gltf::model::metric::metric_per_frame;
use dance2gltf::motion::Style;

/// A click track: a short tone burst on every beat, the first of each bar
/// louder and higher, at `bpm` for `seconds` (22,050 Hz mono).
fn clicks(bpm: f64, per_bar: usize, seconds: f64) -> Vec<f32> {
    let sr = f64::from(SAMPLE_RATE);
    let beat = 60.0 / bpm;
    (0..(seconds * sr) as usize)
        .map(|i| {
            let t = i as f64 / sr;
            let k = (t / beat).floor();
            let dt = t - k * beat;
            let down = (k as usize).is_multiple_of(per_bar);
            let (freq, gain) = if down { (1760.0, 0.9) } else { (880.0, 0.5) };
            (gain * (-dt * 60.0).exp() * (std::f64::consts::TAU * freq * dt).sin()) as f32
        })
        .collect()
}

/// Writes samples at 22,050 Hz as a WAV file.
fn wav(path: &Path, samples: &[f32]) {
    write_wav(path, samples, SAMPLE_RATE, 1).expect("write wav");
}

/// What the engine made of a song.
struct Danced {
    frames: usize,
    choreography: choreo::Choreography,
    downbeat: Downbeat,
}

/// Dances a song file in `style` with the choreography engine, as the
/// pipeline does.
fn dance(path: &Path, style: Style, seed: u64) -> Danced {
    let (_, analysis) = analyze_file(path).expect("analysis");
    let dancer = Dancer::embedded(style).expect("model");
    let library = Library::embedded().expect("library");
    let bars = count(&analysis, metre(&analysis), Some(style))
        .bars(&analysis, library.beats_per_bar(style));
    let choreography = choreo::for_song(
        library,
        &dancer,
        &analysis,
        &bars,
        seed,
        &Settings::default(),
    )
    .expect("dance");
    Danced {
        frames: analysis.frames(),
        choreography,
        downbeat: bars.downbeat,
    }
}

/// Checks a dance covers the song with finite frames, its slots one after
/// another from before the first frame.
fn check(d: &Danced, what: &str) {
    let c = &d.choreography;
    assert_eq!(c.targets.len(), d.frames, "{what}");
    assert!(
        c.targets.iter().flatten().all(|v| v.is_finite()),
        "{what}: non-finite frames"
    );
    assert!(c.placed[0].start <= 0.0, "{what}");
    assert!(
        c.placed.windows(2).all(|w| w[0].start < w[1].start),
        "{what}"
    );
    assert!(c.runs().iter().all(|&r| r <= 8), "{what}: {:?}", c.runs());
}

/// `dance2gltf SONG --engine choreo` succeeds with a .glb, or fails with
/// one line and exit code 1, never a panic.
fn cli(song: &Path, dir: &Path, extra: &[&str]) -> bool {
    let out = dir.join("out.glb");
    let output = Command::cargo_bin("dance2gltf")
        .unwrap()
        .arg(song)
        .arg("-o")
        .arg(&out)
        .args(["--engine", "choreo", "--force", "--quiet"])
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    if output.status.success() {
        assert!(out.exists());
        true
    } else {
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(!out.exists());
        false
    }
}

#[test]
fn slow_and_fast_click_tracks_dance_in_double_and_half_time() {
    let dir = tempfile::tempdir().unwrap();
    // 40 BPM in 4/4: a rumba whose steps come twice or more a beat.
    let slow = dir.path().join("slow.wav");
    wav(&slow, &clicks(40.0, 4, 45.0));
    let d = dance(&slow, Style::RUMBA, 0);
    check(&d, "40 BPM");
    assert!(
        matches!(d.choreography.time, Time::Double(_)),
        "{:?}",
        d.choreography.time
    );
    assert!(cli(&slow, dir.path(), &[]));
    // 220 BPM: counted as 110 by the bars (half beats), a cha-cha's beat.
    let fast = dir.path().join("fast.wav");
    wav(&fast, &clicks(220.0, 4, 30.0));
    let d = dance(&fast, Style::CHA_CHA, 0);
    check(&d, "220 BPM");
    assert!(cli(&fast, dir.path(), &[]));
    // And as a waltz the fast track's bars are three dance beats.
    let d = dance(&fast, Style::WALTZ, 0);
    check(&d, "220 BPM waltz");
}

#[test]
fn a_short_clip_and_too_few_beats_still_dance() {
    let dir = tempfile::tempdir().unwrap();
    // 3 s: six beats at 120 BPM, too few to tell the bar.
    let short = dir.path().join("short.wav");
    let tune = Tune {
        bpm: 120.0,
        seconds: 3.0,
        ..Tune::default()
    };
    common::write_tune(&short, &tune, 1);
    let d = dance(&short, Style::CHA_CHA, 0);
    check(&d, "3 s clip");
    assert_eq!(d.downbeat, Downbeat::FirstBeat);
    assert!(cli(&short, dir.path(), &[]));
    // Eight seconds of a waltz at 90 BPM: 12 beats, still under the 16 a
    // bar estimate needs.
    let few = dir.path().join("few.wav");
    let tune = Tune {
        bpm: 90.0,
        beats_per_bar: 3,
        seconds: 8.0,
        ..Tune::default()
    };
    common::write_tune(&few, &tune, 1);
    let d = dance(&few, Style::WALTZ, 3);
    check(&d, "12 beats");
    assert_eq!(d.downbeat, Downbeat::FirstBeat);
}

#[test]
fn a_tempo_change_mid_song_dances_both_halves() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("change.wav");
    let mut samples = clicks(100.0, 4, 20.0);
    samples.extend(clicks(140.0, 4, 20.0));
    wav(&path, &samples);
    let d = dance(&path, Style::RUMBA, 0);
    check(&d, "tempo change");
    assert!(cli(&path, dir.path(), &["--style", "auto"]));
}

#[test]
fn silence_is_refused_with_one_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("silence.wav");
    wav(&path, &vec![0.0; 5 * SAMPLE_RATE as usize]);
    assert!(!cli(&path, dir.path(), &[]));
}

#[test]
fn two_seeds_differ_by_a_third_of_two_songs() {
    // Eq. 10 between two seeds' dances of one song, against that between
    // the dances of two songs with one seed, over the common frames.
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.wav");
    let b = dir.path().join("b.wav");
    for (path, bpm) in [(&a, 88.0), (&b, 92.0)] {
        let tune = Tune {
            bpm,
            beats_per_bar: 3,
            seconds: 60.0,
            ..Tune::default()
        };
        common::write_tune(path, &tune, 1);
    }
    let one = dance(&a, Style::WALTZ, 0);
    let other_seed = dance(&a, Style::WALTZ, 1);
    let other_song = dance(&b, Style::WALTZ, 0);
    let seeds = metric_per_frame(&one.choreography.targets, &other_seed.choreography.targets);
    let songs = metric_per_frame(&one.choreography.targets, &other_song.choreography.targets);
    eprintln!("seeds {seeds:.1} cm a frame apart, songs {songs:.1}");
    assert!(seeds >= songs / 3.0, "seeds {seeds:.1}, songs {songs:.1}");
    // And the same seed gives the same dance.
    let again = dance(&a, Style::WALTZ, 0);
    assert_eq!(again.choreography.targets, one.choreography.targets);
}
