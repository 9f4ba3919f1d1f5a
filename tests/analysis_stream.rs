//! Analysing while decoding gives exactly what analysing afterwards gives.

mod common;

use dance2gltf::{audio, features};

fn same_either_way(song: &std::path::Path) {
    let (streamed_audio, streamed) = features::analyze_file(song).expect("analyse while decoding");
    let audio = audio::load(song).expect("decode");
    assert_eq!(streamed_audio.samples, audio.samples);
    let after = features::analyze(&audio).expect("analyse after decoding");
    assert_eq!(streamed.mfcc, after.mfcc);
    assert_eq!(streamed.mfcc_delta, after.mfcc_delta);
    assert_eq!(streamed.chroma, after.chroma);
    assert_eq!(streamed.onset, after.onset);
    assert_eq!(streamed.tempogram, after.tempogram);
    assert_eq!(streamed.tuning, after.tuning);
    assert_eq!(streamed.beats, after.beats);
    assert_eq!(streamed.temporal, after.temporal);
}

#[test]
fn mp3_song() {
    same_either_way(&common::dataset_song("DANCE_R_3"));
}

#[test]
fn generated_wav_at_48_khz() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tune.wav");
    let tune = audio::synth::Tune { sample_rate: 48_000, seconds: 12.0, ..Default::default() };
    common::write_tune(&song, &tune, 2);
    same_either_way(&song);
}

#[test]
fn generated_wav_at_22050_hz() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tune.wav");
    let tune = audio::synth::Tune { sample_rate: 22_050, seconds: 5.0, ..Default::default() };
    common::write_tune(&song, &tune, 1);
    same_either_way(&song);
}
