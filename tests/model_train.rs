//! Training a tiny model on a generated song: the loss falls, a seed fixes
//! the weights, a resumed run equals an uninterrupted one, and a broken
//! model file is refused with a clear error. Needs the `train` feature.
#![cfg(feature = "train")]

mod common;

use dance2gltf::audio::{self, synth};
use dance2gltf::features::analyze;
use dance2gltf::model::dataset_song::DatasetSong;
use dance2gltf::model::song::SongInput;
use dance2gltf::model::train::Trainer;
use dance2gltf::model::{ModelConfig, ModelError, ModelFile, Variant};
use dance2gltf::motion::root::Start;
use dance2gltf::motion::target::Target;
use dance2gltf::motion::{Stats, Style};

/// A generated 20 s song with a made-up dance that swings with the beat.
fn data() -> (Vec<DatasetSong>, Stats) {
    let tune = synth::Tune {
        bpm: 120.0,
        beats_per_bar: 4,
        seconds: 20.0,
        sample_rate: audio::SAMPLE_RATE,
    };
    let analysis = analyze(&audio::Audio::from_samples(synth::synthesize(&tune))).unwrap();
    // The style list is [rumba], so rumba is one-hot position 0.
    let input = SongInput::new(&analysis, 0);
    let targets: Vec<Target> = (0..input.frames)
        .map(|t| {
            let phase = analysis.temporal.get(t, 2) * std::f32::consts::TAU;
            std::array::from_fn(|d| 10.0 * (phase + d as f32).sin() + d as f32)
        })
        .collect();
    let stats = Stats::compute(&targets);
    let song = DatasetSong {
        name: "generated".into(),
        style: Style::RUMBA,
        input,
        start: 0,
        room: Start::default(),
        targets,
    };
    (vec![song], stats)
}

fn tiny(variant: Variant) -> ModelConfig {
    ModelConfig {
        hidden: 16,
        code_hidden: 8,
        code: 4,
        layers: 2,
        window: 20,
        ..ModelConfig::new(variant)
    }
}

fn trainer(variant: Variant, seed: u64) -> Trainer {
    let (songs, stats) = data();
    Trainer::new(tiny(variant), stats, &[Style::RUMBA], songs, seed).unwrap()
}

/// The trained network's dance of the generated song (seed 3).
fn dance(trainer: &Trainer) -> Vec<Target> {
    let (songs, _) = data();
    let model = trainer.model();
    dance2gltf::model::infer::dance(&model.network, &model.header, &songs[0].input, 3)
}

fn weights(trainer: &Trainer) -> Vec<u8> {
    // The weights without the header; parameter ids are random, so compare
    // what the network computes instead of the record's bytes.
    dance(trainer)
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect()
}

#[test]
fn the_loss_falls_for_every_variant() {
    for variant in Variant::ALL {
        let mut t = trainer(variant, 7);
        // Adam at 1e-4 is slow; 400 steps on one song are enough to see it
        // move. The loss is the one trained on: Eq. 9 and the dynamics term.
        let losses: Vec<f32> = (0..400).map(|_| t.step().total).collect();
        let first: f32 = losses[..20].iter().sum::<f32>() / 20.0;
        let last: f32 = losses[380..].iter().sum::<f32>() / 20.0;
        println!("{}: loss {first:.4} -> {last:.4}", variant.name());
        assert!(losses.iter().all(|l| l.is_finite()));
        assert!(last < first * 0.99, "{}: {first} -> {last}", variant.name());
    }
}

#[test]
fn a_seed_fixes_the_weights_and_resume_carries_on_exactly() {
    let mut a = trainer(Variant::AeMask, 11);
    let mut b = trainer(Variant::AeMask, 11);
    let mut c = trainer(Variant::AeMask, 12);
    for _ in 0..6 {
        a.step();
        b.step();
        c.step();
    }
    assert_eq!(weights(&a), weights(&b));
    assert_ne!(weights(&a), weights(&c));

    let dir = common::scratch("model_train").join("resume");
    let _ = std::fs::remove_dir_all(&dir);
    a.save_checkpoint(&dir, &[]).unwrap();
    let (songs, _) = data();
    let (mut resumed, curve) = Trainer::resume(&dir, songs).unwrap();
    assert!(curve.is_empty());
    assert_eq!(resumed.steps(), 6);
    for _ in 0..4 {
        let x = resumed.step();
        let y = a.step();
        assert_eq!(x, y);
    }
    assert_eq!(weights(&resumed), weights(&a));
}

#[test]
fn a_model_file_round_trips_and_broken_ones_are_refused() {
    let mut t = trainer(Variant::Lstm, 5);
    t.step();
    let model = t.model();
    let bytes = model.to_bytes().unwrap();
    let back = ModelFile::from_bytes(&bytes).unwrap();
    assert_eq!(back.header, model.header);
    assert_eq!(back.network, model.network);
    // Misaligned copies of the file load too.
    for offset in 1..4 {
        let mut shifted = vec![0u8; offset];
        shifted.extend_from_slice(&bytes);
        ModelFile::from_bytes(&shifted[offset..]).unwrap();
    }
    let err = ModelFile::from_bytes(b"PK\x03\x04 not a model").unwrap_err();
    assert!(matches!(err, ModelError::Format(_)), "{err}");
    assert!(
        err.to_string().contains("not a dance2gltf model file"),
        "{err}"
    );
    let err = ModelFile::from_bytes(&bytes[..bytes.len() / 2]).unwrap_err();
    assert!(matches!(err, ModelError::Weights(_)), "{err}");
    // Weights of another shape than the header says.
    let mut other = t.model();
    other.header.config.hidden = 32;
    let err = ModelFile::from_bytes(&other.to_bytes().unwrap()).unwrap_err();
    assert!(matches!(err, ModelError::Weights(_)), "{err}");
}

#[test]
fn the_dynamics_term_makes_the_dance_move() {
    // The same tiny model and steps, trained on the paper's loss alone and
    // with the dynamics term: the second moves closer to the real speed.
    let (songs, stats) = data();
    let real = dance2gltf::model::metric::joint_speed(&songs[0].targets);
    let speed = |dynamics: f32| {
        let config = ModelConfig {
            dynamics,
            ..tiny(Variant::AeMask)
        };
        let mut t = Trainer::new(config, stats.clone(), &[Style::RUMBA], songs.clone(), 3).unwrap();
        let losses: Vec<Option<f32>> = (0..300).map(|_| t.step().dynamics).collect();
        assert_eq!(losses[0].is_some(), dynamics > 0.0);
        dance2gltf::model::metric::joint_speed(&dance(&t))
    };
    let (paper, dynamic) = (speed(0.0), speed(1.0));
    println!("real {real:.1} cm/s; paper's loss {paper:.1}, with dynamics {dynamic:.1}");
    assert!(dynamic > 1.5 * paper, "{paper} -> {dynamic}");
    assert!(dynamic < 2.0 * real);
}
