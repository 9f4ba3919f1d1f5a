//! A 60-minute song: the model dances it in overlapping windows, and the
//! joints move across the windows' seams as they move elsewhere.

use dance2gltf::audio::{self, synth};
use dance2gltf::features::analyze;
use dance2gltf::model::Dancer;
use dance2gltf::model::infer::window_starts;
use dance2gltf::model::metric::joint_speed;
use dance2gltf::motion::Style;
use dance2gltf::stats;

/// The p-th quantile (0..=1) of some values ([`stats::quantile`]).
fn quantile(values: &[f64], p: f64) -> f64 {
    stats::quantile(&mut values.to_vec(), p).expect("values")
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

#[test]
fn an_hour_of_music_has_no_seams() {
    let tune = synth::Tune {
        bpm: 100.0,
        beats_per_bar: 4,
        seconds: 3600.0,
        sample_rate: audio::SAMPLE_RATE,
    };
    let analysis = analyze(&audio::Audio::from_samples(synth::synthesize(&tune))).unwrap();
    let dancer = Dancer::embedded(Style::RUMBA).unwrap();
    let dance = dancer.dance(&analysis, 0);
    assert_eq!(dance.len(), 90_001);
    assert!(dance.iter().flatten().all(|v| v.is_finite()));

    // Frame t is a seam frame when two windows overlap on it.
    let len = dancer.model().header.config.window;
    let starts = window_starts(dance.len(), len);
    let mut covered = vec![0u8; dance.len()];
    for &s in &starts {
        for c in &mut covered[s..s + len] {
            *c += 1;
        }
    }
    let speeds: Vec<f64> = dance.windows(2).map(joint_speed).collect();
    let is_seam = |t: usize| covered[t] > 1 || covered[t + 1] > 1;
    let pick = |seam: bool| -> Vec<f64> {
        (0..speeds.len())
            .filter(|&t| is_seam(t) == seam)
            .map(|t| speeds[t])
            .collect()
    };
    let (seam, inside) = (pick(true), pick(false));
    println!(
        "{} windows; joint speed cm/s at seams: mean {:.2}, p99 {:.2}, max {:.2}; elsewhere: mean {:.2}, p99 {:.2}, max {:.2}",
        starts.len(),
        mean(&seam),
        quantile(&seam, 0.99),
        quantile(&seam, 1.0),
        mean(&inside),
        quantile(&inside, 0.99),
        quantile(&inside, 1.0)
    );
    assert!(seam.len() > 10_000 && inside.len() > 10_000);
    // Across seams the joints neither jump nor freeze.
    assert!(quantile(&seam, 0.99) <= 1.25 * quantile(&inside, 0.99));
    assert!(quantile(&seam, 1.0) <= 1.25 * quantile(&inside, 1.0));
    assert!(mean(&seam) >= 0.5 * mean(&inside));
}
