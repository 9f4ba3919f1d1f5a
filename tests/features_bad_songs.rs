//! Songs a user can get wrong: each gives features or one clear error that
//! names the file, never a panic, a NaN or a half-written output.

mod common;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use dance2gltf::audio::{self, synth::Tune};
use dance2gltf::features::{self, FeatureError};

fn bin() -> Command {
    Command::cargo_bin("dance2gltf").expect("the dance2gltf binary")
}

fn dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

/// Runs `dance2gltf features SONG -o OUT.npy`; returns (success, stderr).
fn features_cli(song: &Path, out: &Path) -> (bool, String) {
    let output = bin()
        .arg("features")
        .arg(song)
        .arg("-o")
        .arg(out)
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(
        !stderr.contains("panicked"),
        "{}: panicked: {stderr}",
        song.display()
    );
    if !output.status.success() {
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert_eq!(
            stderr.lines().count(),
            1,
            "one line of error expected: {stderr}"
        );
        assert!(
            stderr.contains(&song.display().to_string()),
            "the error must name the file: {stderr}"
        );
        assert!(!out.exists(), "a failed run left {}", out.display());
    }
    (output.status.success(), stderr)
}

/// Reads back an .npy the CLI wrote and checks every value is finite.
fn assert_finite_npy(path: &Path) -> (usize, usize) {
    let (shape, values) = common::read_npy(path);
    assert!(
        values.iter().all(|v| v.is_finite()),
        "{}: non-finite values",
        path.display()
    );
    (shape[0] as usize, shape[1] as usize)
}

fn no_leftovers(dir: &Path) {
    let names: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(
        names.iter().all(|p| !p.to_string_lossy().contains(".part")),
        "temporary files left: {names:?}"
    );
}

fn tune(seconds: f64, sample_rate: u32) -> Tune {
    Tune {
        seconds,
        sample_rate,
        ..Tune::default()
    }
}

#[test]
fn missing_file_is_named() {
    let d = dir();
    let (ok, err) = features_cli(&d.path().join("nowhere.mp3"), &d.path().join("out.npy"));
    assert!(!ok);
    assert!(err.contains("no such file"), "{err}");
}

#[test]
fn empty_file_is_refused() {
    let d = dir();
    let song = d.path().join("empty.mp3");
    std::fs::write(&song, b"").unwrap();
    let (ok, err) = features_cli(&song, &d.path().join("out.npy"));
    assert!(!ok);
    assert!(err.contains("not a recognised audio format"), "{err}");
    no_leftovers(d.path());
}

#[test]
fn random_bytes_give_an_error_or_finite_features() {
    let d = dir();
    for (i, ext) in ["wav", "mp3", "ogg", "flac", "bin"].iter().enumerate() {
        let bytes = common::noise_bytes(0x9e37_79b9_7f4a_7c15 + i as u64, 200_000);
        let song = d.path().join(format!("noise{i}.{ext}"));
        std::fs::write(&song, bytes).unwrap();
        let out = d.path().join(format!("noise{i}.npy"));
        let (ok, err) = features_cli(&song, &out);
        if ok {
            assert_finite_npy(&out);
        } else {
            assert!(err.contains("audio") || err.contains("too short"), "{err}");
        }
    }
    no_leftovers(d.path());
}

#[test]
fn truncated_mp3_keeps_what_it_has() {
    let d = dir();
    let full = std::fs::read(common::dataset_song("DANCE_C_2")).unwrap();
    let song = d.path().join("truncated.mp3");
    std::fs::write(&song, &full[..full.len() * 2 / 5 + 333]).unwrap();
    let out = d.path().join("truncated.npy");
    let (ok, err) = features_cli(&song, &out);
    assert!(ok, "{err}");
    let (frames, _) = assert_finite_npy(&out);
    // 40% of a 228 s song, at 25 frames per second.
    assert!(
        (frames as f64 / 25.0 - 0.4 * 228.2).abs() < 5.0,
        "{frames} frames"
    );
}

