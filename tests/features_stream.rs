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
    let tune = audio::synth::Tune {
        sample_rate: 48_000,
        seconds: 12.0,
        ..Default::default()
    };
    common::write_tune(&song, &tune, 2);
    same_either_way(&song);
}

#[test]
fn generated_wav_at_22050_hz() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tune.wav");
    let tune = audio::synth::Tune {
        sample_rate: 22_050,
        seconds: 5.0,
        ..Default::default()
    };
    common::write_tune(&song, &tune, 1);
    same_either_way(&song);
}

/// An MP3 decodes on two threads, the second half starting a few packets
/// early; the samples must equal one decoder's from start to end.
#[test]
fn mp3_halves_decode_like_one_decoder() {
    for name in ["DANCE_C_2", "DANCE_W_1", "DANCE_T_5"] {
        let song = common::dataset_song(name);
        let mut decoder = audio::MonoDecoder::open(&song).unwrap();
        let mut resampler =
            audio::StreamResampler::new(decoder.sample_rate(), audio::SAMPLE_RATE).unwrap();
        while let Some(chunk) = decoder.next_chunk().unwrap() {
            resampler.push(chunk);
        }
        let one_decoder = resampler.finish();
        let mut probe = audio::MonoDecoder::open(&song).unwrap();
        assert!(
            probe.split().unwrap().is_some(),
            "{name} should decode in two halves"
        );
        let loaded = audio::load(&song).unwrap();
        assert_eq!(loaded.samples.len(), one_decoder.len(), "{name}");
        let worst = loaded
            .samples
            .iter()
            .zip(&one_decoder)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert_eq!(
            worst, 0.0,
            "{name}: two-half decoding differs by up to {worst}"
        );
    }
}
