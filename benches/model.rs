//! Benchmarks of the dance model (run with `cargo bench --features train
//! --bench model`):
//!
//! - inference: the embedded waltz model dancing a generated 200 s song
//!   (music analysis timed separately);
//! - training: one step (batch 20) of each variant, next to the same model in
//!   PyTorch on the CPU (benches/reference/torch_train_step.py, run with
//!   `$DANCE2GLTF_TORCH_PYTHON`, default `python3`), and their ratio.

use std::process::Command;
use std::time::Instant;

use dance2gltf::audio::{self, synth};
use dance2gltf::features::{Analysis, analyze};
use dance2gltf::model::dataset_song::DatasetSong;
use dance2gltf::model::song::SongInput;
use dance2gltf::model::train::Trainer;
use dance2gltf::model::{Dancer, ModelConfig, Variant};
use dance2gltf::motion::root::Start;
use dance2gltf::motion::target::Target;
use dance2gltf::motion::{Stats, Style};

fn song(seconds: f64) -> Analysis {
    let tune = synth::Tune {
        bpm: 96.0,
        beats_per_bar: 3,
        seconds,
        sample_rate: audio::SAMPLE_RATE,
    };
    analyze(&audio::Audio::from_samples(synth::synthesize(&tune))).expect("analysis")
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let started = Instant::now();
    let analysis = song(200.0);
    println!(
        "music analysis of a 200 s song: {:.2} s ({} frames)",
        started.elapsed().as_secs_f64(),
        analysis.frames()
    );
    let dancer = Dancer::embedded(Style::WALTZ).expect("embedded model");
    let times: Vec<f64> = (0..5)
        .map(|seed| {
            let t = Instant::now();
            let dance = dancer.dance(&analysis, seed);
            assert_eq!(dance.len(), analysis.frames());
            t.elapsed().as_secs_f64()
        })
        .collect();
    println!(
        "inference, 200 s song: median {:.3} s of 5 (limit 0.3 s)",
        median(times)
    );

    // Training steps on a generated song with a made-up dance.
    let analysis = song(60.0);
    let input = SongInput::new(&analysis, 0);
    let targets: Vec<Target> = (0..input.frames)
        .map(|t| std::array::from_fn(|d| ((t as f32) * 0.1 + d as f32).sin()))
        .collect();
    let stats = Stats::compute(&targets);
    let python = std::env::var("DANCE2GLTF_TORCH_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/benches/reference/torch_train_step.py"
    );
    println!("variant  window hidden  burn ms/step  torch ms/step  ratio");
    for variant in Variant::ALL {
        let config = ModelConfig::new(variant);
        let song = DatasetSong {
            name: "generated".into(),
            style: Style::WALTZ,
            input: input.clone(),
            start: 0,
            room: Start::default(),
            targets: targets.clone(),
        };
        let mut trainer = Trainer::new(
            config.clone(),
            stats.clone(),
            &[Style::WALTZ],
            vec![song],
            0,
        )
        .expect("trainer");
        let times: Vec<f64> = (0..13)
            .map(|_| {
                let t = Instant::now();
                trainer.step();
                t.elapsed().as_secs_f64() * 1000.0
            })
            .skip(3)
            .collect();
        let burn_ms = median(times);
        let torch = Command::new(&python)
            .arg(script)
            .args([
                variant.name(),
                &config.window.to_string(),
                &config.hidden.to_string(),
                "20",
                "1",
            ])
            .output();
        let torch_ms = torch.ok().filter(|o| o.status.success()).and_then(|o| {
            let line = String::from_utf8_lossy(&o.stdout).to_string();
            let value: serde_json::Value = serde_json::from_str(line.trim()).ok()?;
            value["median_ms"].as_f64()
        });
        match torch_ms {
            Some(t) => println!(
                "{:<8} {:>6} {:>6} {:>13.1} {:>14.1} {:>6.2}",
                variant.name(),
                config.window,
                config.hidden,
                burn_ms,
                t,
                burn_ms / t
            ),
            None => println!(
                "{:<8} {:>6} {:>6} {:>13.1}   (PyTorch reference did not run: set DANCE2GLTF_TORCH_PYTHON to a Python with torch)",
                variant.name(),
                config.window,
                config.hidden,
                burn_ms
            ),
        }
    }
}