#[test]
fn wav_whose_header_overstates_its_length() {
    let d = dir();
    let song = d.path().join("liar.wav");
    common::write_tune(&song, &tune(5.0, 44_100), 2);
    let mut bytes = std::fs::read(&song).unwrap();
    // RIFF size at byte 4 and the data chunk size at byte 40 of hound's header.
    assert_eq!(&bytes[36..40], b"data");
    bytes[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
    bytes[40..44].copy_from_slice(&(u32::MAX - 64).to_le_bytes());
    std::fs::write(&song, &bytes).unwrap();
    let out = d.path().join("liar.npy");
    let (ok, err) = features_cli(&song, &out);
    assert!(ok, "{err}");
    let (frames, _) = assert_finite_npy(&out);
    assert_eq!(frames, 1 + 5 * 22_050 / 882);
}

#[test]
fn a_tenth_of_a_second_is_too_short() {
    let d = dir();
    let song = d.path().join("blip.wav");
    common::write_tune(&song, &tune(0.1, 44_100), 1);
    let (ok, err) = features_cli(&song, &d.path().join("blip.npy"));
    assert!(!ok);
    assert!(err.contains("too short (0.10 s)"), "{err}");
    let audio = audio::load(&song).unwrap();
    assert!(matches!(
        features::analyze(&audio),
        Err(FeatureError::TooShort { .. })
    ));
}

#[test]
fn digital_silence_has_finite_features_and_no_beats() {
    let d = dir();
    let song = d.path().join("silence.wav");
    audio::synth::write_wav(&song, &vec![0.0; 60 * 44_100], 44_100, 2).unwrap();
    let out = d.path().join("silence.npy");
    let (ok, err) = features_cli(&song, &out);
    assert!(ok, "{err}");
    assert_finite_npy(&out);
    let analysis = features::analyze(&audio::load(&song).unwrap()).unwrap();
    assert!(analysis.beats.is_empty());
    assert_eq!(analysis.tempo, 0.0);
    // The documented fallback: no beat onsets, beat progress on a 120 BPM grid.
    let t = &analysis.temporal;
    assert!((0..t.rows()).all(|r| t.get(r, 1) == 0.0));
    assert_eq!(t.get(0, 2), 0.0);
    assert!(
        (t.get(25, 2) - 0.0).abs() < 1e-6,
        "one second = two beats at 120 BPM"
    );
    assert!((t.get(6, 2) - 0.48).abs() < 1e-6);
    assert_eq!(t.get(t.rows() - 1, 0), 1.0);
}

#[test]
fn eight_channels_at_96_khz() {
    let d = dir();
    let song = d.path().join("surround.wav");
    common::write_tune(&song, &tune(10.0, 96_000), 8);
    let audio = audio::load(&song).unwrap();
    assert_eq!(audio.source_channels, 8);
    assert_eq!(audio.source_rate, 96_000);
    assert_eq!(
        audio.samples.len(),
        (10 * 96_000usize * 22_050).div_ceil(96_000)
    );
    let out = d.path().join("surround.npy");
    let (ok, err) = features_cli(&song, &out);
    assert!(ok, "{err}");
    let (frames, dims) = assert_finite_npy(&out);
    assert_eq!((frames, dims), (1 + audio.samples.len() / 882, 19));
    let analysis = features::analyze(&audio).unwrap();
    assert!(
        (analysis.tempo - 125.0).abs() < 1e-9,
        "tempo {}",
        analysis.tempo
    );
}

#[test]
fn unwritable_output_is_reported_and_existing_output_kept() {
    let d = dir();
    let song = d.path().join("tune.wav");
    common::write_tune(&song, &tune(3.0, 22_050), 1);
    let output = bin()
        .arg("features")
        .arg(&song)
        .arg("-o")
        .arg(d.path().join("no/such/dir/out.npy"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("cannot write") && stderr.contains("out.npy"),
        "{stderr}"
    );

    // A failing run leaves an existing output file as it was.
    let out = d.path().join("keep.npy");
    std::fs::write(&out, b"precious").unwrap();
    let empty = d.path().join("empty.wav");
    std::fs::write(&empty, b"").unwrap();
    let (ok, _) = bin()
        .arg("features")
        .arg(&empty)
        .arg("-o")
        .arg(&out)
        .output()
        .map(|o| (o.status.success(), ()))
        .unwrap();
    assert!(!ok);
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    no_leftovers(d.path());
}

#[test]
fn csv_output_names_every_column() {
    let d = dir();
    let song = d.path().join("tune.wav");
    common::write_tune(&song, &tune(4.0, 44_100), 2);
    let out = d.path().join("tune.csv");
    let (ok, err) = features_cli(&song, &out);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 19);
    assert_eq!(header[0], "mfcc1");
    assert_eq!(header[18], "beat_progress");
    assert_eq!(lines.count(), 1 + 4 * 22_050 / 882);
}
